// visibleTops: overlapping mapped treads resolved in favour of the higher one, nothing above a
// stance sole inside its footprint, and the planner then places feet clear of the overlap.
#include <gtest/gtest.h>

#include "polygmap/planning/footstep_planner.hpp"
#include "polygmap/planning/visible_tops.hpp"
#include "stair_polygons.hpp"

using namespace polygmap;
using namespace polygmap::planning;

namespace {

double xMin(const Polygon3& p) {
  double x = 1e9;
  for (const auto& v : p.vertices) x = std::min(x, v.x());
  return x;
}
double xMax(const Polygon3& p) {
  double x = -1e9;
  for (const auto& v : p.vertices) x = std::max(x, v.x());
  return x;
}
const Polygon3* byId(const std::vector<Polygon3>& v, int id) {
  for (const auto& p : v) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

}  // namespace

TEST(VisibleTops, TheHigherTreadKeepsAnOverlapAndTheLowerLosesIt) {
  // Tread A (z 0.13) mapped 2.1 cm past its front edge x = 0.28, tread B (z 0.26) 2.4 cm back.
  const std::vector<Polygon3> polys{test::rect(-0.01, 0.301, -0.5, 0.5, 0.13, 2), test::rect(0.256, 0.56, -0.5, 0.5, 0.26, 3)};
  const auto tops = visibleTops(polys);
  ASSERT_EQ(tops.size(), 2u);
  const Polygon3* a = byId(tops, 2);
  const Polygon3* b = byId(tops, 3);
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(xMax(*a), 0.256, 1e-4);  // cut back to the higher tread's outline
  EXPECT_NEAR(xMin(*a), -0.01, 1e-4);
  EXPECT_NEAR(xMin(*b), 0.256, 1e-4);  // unchanged
  EXPECT_NEAR(a->area, 0.266 * 1.0, 1e-4);
  for (const auto& v : a->vertices) EXPECT_NEAR(v.z(), 0.13, 1e-9);
  // Level neighbours (within step_tolerance) are left as they are.
  const std::vector<Polygon3> level{test::rect(0, 1, 0, 1, 0.0, 1), test::rect(0.5, 1.5, 0, 1, 0.01, 2)};
  const auto same = visibleTops(level);
  ASSERT_EQ(same.size(), 2u);
  EXPECT_NEAR(xMax(*byId(same, 1)), 1.0, 1e-9);
}

TEST(VisibleTops, NothingHigherInsideAStanceSole) {
  // The sole stands on tread 2 (z 0.13) with its toe at x = 0.27; tread 3's outline reaches back
  // to x = 0.25 (over the toe): the measured contact wins, tread 3 starts past the toe.
  const std::vector<Polygon3> polys{test::rect(0.0, 0.28, -0.5, 0.5, 0.13, 2), test::rect(0.25, 0.56, -0.5, 0.5, 0.26, 3)};
  const FootGeometry foot;
  const RotatingRectangle r = footprint(foot, Eigen::Vector2d(0.27 - foot.ankle_to_toe, 0.1), 0.0);
  const auto tops = visibleTops(polys, {{r, 0.13}});
  // Step 1 notches tread 3 around the sole (+3 mm); step 2 then cuts tread 2 by the notched
  // tread 3, so tread 2 keeps the area under the sole.
  const StairTerrain t(tops);
  for (const auto& c : r.corners()) {
    const Eigen::Vector2d q = c + (r.centre - c).normalized() * 1e-3;  // just inside the sole
    const int k = t.surfaceAt(q);
    ASSERT_GE(k, 0) << q.transpose();
    EXPECT_NEAR(t.height(k, q), 0.13, 1e-9) << q.transpose();
  }
  // Tread 3 still exists beside the sole (the notch does not remove the rest).
  const Polygon3* b = byId(tops, 3);
  ASSERT_NE(b, nullptr);
  EXPECT_NEAR(xMin(*b), 0.25, 1e-4);
  EXPECT_NEAR(xMax(*b), 0.56, 1e-4);
  // The ground under a sole mapped 5 mm above its estimated height is that ground: kept whole.
  const std::vector<Polygon3> floor{test::rect(-1, 1, -1, 1, 0.005, 1)};
  const auto ground = visibleTops(floor, {{footprint(foot, Eigen::Vector2d(0.9 - foot.ankle_to_toe, 0.0), 0.0), 0.0}});
  ASSERT_EQ(ground.size(), 1u);
  EXPECT_EQ(ground[0].vertices.size(), 4u);
  // A sole deep inside a higher surface (a gross inconsistency) leaves it unchanged: no hole.
  const std::vector<Polygon3> big{test::rect(-1, 1, -1, 1, 0.5, 7)};
  const auto kept = visibleTops(big, {{footprint(foot, Eigen::Vector2d::Zero(), 0.0), 0.0}});
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].vertices.size(), 4u);
}

TEST(VisibleTops, ThePlannerStepsClearOfOverlappingMappedTreads) {
  // The stairs_4 geometry with every tread mapped 2 cm past both edges (overlapping the next).
  test::Stairs s;
  auto polys = test::stairPolygons(s);
  for (size_t i = 1; i < polys.size(); ++i) {
    for (auto& v : polys[i].vertices) v.x() += v.x() > xMin(polys[i]) + 0.1 ? 0.02 : -0.02;
  }
  const PlanningParams pp;
  const FootstepPlanner planner(pp, HumanoidDimensions{});
  TorsoPose start;
  start.position = {-0.3, 0.0, 0.72};
  const Plan p = planner.plan(polys, start);
  ASSERT_TRUE(p.ok) << p.message();
  // Every sole lies inside its tread and outside every higher tread's mapped outline.
  const FootGeometry foot;
  for (const auto& st : p.steps) {
    for (const auto& c : footprint(foot, st.footstep.position.head<2>(), st.footstep.yaw).corners()) {
      for (const auto& q : polys) {
        if (q.vertices[0].z() > st.footstep.position.z() + 0.02) {
          EXPECT_FALSE(c.x() > xMin(q) + 1e-6 && c.x() < xMax(q) && std::abs(c.y()) < 0.5) << "step " << st.index << " in " << q.id;
        }
      }
    }
  }
}
