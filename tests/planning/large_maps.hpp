#pragma once
// Large polygon maps for the planner's spatial index (bench and tests): a staircase amid
// clutter spread at a constant density, and a spiral whose treads stack turn over turn.

#include <cmath>
#include <random>
#include <vector>

#include "polygmap/core/polygon.hpp"
#include "stair_polygons.hpp"

namespace polygmap::test {

/// A 10-step staircase (0.13 x 0.28 m, floor id 1 in front, 2.5 m) and `n` polygons in all:
/// the rest random 0.1-0.6 m squares at random heights (-1..2 m) at about one per m^2 outside
/// the staircase's corridor (x in [-3, 4], |y| < 2), so the map's extent grows with sqrt(n).
/// With `near` the clutter also falls inside the corridor (polygons the plan meets).
inline std::vector<Polygon3> clutteredStairs(int n, unsigned seed = 1, bool near = false) {
  Stairs s;
  s.steps = 10;
  std::vector<Polygon3> out = stairPolygons(s);
  std::mt19937 rng(seed);
  const double half = 0.5 * std::max(10.0, std::sqrt(static_cast<double>(n)));
  std::uniform_real_distribution<double> xy(-half, half), size(0.1, 0.6), z(-1.0, 2.0), cx(-3.0, 4.0), cy(-2.0, 2.0);
  int id = static_cast<int>(out.size()) + 1;
  while (static_cast<int>(out.size()) < n) {
    double x = xy(rng), y = xy(rng);
    if (near && out.size() % 4 == 0) {
      x = cx(rng);
      y = cy(rng);
    } else if (x > -3.0 && x < 4.0 && std::abs(y) < 2.0) {
      continue;
    }
    const double w = size(rng), h = size(rng);
    out.push_back(rect(x, x + w, y, y + h, z(rng), id++));
  }
  return out;
}

/// A spiral of n - 1 wedge treads of 22 deg (spiralPolygons: rise 0.13 m, inner radius 0.5 m,
/// 1 m wide) and its floor: past 16 treads each turn stacks over the one below, so every
/// place of it has about n / 16 polygons over it.
inline std::vector<Polygon3> stackedSpiral(int n) { return spiralPolygons(n - 1, 22.0, 0.13, 0.5, 1.0); }

}  // namespace polygmap::test
