#include "polygmap/planning/visible_tops.hpp"

#include <polyclipping/clipper.hpp>

#include <algorithm>
#include <array>
#include <cmath>

#include "polygmap/mapping/box_grid.hpp"

namespace polygmap::planning {

namespace {

constexpr double kScale = 1e5;  // Clipper integer units: 10 um

ClipperLib::Path toPath(const std::vector<Eigen::Vector2d>& ring) {
  ClipperLib::Path p;
  for (const auto& v : ring) p.emplace_back(static_cast<ClipperLib::cInt>(std::llround(v.x() * kScale)), static_cast<ClipperLib::cInt>(std::llround(v.y() * kScale)));
  if (!ClipperLib::Orientation(p)) ClipperLib::ReversePath(p);
  return p;
}

std::vector<Eigen::Vector2d> ringOf(const Polygon3& p) {
  std::vector<Eigen::Vector2d> r;
  for (const auto& v : p.vertices) r.emplace_back(v.x(), v.y());
  return r;
}

bool valid(const Polygon3& p) { return p.vertices.size() >= 3 && std::abs(p.normal.z()) > 1e-6 && p.normal.z() > 0; }

/// Height of p's plane over the XY overlap of p and q: the plane at q's vertices inside p, or at
/// p's centroid (planar tops: any point of the overlap serves; the max over q's vertices is used).
double heightNear(const Polygon3& p, const ClipperLib::Paths& overlap) {
  double z = -1e300;
  for (const auto& path : overlap) {
    for (const auto& v : path) z = std::max(z, p.heightAt(v.X / kScale, v.Y / kScale));
  }
  return z;
}

/// p minus `cut` (Clipper difference); false (p unchanged) when the result has a hole.
bool subtract(Polygon3& p, const ClipperLib::Paths& cut, std::vector<Polygon3>& extra, double min_area) {
  ClipperLib::Clipper c;
  c.AddPath(toPath(ringOf(p)), ClipperLib::ptSubject, true);
  c.AddPaths(cut, ClipperLib::ptClip, true);
  ClipperLib::Paths out;
  if (!c.Execute(ClipperLib::ctDifference, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero)) return false;
  for (const auto& path : out) {
    if (!ClipperLib::Orientation(path)) return false;  // a hole
  }
  std::vector<Polygon3> pieces;
  for (const auto& path : out) {
    const double area = std::abs(ClipperLib::Area(path)) / (kScale * kScale);
    if (area < min_area) continue;
    Polygon3 q = p;
    q.vertices.clear();
    for (const auto& v : path) {
      const double x = v.X / kScale, y = v.Y / kScale;
      q.vertices.emplace_back(x, y, p.heightAt(x, y));
    }
    q.area = area;
    pieces.push_back(std::move(q));
  }
  if (pieces.empty()) {
    p.vertices.clear();  // nothing of it is a visible top
    return true;
  }
  p = pieces.front();
  for (size_t i = 1; i < pieces.size(); ++i) extra.push_back(pieces[i]);
  return true;
}

/// The XY bounding box of p's vertices.
void boxOf(const Polygon3& p, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  lo = Eigen::Vector2d::Constant(1e300);
  hi = Eigen::Vector2d::Constant(-1e300);
  for (const auto& v : p.vertices) {
    lo = lo.cwiseMin(v.head<2>());
    hi = hi.cwiseMax(v.head<2>());
  }
}

/// The lowest and highest height of p's plane over the box [lo, hi] (a plane's extremes over a
/// box are at its corners).
std::array<double, 2> heightRange(const Polygon3& p, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  std::array<double, 2> r{1e300, -1e300};
  for (double x : {lo.x(), hi.x()}) {
    for (double y : {lo.y(), hi.y()}) {
      const double z = p.heightAt(x, y);
      r[0] = std::min(r[0], z);
      r[1] = std::max(r[1], z);
    }
  }
  return r;
}

ClipperLib::Paths intersect(const ClipperLib::Path& a, const ClipperLib::Path& b) {
  ClipperLib::Clipper c;
  c.AddPath(a, ClipperLib::ptSubject, true);
  c.AddPath(b, ClipperLib::ptClip, true);
  ClipperLib::Paths out;
  c.Execute(ClipperLib::ctIntersection, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  return out;
}

}  // namespace

std::vector<Polygon3> visibleTops(const std::vector<Polygon3>& polygons, const std::vector<StanceContact>& stance,
                                  const VisibleTopsOptions& o) {
  std::vector<Polygon3> out;
  out.reserve(polygons.size());
  for (const auto& p : polygons) {
    if (valid(p)) out.push_back(p);
  }
  std::vector<Polygon3> extra;
  // 1. Nothing higher than a stance sole inside its footprint.
  for (const StanceContact& s : stance) {
    RotatingRectangle r = s.footprint;
    r.length += 2 * o.contact_margin;
    r.width += 2 * o.contact_margin;
    std::vector<Eigen::Vector2d> ring;
    for (const auto& c : r.corners()) ring.push_back(c);
    const ClipperLib::Path fp = toPath(ring);
    Eigen::Vector2d flo = ring.front(), fhi = ring.front();
    for (const auto& c : ring) {
      flo = flo.cwiseMin(c);
      fhi = fhi.cwiseMax(c);
    }
    flo.array() -= 1e-4;  // Clipper's 10 um rounding
    fhi.array() += 1e-4;
    for (auto* list : {&out, &extra}) {
      for (size_t i = 0; i < list->size(); ++i) {
        Polygon3& p = (*list)[i];
        if (p.vertices.empty()) continue;
        Eigen::Vector2d lo, hi;
        boxOf(p, lo, hi);
        if (!mapping::boxesMeet(lo, hi, flo, fhi)) continue;  // no overlap with the footprint
        const ClipperLib::Paths ov = intersect(toPath(ringOf(p)), fp);
        if (ov.empty() || heightNear(p, ov) <= s.z + o.contact_tolerance) continue;
        std::vector<Polygon3> more;
        subtract(p, {fp}, more, o.min_area);
        for (auto& m : more) extra.push_back(std::move(m));  // extra may grow: indices stay valid
      }
    }
  }
  out.insert(out.end(), extra.begin(), extra.end());
  extra.clear();
  out.erase(std::remove_if(out.begin(), out.end(), [](const Polygon3& p) { return p.vertices.size() < 3; }), out.end());
  // 2. Overlaps between surfaces a step apart: the higher one is the top (after 1, so the
  // surface a sole stands on keeps the sole's footprint). The higher outlines
  // are the originals (a chain of three overlapping treads cuts each lower one by its own upper).
  // The candidates of each surface come from a spatial index of the boxes (mapping::BoxGrid), in
  // index order, so the work grows with the overlapping surfaces, not with the map.
  const std::vector<Polygon3> orig = out;
  std::vector<ClipperLib::Path> paths;
  std::vector<Eigen::Vector2d> lo(orig.size()), hi(orig.size());
  double area = 0.0, extent = 0.0;
  for (size_t i = 0; i < orig.size(); ++i) {
    paths.push_back(toPath(ringOf(orig[i])));
    boxOf(orig[i], lo[i], hi[i]);
    area += (hi[i] - lo[i]).prod();
    extent += (hi[i] - lo[i]).sum();
  }
  mapping::BoxGrid index(mapping::BoxGrid::cellFor(o.index_cell, area, extent, orig.size()));
  for (size_t i = 0; i < orig.size(); ++i) index.insert(static_cast<int>(i), lo[i], hi[i]);
  const Eigen::Vector2d pad = Eigen::Vector2d::Constant(1e-4);  // Clipper's 10 um rounding
  for (size_t i = 0; i < out.size(); ++i) {
    ClipperLib::Paths cut;
    for (int j : index.query(lo[i], hi[i])) {
      if (j == static_cast<int>(i)) continue;
      // Over the boxes' overlap (where any overlap of the outlines lies) j's plane rises at most
      // this far above i's: within step_tolerance, j cuts nothing whatever the overlap is.
      const Eigen::Vector2d a = lo[i].cwiseMax(lo[j]) - pad, b = hi[i].cwiseMin(hi[j]) + pad;
      const double up = heightRange(orig[j], a, b)[1], down = heightRange(orig[i], a, b)[0];
      if (up - down < o.step_tolerance - 1e-9 * (1.0 + std::abs(up) + std::abs(down))) continue;
      const ClipperLib::Paths ov = intersect(paths[i], paths[j]);
      if (ov.empty()) continue;
      if (heightNear(orig[j], ov) - heightNear(orig[i], ov) > o.step_tolerance) cut.push_back(paths[j]);
    }
    if (!cut.empty()) subtract(out[i], cut, extra, o.min_area);
  }
  out.insert(out.end(), extra.begin(), extra.end());
  out.erase(std::remove_if(out.begin(), out.end(), [](const Polygon3& p) { return p.vertices.size() < 3; }), out.end());
  return out;
}

}  // namespace polygmap::planning
