#pragma once
// The visible tops by a scan of every pair of surfaces (no spatial index, no height bound): the
// reference tests/planning/terrain_index_test.cpp holds planning::visibleTops to.
#include <polyclipping/clipper.hpp>

#include <algorithm>
#include <cmath>

#include "polygmap/planning/visible_tops.hpp"

namespace polygmap::test::scan_tops {

using namespace polygmap::planning;
constexpr double kScale = 1e5;  // Clipper integer units: 10 um

inline ClipperLib::Path toPath(const std::vector<Eigen::Vector2d>& ring) {
  ClipperLib::Path p;
  for (const auto& v : ring) p.emplace_back(static_cast<ClipperLib::cInt>(std::llround(v.x() * kScale)), static_cast<ClipperLib::cInt>(std::llround(v.y() * kScale)));
  if (!ClipperLib::Orientation(p)) ClipperLib::ReversePath(p);
  return p;
}

inline std::vector<Eigen::Vector2d> ringOf(const Polygon3& p) {
  std::vector<Eigen::Vector2d> r;
  for (const auto& v : p.vertices) r.emplace_back(v.x(), v.y());
  return r;
}

inline bool valid(const Polygon3& p) { return p.vertices.size() >= 3 && std::abs(p.normal.z()) > 1e-6 && p.normal.z() > 0; }

/// Height of p's plane over the XY overlap of p and q: the plane at q's vertices inside p, or at
/// p's centroid (planar tops: any point of the overlap serves; the max over q's vertices is used).
inline double heightNear(const Polygon3& p, const ClipperLib::Paths& overlap) {
  double z = -1e300;
  for (const auto& path : overlap) {
    for (const auto& v : path) z = std::max(z, p.heightAt(v.X / kScale, v.Y / kScale));
  }
  return z;
}

/// p minus `cut` (Clipper difference); false (p unchanged) when the result has a hole.
inline bool subtract(Polygon3& p, const ClipperLib::Paths& cut, std::vector<Polygon3>& extra, double min_area) {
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

inline ClipperLib::Paths intersect(const ClipperLib::Path& a, const ClipperLib::Path& b) {
  ClipperLib::Clipper c;
  c.AddPath(a, ClipperLib::ptSubject, true);
  c.AddPath(b, ClipperLib::ptClip, true);
  ClipperLib::Paths out;
  c.Execute(ClipperLib::ctIntersection, out, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  return out;
}


inline std::vector<Polygon3> scanVisibleTops(const std::vector<Polygon3>& polygons, const std::vector<StanceContact>& stance,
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
    for (auto* list : {&out, &extra}) {
      for (size_t i = 0; i < list->size(); ++i) {
        Polygon3& p = (*list)[i];
        if (p.vertices.empty()) continue;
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
  const std::vector<Polygon3> orig = out;
  std::vector<ClipperLib::Path> paths;
  std::vector<Eigen::Vector4d> box;  // x0, y0, x1, y1
  for (const auto& p : orig) {
    paths.push_back(toPath(ringOf(p)));
    Eigen::Vector4d b(1e300, 1e300, -1e300, -1e300);
    for (const auto& v : p.vertices) b = Eigen::Vector4d(std::min(b[0], v.x()), std::min(b[1], v.y()), std::max(b[2], v.x()), std::max(b[3], v.y()));
    box.push_back(b);
  }
  for (size_t i = 0; i < out.size(); ++i) {
    ClipperLib::Paths cut;
    for (size_t j = 0; j < orig.size(); ++j) {
      if (j == i || box[j][0] > box[i][2] || box[j][2] < box[i][0] || box[j][1] > box[i][3] || box[j][3] < box[i][1]) continue;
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

}  // namespace polygmap::test::scan_tops
