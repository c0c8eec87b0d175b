// The plan as KUAVO's controller targets (io/kuavo_targets.hpp): one swing entry per step at its
// touchdown and one double-support entry at the end of its transfer, the poses and lifts of the
// plan's steps, swing waypoints from the sampled trajectory; and the plan JSON's `kuavo` object
// written from the same targets.
#include <cmath>

#include <gtest/gtest.h>

#include "io/kuavo_targets.hpp"
#include "io/plan_json.hpp"
#include "stair_polygons.hpp"

using namespace polygmap;
using namespace polygmap::planning;

namespace {

Plan stairPlan(const char* gait) {
  PlanningParams pp;
  pp.gait = gait;
  TorsoPose t;
  t.position = {-0.17, 0.0, 0.72};
  return FootstepPlanner(pp, HumanoidDimensions()).plan(test::stairPolygons(test::Stairs()), t);
}

void expectPose(const KuavoPose& k, const Eigen::Vector3d& p, double yaw) {
  EXPECT_EQ(k[0], p.x());
  EXPECT_EQ(k[1], p.y());
  EXPECT_EQ(k[2], p.z());
  EXPECT_EQ(k[3], yaw);
}

}  // namespace

TEST(KuavoTargets, OneSwingAndOneDoubleSupportEntryPerStep) {
  const Plan p = stairPlan("DS");
  ASSERT_TRUE(p.ok) << p.message();
  ASSERT_GE(p.steps.size(), 4u);
  const KuavoTargets k = kuavoTargets(p, false);
  size_t e = 0;
  for (const PlannedStep& s : p.steps) {
    SCOPED_TRACE("step " + std::to_string(s.index));
    ASSERT_LT(e, k.size());
    EXPECT_EQ(k.time[e], s.footstep.t_touchdown);
    EXPECT_EQ(k.foot_index[e], s.footstep.side == Side::Left ? 0 : 1);
    expectPose(k.foot_pose[e], s.footstep.position, s.footstep.yaw);
    expectPose(k.torso_pose[e], s.torso.position, s.torso.yaw);
    EXPECT_EQ(k.swing_height[e], s.swing.lift);
    EXPECT_GT(k.swing_height[e], 0.0);
    EXPECT_TRUE(k.swing_waypoints[e].empty());
    ++e;
    if (s.t_transfer > 0) {
      EXPECT_EQ(k.time[e], s.footstep.t_touchdown + s.t_transfer);
      EXPECT_EQ(k.foot_index[e], 2);
      expectPose(k.torso_pose[e], s.torso.position, s.torso.yaw);
      EXPECT_EQ(k.swing_height[e], 0.0);
      ++e;
    }
  }
  EXPECT_EQ(e, k.size());
  EXPECT_EQ(k.foot_index.size(), k.size());
  EXPECT_EQ(k.foot_pose.size(), k.size());
  EXPECT_EQ(k.torso_pose.size(), k.size());
  EXPECT_EQ(k.swing_waypoints.size(), k.size());
  EXPECT_EQ(k.swing_height.size(), k.size());
  for (size_t i = 1; i < k.size(); ++i) EXPECT_GT(k.time[i], k.time[i - 1]);
}

TEST(KuavoTargets, SwingWaypointsFollowTheSampledTrajectory) {
  const Plan p = stairPlan("SS");
  ASSERT_TRUE(p.ok) << p.message();
  const KuavoTargets k = kuavoTargets(p, true);
  size_t e = 0;
  for (const PlannedStep& s : p.steps) {
    const auto [first, end] = swingSampleRange(p, s);
    ASSERT_EQ(end - first, static_cast<size_t>(std::lround((s.footstep.t_touchdown - s.footstep.t_liftoff) / p.dt)) + 1);
    ASSERT_EQ(k.swing_waypoints[e].size(), end - first);
    const bool left = s.footstep.side == Side::Left;
    for (size_t i = first; i < end; ++i) {
      const TrajectorySample& smp = p.trajectory[i];
      expectPose(k.swing_waypoints[e][i - first], left ? smp.left : smp.right, left ? smp.left_yaw : smp.right_yaw);
    }
    // The last waypoint is the touchdown target.
    EXPECT_NEAR(k.swing_waypoints[e].back()[2], s.footstep.position.z(), 1e-12);
    e += s.t_transfer > 0 ? 2 : 1;
    if (s.t_transfer > 0) EXPECT_TRUE(k.swing_waypoints[e - 1].empty());
  }
  EXPECT_EQ(e, k.size());
}

TEST(KuavoTargets, ThePlanJsonIsWrittenFromThem) {
  const Plan p = stairPlan("DS");
  ASSERT_TRUE(p.ok);
  for (bool waypoints : {false, true}) {
    const KuavoTargets k = kuavoTargets(p, waypoints);
    const nlohmann::json j = planToKuavoJson(p, waypoints);
    EXPECT_EQ(j.at("timeTrajectory").get<std::vector<double>>(), k.time);
    EXPECT_EQ(j.at("footIndexTrajectory").get<std::vector<int>>(), k.foot_index);
    EXPECT_EQ(j.at("swingHeightTrajectory").get<std::vector<double>>(), k.swing_height);
    ASSERT_EQ(j.at("footPoseTrajectory").size(), k.size());
    for (size_t i = 0; i < k.size(); ++i) {
      EXPECT_EQ(j["footPoseTrajectory"][i]["footPose"].get<KuavoPose>(), k.foot_pose[i]);
      EXPECT_EQ(j["footPoseTrajectory"][i]["torsoPose"].get<KuavoPose>(), k.torso_pose[i]);
    }
    EXPECT_EQ(j.contains("additionalFootPoseTrajectory"), waypoints);
  }
}

TEST(KuavoTargets, NoStepsNoTargets) {
  TorsoPose bad;
  bad.position.x() = std::nan("");
  const Plan none = FootstepPlanner(PlanningParams(), HumanoidDimensions()).plan(test::stairPolygons(test::Stairs()), bad);
  ASSERT_FALSE(none.ok);
  const KuavoTargets k = kuavoTargets(none, true);
  EXPECT_EQ(k.size(), 0u);
  EXPECT_TRUE(k.swing_height.empty());
}
