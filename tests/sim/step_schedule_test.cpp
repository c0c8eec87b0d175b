// The walking controller's reading of a footstep message (sim/physics/step_schedule.hpp).
#include <cmath>

#include <gtest/gtest.h>

#include "polygmap/core/error.hpp"
#include "sim/physics/step_schedule.hpp"

using namespace polygmap;
using namespace polygmap::sim;

namespace {

/// A DS pair on flat ground: right to x = 0.2 (touchdown 0.6, transfer to 0.8), left to 0.2
/// (touchdown 1.4, transfer and stance to 2.0), torso at x = 0.2 after each.
KuavoTargets pair() {
  KuavoTargets m;
  auto add = [&m](double t, int idx, KuavoPose foot, KuavoPose torso, double h) {
    m.time.push_back(t);
    m.foot_index.push_back(idx);
    m.foot_pose.push_back(foot);
    m.torso_pose.push_back(torso);
    m.swing_waypoints.emplace_back();
    m.swing_height.push_back(h);
  };
  add(0.6, 1, {0.2, -0.1, 0, 0}, {0.1, 0, 0.72, 0}, 0.03);
  add(0.8, 2, {0.2, -0.1, 0, 0}, {0.1, 0, 0.72, 0}, 0.0);
  add(1.4, 0, {0.2, 0.1, 0, 0}, {0.2, 0, 0.72, 0}, 0.03);
  add(2.0, 2, {0.2, 0.1, 0, 0}, {0.2, 0, 0.72, 0}, 0.0);
  return m;
}

const std::array<Pose, 2> kFeet{Pose::fromXYZYaw(0, 0.1, 0, 0), Pose::fromXYZYaw(0, -0.1, 0, 0)};
const FootGeometry kFoot;
const double kXc = kFoot.ankle_to_toe - 0.5 * kFoot.length;  // sole centre ahead of the ankle

}  // namespace

TEST(StepSchedule, SwingsStartAtThePreviousEntryAndEndAtTheirOwn) {
  const StepSchedule s(pair(), Pose(), kFeet, Pose::fromXYZYaw(0, 0, 0.72, 0), Eigen::Vector2d(kXc, 0), 0.0, 0.0, kFoot);
  ASSERT_EQ(s.swings().size(), 2u);
  EXPECT_EQ(s.swings()[0].side, Side::Right);
  EXPECT_DOUBLE_EQ(s.swings()[0].t_lift, 0.0);
  EXPECT_DOUBLE_EQ(s.swings()[0].t_touch, 0.6);
  EXPECT_DOUBLE_EQ(s.swings()[0].t_done, 0.8);
  EXPECT_EQ(s.swings()[1].side, Side::Left);
  EXPECT_DOUBLE_EQ(s.swings()[1].t_lift, 0.8);
  EXPECT_DOUBLE_EQ(s.swings()[1].t_done, 2.0);
  EXPECT_DOUBLE_EQ(s.endTime(), 2.0);
  EXPECT_EQ(s.swingAt(0.3), &s.swings()[0]);
  EXPECT_EQ(s.swingAt(0.7), nullptr);  // double support
}

TEST(StepSchedule, TheZmpIsOnTheStanceSoleInSwingsAndBetweenTheFeetAtTheEnd) {
  const StepSchedule s(pair(), Pose(), kFeet, Pose::fromXYZYaw(0, 0, 0.72, 0), Eigen::Vector2d(kXc, 0), 0.0, 0.0, kFoot);
  // Right swing: on the left sole's centre.
  EXPECT_TRUE(s.zmp(0.3).isApprox(Eigen::Vector2d(kXc, 0.1), 1e-12));
  // Left swing: on the right sole's centre, at its new place.
  EXPECT_TRUE(s.zmp(1.0).isApprox(Eigen::Vector2d(0.2 + kXc, -0.1), 1e-12));
  // Double support in between: linear from one to the other.
  EXPECT_TRUE(s.zmp(0.7).isApprox(Eigen::Vector2d(0.5 * (kXc + 0.2 + kXc), 0.0), 1e-12));
  // After the last entry: the middle of the two final soles.
  EXPECT_TRUE(s.zmp(3.0).isApprox(Eigen::Vector2d(0.2 + kXc, 0.0), 1e-12));
}

TEST(StepSchedule, FromRestTheZmpHoldsThenShifts) {
  // t_start = -1.6 s, hold 1.0 s: still at zmp0 until -0.6 s, on the left sole by lift-off.
  const Eigen::Vector2d z0(kXc, 0.0);
  const StepSchedule s(pair(), Pose(), kFeet, Pose::fromXYZYaw(0, 0, 0.72, 0), z0, -1.6, 1.0, kFoot);
  EXPECT_TRUE(s.zmp(-1.6).isApprox(z0));
  EXPECT_TRUE(s.zmp(-0.7).isApprox(z0));
  EXPECT_NEAR(s.zmp(-0.3).y(), 0.05, 1e-12);  // half way through the 0.6 s shift
  EXPECT_NEAR(s.zmp(0.0).y(), 0.1, 1e-12);
}

TEST(StepSchedule, TheTorsoMovesBetweenEntriesAlongASmoothstep) {
  const StepSchedule s(pair(), Pose(), kFeet, Pose::fromXYZYaw(0, 0, 0.72, 0), Eigen::Vector2d(kXc, 0), 0.0, 0.0, kFoot);
  Eigen::Vector3d p, v, a;
  double yaw;
  s.torso(0.3, p, yaw, &v, &a);  // half way from (0, 0) at 0 s to (0.1, 0) at 0.6 s
  EXPECT_NEAR(p.x(), 0.05, 1e-12);
  EXPECT_NEAR(v.x(), 1.5 * 0.1 / 0.6, 1e-12);  // the smoothstep's peak slope
  EXPECT_NEAR(a.x(), 0.0, 1e-12);
  s.torso(0.6, p, yaw, &v, &a);
  EXPECT_NEAR(p.x(), 0.1, 1e-12);
  EXPECT_NEAR(v.x(), 0.0, 1e-12);
  s.torso(5.0, p, yaw);
  EXPECT_NEAR(p.x(), 0.2, 1e-12);
}

TEST(StepSchedule, TheMessageFrameIsMappedIntoTheControllers) {
  // The controller's frame is the message's turned by 90 deg and moved by (1, 2, 0).
  const Pose T = Pose::fromXYZYaw(1, 2, 0, M_PI / 2);
  const StepSchedule s(pair(), T, kFeet, Pose::fromXYZYaw(0, 0, 0.72, 0), Eigen::Vector2d(kXc, 0), 0.0, 0.0, kFoot);
  const Pose& t0 = s.swings()[0].target;
  EXPECT_NEAR(t0.translation.x(), 1.0 + 0.1, 1e-12);  // (0.2, -0.1) turned: (0.1, 0.2)
  EXPECT_NEAR(t0.translation.y(), 2.0 + 0.2, 1e-12);
  EXPECT_NEAR(t0.yaw(), M_PI / 2, 1e-12);
}

TEST(StepSchedule, SwingPathsStartAtTheFootAndEndOnTheTarget) {
  KuavoTargets m = pair();
  // Waypoints for the first swing, as the planner sends them (from a start 3 mm off the actual foot).
  for (int i = 0; i <= 60; ++i) {
    const double u = i / 60.0;
    m.swing_waypoints[0].push_back({0.003 + u * (0.2 - 0.003), -0.1, 0.05 * std::sin(M_PI * u), 0.0});
  }
  const StepSchedule s(m, Pose(), kFeet, Pose::fromXYZYaw(0, 0, 0.72, 0), Eigen::Vector2d(kXc, 0), 0.0, 0.0, kFoot);
  const ScheduledSwing& sw = s.swings()[0];
  const Pose start = kFeet[1];
  EXPECT_LT((s.swingPose(sw, start, 0.0).translation - start.translation).norm(), 1e-12);
  EXPECT_LT((s.swingPose(sw, start, 0.6).translation - sw.target.translation).norm(), 1e-12);
  EXPECT_NEAR(s.swingPose(sw, start, 0.3).translation.z(), 0.05, 1e-3);  // the waypoints' apex
  // Without waypoints: the profile between the ends, apex = higher end + swing height.
  const ScheduledSwing& sw2 = s.swings()[1];
  const Pose start2 = kFeet[0];
  EXPECT_NEAR(s.swingPose(sw2, start2, 1.1).translation.z(), 0.03, 1e-12);
  EXPECT_LT((s.swingPose(sw2, start2, 1.4).translation - sw2.target.translation).norm(), 1e-12);
}

TEST(StepSchedule, RefusesInconsistentMessages) {
  KuavoTargets m = pair();
  m.swing_height.pop_back();
  EXPECT_THROW(StepSchedule(m, Pose(), kFeet, Pose(), Eigen::Vector2d::Zero(), 0, 0, kFoot), InputError);
  m = pair();
  m.time[2] = 0.5;  // not increasing
  EXPECT_THROW(StepSchedule(m, Pose(), kFeet, Pose(), Eigen::Vector2d::Zero(), 0, 0, kFoot), InputError);
  m = pair();
  m.foot_index[0] = 3;
  EXPECT_THROW(StepSchedule(m, Pose(), kFeet, Pose(), Eigen::Vector2d::Zero(), 0, 0, kFoot), InputError);
  m = pair();
  m.foot_pose[0][1] = std::nan("");
  EXPECT_THROW(StepSchedule(m, Pose(), kFeet, Pose(), Eigen::Vector2d::Zero(), 0, 0, kFoot), InputError);
}
