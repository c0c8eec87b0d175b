#pragma once
// Helpers shared by the scene tests: surface lookup, polygon bounds and simplicity.

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/scene.hpp"

namespace polygmap::sim::test {

inline const Surface* surfaceNamed(const Scene& s, const std::string& name) {
  for (const auto& x : s.surfaces) {
    if (x.name == name) return &x;
  }
  return nullptr;
}

struct Bounds {
  Eigen::Vector2d lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Eigen::Vector2d hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
};

inline Bounds boundsXY(const Polygon3& p) {
  Bounds b;
  for (const auto& v : p.vertices) {
    b.lo = b.lo.cwiseMin(v.head<2>());
    b.hi = b.hi.cwiseMax(v.head<2>());
  }
  return b;
}

inline std::vector<Eigen::Vector2d> xyOf(const Polygon3& p) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& v : p.vertices) out.push_back(v.head<2>());
  return out;
}

inline double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

/// True when segments ab and cd properly cross or touch (tolerance eps).
inline bool segmentsTouch(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, const Eigen::Vector2d& d,
                          double eps = 1e-12) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a), d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if (((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps))) return true;
  auto onSeg = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r, double dd) {
    return std::abs(dd) <= eps && r.x() >= std::min(p.x(), q.x()) - eps && r.x() <= std::max(p.x(), q.x()) + eps &&
           r.y() >= std::min(p.y(), q.y()) - eps && r.y() <= std::max(p.y(), q.y()) + eps;
  };
  return onSeg(a, b, c, d1) || onSeg(a, b, d, d2) || onSeg(c, d, a, d3) || onSeg(c, d, b, d4);
}

/// A simple polygon: distinct vertices, no two non-adjacent edges touching.
inline bool isSimple(const std::vector<Eigen::Vector2d>& p) {
  const size_t n = p.size();
  if (n < 3) return false;
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      if ((p[i] - p[j]).norm() < 1e-12) return false;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;
      if (segmentsTouch(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) return false;
    }
  }
  return true;
}

}  // namespace polygmap::sim::test
