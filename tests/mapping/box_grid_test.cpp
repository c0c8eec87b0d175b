// BoxGrid, the spatial index of the polygon map and of the planner's terrain: every query
// lists exactly the boxes a scan of all of them finds, each once, after inserts and erases.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <map>
#include <random>
#include <set>

#include "polygmap/mapping/box_grid.hpp"

using namespace polygmap::mapping;

namespace {

struct Box {
  Eigen::Vector2d lo, hi;
};

std::vector<int> scan(const std::map<int, Box>& boxes, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  std::vector<int> out;
  for (const auto& [k, b] : boxes) {
    if (boxesMeet(lo, hi, b.lo, b.hi)) out.push_back(k);
  }
  return out;
}

}  // namespace

TEST(BoxGrid, QueriesListWhatAScanOfEveryBoxFinds) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-10.0, 10.0), size(0.0, 3.0);
  for (double cell : {0.25, 0.5, 2.0, 1e9}) {
    BoxGrid grid(cell);
    std::map<int, Box> boxes;
    for (int k = 0; k < 400; ++k) {
      const Eigen::Vector2d lo(pos(rng), pos(rng));
      const Box b{lo, lo + Eigen::Vector2d(size(rng), size(rng))};
      grid.insert(3 * k + 1, b.lo, b.hi);  // sparse keys
      boxes[3 * k + 1] = b;
    }
    for (int k = 0; k < 400; k += 3) {
      grid.erase(3 * k + 1);
      boxes.erase(3 * k + 1);
    }
    grid.erase(-5);  // absent: nothing
    ASSERT_EQ(grid.size(), boxes.size());
    for (int q = 0; q < 300; ++q) {
      const Eigen::Vector2d lo(pos(rng), pos(rng));
      const Eigen::Vector2d hi = lo + Eigen::Vector2d(size(rng), size(rng)) * (q % 3 == 0 ? 0.0 : 1.0);  // points too
      const std::vector<int> want = scan(boxes, lo, hi);
      EXPECT_EQ(grid.query(lo, hi), want) << "cell " << cell << " query " << q;
      std::vector<int> seen;
      grid.forEach(lo, hi, [&](int k) { seen.push_back(k); });
      EXPECT_EQ(std::set<int>(seen.begin(), seen.end()).size(), seen.size()) << "a box visited twice";
      std::sort(seen.begin(), seen.end());
      EXPECT_EQ(seen, want);
    }
  }
}

TEST(BoxGrid, TouchingBoxesMeetAndNonFiniteQueriesMeetNothing) {
  BoxGrid grid(0.5);
  grid.insert(1, {0.0, 0.0}, {1.0, 1.0});
  grid.insert(2, {1.0, 0.0}, {2.0, 1.0});  // shares the edge x = 1 (a cell boundary too)
  EXPECT_EQ(grid.query({1.0, 0.5}, {1.0, 0.5}), (std::vector<int>{1, 2}));
  EXPECT_EQ(grid.query({2.0 + 1e-12, 0.5}, {3.0, 0.5}), std::vector<int>{});
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(grid.query({nan, 0.0}, {1.0, 1.0}).empty());
  EXPECT_TRUE(grid.query({-inf, -inf}, {inf, inf}).empty());
  // A far query is clamped to the grid's edge cells, not an endless loop.
  EXPECT_TRUE(grid.query({1e300, 1e300}, {1e300, 1e300}).empty());
  EXPECT_EQ(grid.maxPerCell(), 2u);  // the cells at x = 1 hold both boxes
  grid.clear();
  EXPECT_EQ(grid.size(), 0u);
  EXPECT_TRUE(grid.query({0.0, 0.0}, {2.0, 1.0}).empty());
}

TEST(BoxGrid, CellForKeepsCellsPerBoxBounded) {
  // 100 boxes of 0.2 x 0.2 m: the minimum cell stands.
  EXPECT_DOUBLE_EQ(BoxGrid::cellFor(0.5, 100 * 0.04, 100 * 0.4, 100), 0.5);
  // 100 slivers 1000 m x 0.01 m: the cell grows to sum(w + h) / 16 n (~62.5 m), about 16 cells each.
  const double c = BoxGrid::cellFor(0.5, 100 * 10.0, 100 * 1000.01, 100);
  EXPECT_NEAR(c, 1000.01 / 16.0, 1e-9);
  EXPECT_LE(1000.0 / c + 1.0, 33.0);
  // 10 boxes of 1 km x 1 km: sqrt(sum(w h) / 16 n) = 250 m, (1000 / 250 + 1)^2 = 25 cells each.
  EXPECT_NEAR(BoxGrid::cellFor(0.5, 10 * 1e6, 10 * 2000.0, 10), 250.0, 1e-9);
}
