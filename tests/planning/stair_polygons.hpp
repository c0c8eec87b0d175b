#pragma once
// Hand-built map polygons of straight staircases for the planning tests (no simulator needed):
// the geometry of sim/stair_scene.hpp's StairSpec (stair frame = world): tread k's top at
// z = k rise, its open part x in [(k-1) run - nosing, k run - nosing] (the slab protrudes `nosing`
// over tread k-1), the top tread/landing keeps its back edge; descending treads protrude
// `nosing` over the next lower one. Floors extend 2.5 m in front and behind.

#include <cmath>
#include <vector>

#include "polygmap/core/polygon.hpp"

namespace polygmap::test {

struct Stairs {
  int steps = 4;
  double rise = 0.13, run = 0.28, nosing = 0.0, width = 1.0;
  double landing_depth = 0.0;  // > 0: step N is a landing of this depth
  int down_steps = 0;
  double down_rise = 0.13, down_run = 0.28;
};

inline Polygon3 rect(double x0, double x1, double y0, double y1, double z, int id) {
  Polygon3 p;
  p.vertices = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
  p.normal = Eigen::Vector3d::UnitZ();
  p.offset = z;
  p.area = (x1 - x0) * (y1 - y0);
  p.id = id;
  return p;
}

/// Surfaces in route order: floor (id 1), treads (2..), landing, descending treads, floor_end.
inline std::vector<Polygon3> stairPolygons(const Stairs& s) {
  std::vector<Polygon3> out;
  const double hw = 0.5 * s.width;
  int id = 1;
  out.push_back(rect(-2.5, -s.nosing, -hw - 1.0, hw + 1.0, 0.0, id++));
  const int up = s.landing_depth > 0 ? s.steps - 1 : s.steps;
  double x_end = 0.0;
  for (int k = 1; k <= up; ++k) {
    const bool top = k == s.steps;
    const double x0 = (k - 1) * s.run - s.nosing;
    const double x1 = top ? k * s.run : k * s.run - s.nosing;
    out.push_back(rect(x0, x1, -hw, hw, k * s.rise, id++));
    x_end = x1;
  }
  double z = up * s.rise;
  if (s.landing_depth > 0) {
    z = s.steps * s.rise;
    const double x0 = (s.steps - 1) * s.run - s.nosing;
    const double xl = (s.steps - 1) * s.run + s.landing_depth;
    out.push_back(rect(x0, xl + (s.down_steps > 0 ? s.nosing : 0.0), -hw, hw, z, id++));
    for (int j = 1; j <= s.down_steps; ++j) {
      const double x0d = xl + (j - 1) * s.down_run + s.nosing;
      const double x1d = xl + j * s.down_run + s.nosing;
      const double zj = z - j * s.down_rise;
      if (zj <= 1e-9) {
        out.push_back(rect(x0d, x0d + 2.5, -hw - 1.0, hw + 1.0, 0.0, id++));  // floor_end
        return out;
      }
      out.push_back(rect(x0d, x1d, -hw, hw, zj, id++));
      x_end = x1d;
    }
  }
  (void)x_end;
  return out;
}

/// sim/stair_scene's spiral: centre (0, r_mid), first riser at the origin facing +x, tread k the
/// wedge between angles phi0 + (k-1) a and phi0 + k a (left turn), top at k rise; floor id 1.
inline std::vector<Polygon3> spiralPolygons(int steps, double a_deg, double rise, double r_in, double width) {
  const double a = a_deg * M_PI / 180.0, r_out = r_in + width, r_mid = r_in + 0.5 * width;
  const Eigen::Vector2d c(0.0, r_mid);
  const double phi0 = -M_PI / 2;
  std::vector<Polygon3> out{rect(-2.5, 0.0, -2.0, 2.0, 0.0, 1)};
  for (int k = 1; k <= steps; ++k) {
    Polygon3 p;
    const double z = k * rise;
    const double a0 = phi0 + (k - 1) * a, a1 = phi0 + k * a;
    const int n = 4;
    for (int i = 0; i <= n; ++i) {
      const double t = a0 + (a1 - a0) * i / n;
      p.vertices.emplace_back(c.x() + r_out * std::cos(t), c.y() + r_out * std::sin(t), z);
    }
    p.vertices.emplace_back(c.x() + r_in * std::cos(a1), c.y() + r_in * std::sin(a1), z);
    p.vertices.emplace_back(c.x() + r_in * std::cos(a0), c.y() + r_in * std::sin(a0), z);
    p.normal = Eigen::Vector3d::UnitZ();
    p.offset = z;
    p.area = 0.5 * a * (r_out * r_out - r_in * r_in);
    p.id = k + 1;
    out.push_back(p);
  }
  return out;
}

}  // namespace polygmap::test
