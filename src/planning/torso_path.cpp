#include "polygmap/planning/torso_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "polygmap/planning/swing_clearance.hpp"

namespace polygmap::planning {

namespace {

/// Area centroid of a simple ring (the vertex mean for a degenerate one).
Eigen::Vector2d centroid(const std::vector<Eigen::Vector2d>& ring) {
  double a = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  const size_t n = ring.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = ring[i];
    const Eigen::Vector2d& q = ring[(i + 1) % n];
    const double w = p.x() * q.y() - q.x() * p.y();
    a += w;
    c += w * (p + q);
  }
  if (std::abs(a) < 1e-12) {
    c.setZero();
    for (const auto& p : ring) c += p;
    return c / std::max<size_t>(1, n);
  }
  return c / (3.0 * a);
}

double pointSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double L2 = e.squaredNorm();
  const double t = L2 > 0 ? std::clamp((p - a).dot(e) / L2, 0.0, 1.0) : 0.0;
  return (a + t * e - p).norm();
}

/// Smallest distance between two rings (vertex to edge, both ways; 0 when a vertex is inside).
double ringDistance(const std::vector<Eigen::Vector2d>& A, const std::vector<Eigen::Vector2d>& B) {
  double d = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    const auto& P = pass == 0 ? A : B;
    const auto& Q = pass == 0 ? B : A;
    for (const auto& p : P) {
      if (pointInPolygon(Q, p)) return 0.0;
      for (size_t i = 0; i < Q.size(); ++i) d = std::min(d, pointSegment(p, Q[i], Q[(i + 1) % Q.size()]));
    }
  }
  return d;
}

}  // namespace

std::vector<TorsoPose> stairTorsoPath(const std::vector<Polygon3>& polygons, const TorsoPose& start, const PlanningParams& P,
                                      const StairPathOptions& o, std::string* why) {
  auto none = [&](const char* reason) {
    if (why) *why = reason;
    return std::vector<TorsoPose>{};
  };
  if (!start.position.allFinite() || !std::isfinite(start.yaw)) return none("start torso pose is not finite");
  const StairTerrain terrain(polygons);
  const auto& S = terrain.surfaces();
  int cur = terrain.surfaceAt(start.position.head<2>());
  if (cur < 0) return none("no surface under the torso");
  std::vector<Eigen::Vector2d> c(S.size());
  std::vector<double> z(S.size());
  for (size_t k = 0; k < S.size(); ++k) {
    c[k] = centroid(S[k].ring);
    z[k] = terrain.height(static_cast<int>(k), c[k]);
  }
  // Chain the step surfaces. The start surface is entered at the torso, not at its centroid
  // (the floor's centroid can be anywhere).
  std::vector<int> chain;
  std::vector<bool> used(S.size(), false);
  used[cur] = true;
  Eigen::Vector2d p = start.position.head<2>();
  Eigen::Vector2d h(std::cos(start.yaw), std::sin(start.yaw));
  double z_cur = terrain.height(cur, p);
  const double max_dz = std::max(P.max_step_up, P.max_step_down);
  while (static_cast<int>(chain.size()) < o.max_surfaces) {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < S.size(); ++j) {
      if (used[j]) continue;
      const double dz = std::abs(z[j] - z_cur);
      if (dz <= P.level_tolerance || dz > max_dz + 1e-9) continue;  // a step up or down only
      const Eigen::Vector2d v = c[j] - p;
      const double d = v.norm();
      if (d < 1e-6 || std::acos(std::clamp(v.dot(h) / d, -1.0, 1.0)) > o.max_ahead_angle) continue;
      if (d >= best_d || ringDistance(S[cur].ring, S[j].ring) > o.adjacency) continue;
      best = static_cast<int>(j);
      best_d = d;
    }
    if (best < 0) break;
    used[best] = true;
    chain.push_back(best);
    h = (c[best] - p).normalized();
    p = c[best];
    z_cur = z[best];
    cur = best;
  }
  if (chain.empty()) return none("no step surface adjacent to the start surface ahead");

  // Poses at the centroids, heading along the chain (central differences).
  std::vector<Eigen::Vector2d> pts{start.position.head<2>()};
  for (int k : chain) pts.push_back(c[k]);
  std::vector<TorsoPose> path;
  for (size_t i = 1; i < pts.size(); ++i) {
    const Eigen::Vector2d d = i + 1 < pts.size() ? pts[i + 1] - pts[i - 1] : pts[i] - pts[i - 1];
    TorsoPose t;
    t.position = Eigen::Vector3d(pts[i].x(), pts[i].y(), z[chain[i - 1]] + P.torso_height);
    t.yaw = std::atan2(d.y(), d.x());
    path.push_back(t);
  }
  // The first chained surface's heading is the reference (the approach may be at an angle).
  const double turn_on_stairs = std::abs(std::remainder(path.back().yaw - path.front().yaw, 2 * M_PI));
  if (turn_on_stairs < o.min_turn) return none("the staircase does not turn: the straight path is kept");
  if (o.tail > 0.0) {
    TorsoPose end = path.back();
    end.position += o.tail * Eigen::Vector3d(std::cos(end.yaw), std::sin(end.yaw), 0.0);
    path.push_back(end);
  }
  if (why) why->clear();
  return path;
}

}  // namespace polygmap::planning
