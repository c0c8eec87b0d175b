#include "polygmap/mapping/polygon_ops.hpp"

#include <algorithm>
#include <cmath>

#include <polyclipping/clipper.hpp>

#include "polygmap/core/simple_polygon.hpp"

namespace polygmap::mapping {

namespace {

ClipperLib::Path toPath(const Ring2& r) {
  ClipperLib::Path p;
  p.reserve(r.size());
  for (const auto& v : r) {
    p.emplace_back(static_cast<ClipperLib::cInt>(std::llround(v.x() * kClipperScale)),
                   static_cast<ClipperLib::cInt>(std::llround(v.y() * kClipperScale)));
  }
  if (!ClipperLib::Orientation(p)) ClipperLib::ReversePath(p);  // union/intersection need CCW
  return p;
}

Ring2 fromPath(const ClipperLib::Path& p) {
  Ring2 r;
  r.reserve(p.size());
  for (const auto& q : p) r.emplace_back(static_cast<double>(q.X) / kClipperScale, static_cast<double>(q.Y) / kClipperScale);
  return r;
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double ringArea(const Ring2& r) { return signedArea(r); }

}  // namespace

Ring2 projectXY(const Polygon3& p) {
  Ring2 r;
  r.reserve(p.vertices.size());
  for (const auto& v : p.vertices) r.emplace_back(v.x(), v.y());
  return r;
}

const char* toString(PolygonDefect d) {
  switch (d) {
    case PolygonDefect::None: return "ok";
    case PolygonDefect::TooFewVertices: return "fewer than 3 vertices";
    case PolygonDefect::NonFinite: return "non-finite vertex or plane";
    case PolygonDefect::Collinear: return "zero area (collinear vertices)";
    case PolygonDefect::SelfIntersecting: return "self-intersecting outline";
    case PolygonDefect::TooSteep: return "plane too steep to walk on";
    case PolygonDefect::TooSmall: return "smaller than mapping.min_area";
  }
  return "unknown";
}

PolygonDefect checkPolygon(const Polygon3& p, double max_tilt_rad) {
  if (p.vertices.size() < 3) return PolygonDefect::TooFewVertices;
  for (const auto& v : p.vertices) {
    if (!v.allFinite()) return PolygonDefect::NonFinite;
  }
  if (!p.normal.allFinite() || !std::isfinite(p.offset)) return PolygonDefect::NonFinite;
  const double nn = p.normal.norm();
  if (nn < 1e-9) return PolygonDefect::NonFinite;
  const Ring2 r = projectXY(p);
  double extent = 0.0;
  for (const auto& v : r) extent = std::max(extent, (v - r.front()).norm());
  // All vertices on one line (distance to the line through the vertex farthest from the first).
  size_t far = 0;
  for (size_t i = 1; i < r.size(); ++i) {
    if ((r[i] - r[0]).norm() > (r[far] - r[0]).norm()) far = i;
  }
  double off_line = 0.0;
  if (far > 0) {
    for (const auto& v : r) off_line = std::max(off_line, std::abs(cross(r[0], r[far], v)) / (r[far] - r[0]).norm());
  }
  if (off_line <= 1e-9 * std::max(1.0, extent)) return PolygonDefect::Collinear;
  if (!isSimpleRing(r)) return PolygonDefect::SelfIntersecting;
  // A simple outline of (numerically) zero area: a sliver.
  if (std::abs(ringArea(r)) <= std::max(1e-12, 1e-9 * extent * extent)) return PolygonDefect::Collinear;
  if (p.normal.z() / nn < std::cos(max_tilt_rad)) return PolygonDefect::TooSteep;
  return PolygonDefect::None;
}

bool isSimpleRing(const Ring2& in) { return isSimplePolygon(in); }

Overlap intersectXY(const Ring2& a, const Ring2& b) {
  Overlap o;
  if (a.size() < 3 || b.size() < 3) return o;
  ClipperLib::Clipper c;
  c.AddPath(toPath(a), ClipperLib::ptSubject, true);
  c.AddPath(toPath(b), ClipperLib::ptClip, true);
  ClipperLib::Paths sol;
  c.Execute(ClipperLib::ctIntersection, sol, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  for (const auto& p : sol) {
    const Ring2 r = fromPath(p);
    const double ar = ringArea(r);  // holes come out negative and subtract
    o.area += ar;
    moment += ar * ringCentroid(r);
  }
  if (o.area > 0.0) o.centroid = moment / o.area;
  else o.area = 0.0;
  return o;
}

Ring2 unionXY(const std::vector<const Ring2*>& rings, double clean_distance) {
  ClipperLib::Clipper c;
  size_t added = 0;
  for (const Ring2* r : rings) {
    if (r && r->size() >= 3) {
      c.AddPath(toPath(*r), ClipperLib::ptSubject, true);
      ++added;
    }
  }
  if (added == 0) return {};
  ClipperLib::Paths sol;
  c.Execute(ClipperLib::ctUnion, sol, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  const ClipperLib::Path* best = nullptr;
  double best_area = 0.0;
  for (const auto& p : sol) {
    const double ar = ClipperLib::Area(p);
    if (ar > best_area) {
      best_area = ar;
      best = &p;
    }
  }
  if (!best) return {};
  ClipperLib::Path out = *best;
  if (clean_distance > 0.0) {
    ClipperLib::Path cleaned;
    ClipperLib::CleanPolygon(out, cleaned, clean_distance * kClipperScale);
    if (cleaned.size() >= 3) out.swap(cleaned);
  }
  return fromPath(out);
}

Ring2 offsetXY(const Ring2& ring, double delta) {
  if (ring.size() < 3) return {};
  ClipperLib::ClipperOffset off(2.0);
  off.AddPath(toPath(ring), ClipperLib::jtMiter, ClipperLib::etClosedPolygon);
  ClipperLib::Paths sol;
  off.Execute(sol, delta * kClipperScale);
  const ClipperLib::Path* best = nullptr;
  double best_area = 0.0;
  for (const auto& p : sol) {
    const double a = ClipperLib::Area(p);
    if (a > best_area) {
      best_area = a;
      best = &p;
    }
  }
  return best ? fromPath(*best) : Ring2{};
}

Ring2 convexHull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  Ring2 h(2 * pts.size());
  size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 0.0) --k;
    h[k++] = p;
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

Eigen::Vector2d ringCentroid(const Ring2& r) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  if (r.empty()) return mean;
  for (const auto& v : r) mean += v;
  mean /= static_cast<double>(r.size());
  // Shoelace centroid about the vertex mean (better conditioned far from the origin).
  double a = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < r.size(); ++i) {
    const Eigen::Vector2d p = r[i] - mean;
    const Eigen::Vector2d q = r[(i + 1) % r.size()] - mean;
    const double w = p.x() * q.y() - q.x() * p.y();
    a += w;
    c += w * (p + q);
  }
  if (std::abs(a) < 1e-15) return mean;
  return mean + c / (3.0 * a);
}

double iouXY(const Ring2& a, const Ring2& b) {
  const double aa = std::abs(ringArea(a)), ab = std::abs(ringArea(b));
  const double inter = intersectXY(a, b).area;
  const double uni = aa + ab - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

}  // namespace polygmap::mapping
