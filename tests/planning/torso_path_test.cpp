// The torso path along a turning staircase (stairTorsoPath) on hand-built maps: a left spiral of
// wedge treads gets a path through the tread centroids turning by the wedge angle per tread, and
// the planner walks it with every foot on a tread; straight stairs keep the straight path.
#include <cmath>

#include <gtest/gtest.h>

#include "polygmap/planning/footstep_planner.hpp"
#include "polygmap/planning/torso_path.hpp"
#include "stair_polygons.hpp"

using namespace polygmap;
using namespace polygmap::planning;

namespace {

/// sim/stair_scene's spiral: centre (0, r_mid), first riser at the origin facing +x, tread k the
/// wedge between angles phi0 + (k-1) a and phi0 + k a (left turn), top at k rise; floor id 1.
std::vector<Polygon3> spiralPolygons(int steps, double a_deg, double rise, double r_in, double width) {
  const double a = a_deg * M_PI / 180.0, r_out = r_in + width, r_mid = r_in + 0.5 * width;
  const Eigen::Vector2d c(0.0, r_mid);
  const double phi0 = -M_PI / 2;
  std::vector<Polygon3> out{test::rect(-2.5, 0.0, -2.0, 2.0, 0.0, 1)};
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

TorsoPose startAt(double x, double y = 0.0, double yaw = 0.0) {
  TorsoPose t;
  t.position = {x, y, 0.72};
  t.yaw = yaw;
  return t;
}

}  // namespace

TEST(TorsoPath, FollowsASpiralThroughTheTreadCentroids) {
  const auto polys = spiralPolygons(8, 22.0, 0.15, 0.25, 0.9);
  const PlanningParams pp;
  std::string why;
  const auto path = stairTorsoPath(polys, startAt(-0.8), pp, {}, &why);
  ASSERT_EQ(path.size(), 8u) << why;  // the 8 centroids (no tail by default)
  const Eigen::Vector2d centre(0.0, 0.7);
  // Wedge centroid radius: (2/3) (R^3 - r^3) / (R^2 - r^2) sin(a/2) / (a/2).
  const double a = 22.0 * M_PI / 180.0;
  const double rc = 2.0 / 3.0 * (std::pow(1.15, 3) - std::pow(0.25, 3)) / (1.15 * 1.15 - 0.25 * 0.25) * std::sin(a / 2) / (a / 2);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector2d q = path[k].position.head<2>() - centre;
    EXPECT_NEAR(q.norm(), rc, 2e-3) << k;
    const double ang = std::atan2(q.y(), q.x());
    EXPECT_NEAR(std::remainder(ang - (-M_PI / 2 + (k + 0.5) * a), 2 * M_PI), 0.0, 1e-3) << k;
    EXPECT_NEAR(path[k].position.z(), (k + 1) * 0.15 + pp.torso_height, 1e-9) << k;
  }
  // Interior headings are tangent to the circle (central differences of centroids on one
  // circle; the first pose's neighbour is the start, off the circle): the turn per tread is a.
  for (int k = 2; k + 1 < 8; ++k) {
    EXPECT_NEAR(std::remainder(path[k].yaw - path[k - 1].yaw, 2 * M_PI), a, 1e-3) << k;
    const Eigen::Vector2d q = path[k].position.head<2>() - centre;
    EXPECT_NEAR(std::remainder(path[k].yaw - (std::atan2(q.y(), q.x()) + M_PI / 2), 2 * M_PI), 0.0, 1e-3) << k;
  }
  // With a tail, the path continues straight along the last heading.
  StairPathOptions o;
  o.tail = 0.5;
  const auto tailed = stairTorsoPath(polys, startAt(-0.8), pp, o);
  ASSERT_EQ(tailed.size(), 9u);
  EXPECT_NEAR((tailed[8].position - tailed[7].position).head<2>().norm(), 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(tailed[8].yaw, tailed[7].yaw);
}

TEST(TorsoPath, StraightStairsKeepTheStraightPath) {
  test::Stairs s;
  std::string why;
  EXPECT_TRUE(stairTorsoPath(test::stairPolygons(s), startAt(-0.5), PlanningParams(), {}, &why).empty());
  EXPECT_NE(why.find("does not turn"), std::string::npos) << why;
  // Bad input: an explicit reason, no path.
  EXPECT_TRUE(stairTorsoPath({}, startAt(-0.5), PlanningParams(), {}, &why).empty());
  EXPECT_NE(why.find("no surface"), std::string::npos) << why;
  EXPECT_TRUE(stairTorsoPath(test::stairPolygons(s), startAt(std::nan("")), PlanningParams(), {}, &why).empty());
  EXPECT_NE(why.find("not finite"), std::string::npos) << why;
}

TEST(TorsoPath, ThePlannerClimbsTheSpiralAlongItWithEveryFootOnItsTread) {
  const auto polys = spiralPolygons(8, 22.0, 0.15, 0.25, 0.9);
  for (const char* gait : {"DS", "SS"}) {
    PlanningParams pp;
    pp.gait = gait;
    const FootstepPlanner planner(pp, HumanoidDimensions());
    const TorsoPose start = startAt(-0.5);
    const auto path = stairTorsoPath(polys, start, pp);
    ASSERT_FALSE(path.empty());
    const Plan p = planner.plan(polys, start, path);
    ASSERT_TRUE(p.ok) << gait << ": " << p.message();
    // Every tread 2..9 (ids) is stepped on, in order, and every sole's centre is on its tread.
    int last_id = 1;
    const StairTerrain terrain(polys);
    for (const auto& s : p.steps) {
      EXPECT_GE(s.footstep.tread_id, last_id) << gait << " step " << s.index;
      last_id = std::max(last_id, s.footstep.tread_id);
      const auto r = footprint(FootGeometry(), s.footstep.position.head<2>(), s.footstep.yaw);
      const int k = terrain.surfaceAt(r.centre);
      ASSERT_GE(k, 0);
      EXPECT_EQ(terrain.surfaces()[k].id, s.footstep.tread_id) << gait << " step " << s.index;
    }
    EXPECT_EQ(last_id, 9) << gait;
  }
}
