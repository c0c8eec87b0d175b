// The physical robot under its walking controller (sim/physics): standing, walking on flat
// ground in both gaits, turning in place, and the controller's torques within the joints'
// limits. Driven through PhysicsExecutor (the closed loop's robot) without the camera and the
// pipeline: plans come from the true floor.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "io/config.hpp"
#include "polygmap/core/error.hpp"
#include "polygmap/pipeline/map_planner.hpp"
#include "polygmap/planning/swing.hpp"
#include "sim/physics/physics_executor.hpp"

using namespace polygmap;
using namespace polygmap::sim;

namespace {

/// The robot standing on the floor at (x0, 0), facing +x, and what it did.
struct FloorRobot {
  Config cfg;
  Scene scene = floorScene(6, 3);
  std::unique_ptr<PhysicsExecutor> ex;
  Timestamp t = 0.0;
  double max_error = 0.0, max_yaw_error = 0.0;
  int steps = 0;

  explicit FloorRobot(double x0, const Config& config = Config()) : cfg(config) {
    const Pose base0 = Pose::fromXYZYaw(x0, 0, cfg.planning.torso_height, 0);
    std::array<Pose, 2> soles{Pose::fromXYZYaw(x0, cfg.planning.y_b, 0, 0), Pose::fromXYZYaw(x0, -cfg.planning.y_b, 0, 0)};
    ex = std::make_unique<PhysicsExecutor>(scene, cfg, base0, soles);
  }
  void advance(Timestamp to) {
    ex->advanceTo(to);
    t = to;
  }
  /// Executes steps [0, n) of `plan` (made now, in the world); false when one failed.
  bool execute(const planning::Plan& plan, size_t n, std::string* why) {
    ex->startPlan(plan, Pose(), ex->state(t).T_world_base, t);
    for (size_t k = 0; k < n; ++k) {
      StepRecord rec;
      Timestamp next = ex->startStep(k, rec);
      for (;;) {
        advance(next);
        if (ex->stepDone(k, t, rec, next)) break;
      }
      if (!rec.failure.empty()) {
        *why = rec.failure;
        return false;
      }
      ++steps;
      max_error = std::max(max_error, rec.error);
      max_yaw_error = std::max(max_yaw_error, std::abs(wrapAngle(rec.executed_yaw - rec.planned_yaw)));
    }
    return true;
  }
  /// Walks `count` steps in `gait` on plans from the true floor (DS: pairs; SS: the first step of
  /// each plan, replanned at every touchdown).
  void walk(const std::string& gait, int count) {
    pipeline::MapPlanner planner(cfg.foothold, cfg.planning, cfg.robot);
    const std::vector<Polygon3> floor{scene.surfaces.front().polygon};
    advance(1.0);
    while (steps < count) {
      const RobotState s = ex->state(t);
      const planning::Plan plan = planner.plan(floor, {}, s.T_world_base, s.T_world_sole, gait, gait == "DS" ? 2 : 4);
      ASSERT_TRUE(plan.ok) << plan.message();
      std::string why;
      ASSERT_TRUE(execute(plan, gait == "DS" ? 2 : 1, &why)) << "step " << steps << ": " << why;
    }
  }
};

}  // namespace

TEST(WalkingController, StandsThirtySecondsWithoutDrifting) {
  FloorRobot r(0.0);
  const Pose b0 = r.ex->state(0.0).T_world_base;
  r.advance(30.0);
  EXPECT_EQ(r.ex->failure(r.t), "");
  const Pose b1 = r.ex->state(r.t).T_world_base;
  EXPECT_LT((b1.translation - b0.translation).head<2>().norm(), 0.01);
  EXPECT_LT(std::abs(b1.translation.z() - b0.translation.z()), 0.01);
  EXPECT_LT(r.ex->stats().max_penetration, 0.002);  // a standing sole sinks less than 2 mm
  EXPECT_LT(r.ex->stats().max_demand_ratio, 1.0);
}

class FlatWalk : public ::testing::TestWithParam<std::string> {};

TEST_P(FlatWalk, TwentyStepsEachLandingWithinACentimetre) {
  FloorRobot r(-4.0);
  r.walk(GetParam(), 20);
  EXPECT_GE(r.steps, 20);
  EXPECT_LT(r.max_error, 0.01);
  EXPECT_LT(r.max_yaw_error, 2.0 * M_PI / 180.0);
  EXPECT_EQ(r.ex->failure(r.t), "");
  // The robot moved on: DS puts both feet on each station of the walkway (at most 0.25 m apart:
  // 2.5 m in 20 steps), SS one foot per station and squares the feet at each plan's end (3.7 m).
  EXPECT_GT(r.ex->state(r.t).T_world_base.translation.x(), GetParam() == "DS" ? -1.7 : -1.0);
  // The torques it asked for never reached a joint's limit (they are clamped there besides).
  EXPECT_LT(r.ex->stats().max_demand_ratio, 1.0) << r.ex->stats().max_torque_joint;
  EXPECT_LE(r.ex->stats().max_torque_ratio, 1.0);
  EXPECT_EQ(r.ex->stats().edge_contact_ticks, 0);
}

INSTANTIATE_TEST_SUITE_P(Gaits, FlatWalk, ::testing::Values("DS", "SS"));

TEST(WalkingController, TurnsNinetyDegreesInPlace) {
  // Six DS pairs turning the feet 15 deg each about the standing torso; no swing waypoints (the
  // controller's own profile from the swing heights).
  FloorRobot r(0.0);
  const Config& cfg = r.cfg;
  planning::Plan plan;
  plan.ok = true;
  plan.gait = "DS";
  double t = 0.0;
  for (int pair = 0; pair < 6; ++pair) {
    const double yaw = (pair + 1) * 15.0 * M_PI / 180.0;
    const planning::TorsoPose torso{Eigen::Vector3d(0, 0, cfg.planning.torso_height), yaw};
    for (Side side : {Side::Left, Side::Right}) {  // turning left: the left foot leads
      planning::PlannedStep s;
      s.index = static_cast<int>(plan.steps.size());
      s.footstep.side = side;
      s.footstep.position = planning::footFromTorso(torso, side, cfg.planning.y_b, cfg.planning.torso_height);
      s.footstep.yaw = yaw;
      s.footstep.t_liftoff = t;
      s.footstep.t_touchdown = t + 0.6;
      s.torso = torso;
      s.swing.lift = 0.03;
      s.t_transfer = side == Side::Left ? 0.2 : 0.6;
      t = s.footstep.t_touchdown + s.t_transfer;
      plan.steps.push_back(s);
    }
  }
  plan.duration = t;
  r.advance(1.0);
  std::string why;
  ASSERT_TRUE(r.execute(plan, plan.steps.size(), &why)) << why;
  EXPECT_LT(r.max_error, 0.01);
  const Pose b = r.ex->state(r.t).T_world_base;
  EXPECT_NEAR(b.yaw(), M_PI / 2, 2.0 * M_PI / 180.0);
  // In place: the CoM settles over the middle of the sole centres, 2 cm ahead of the ankles,
  // so the pelvis ends a few centimetres from where it started, in the new heading.
  EXPECT_LT(b.translation.head<2>().norm(), 0.05);
  EXPECT_LT(r.ex->stats().max_demand_ratio, 1.0);
}

TEST(WalkingController, AFootLoadedWellAboveItsPlannedLandingHasNotLanded) {
  // One step planned 6 cm below the floor: the foot meets the floor 6 cm above its target. With
  // the 3 cm gate that contact is not the landing (as a heel on the nosing it leaves is not): the
  // foot stops pressing down, and the controller gives up when it is still held up at the
  // planned touchdown, with the robot standing; with a 10 cm gate it has landed.
  for (const double gate : {0.03, 0.10}) {
    Config cfg;
    cfg.physics.controller.touchdown_height_gate = gate;
    FloorRobot r(0.0, cfg);
    planning::Plan plan;
    plan.ok = true;
    plan.gait = "DS";
    planning::PlannedStep s;
    s.footstep.side = Side::Left;
    s.footstep.position = Eigen::Vector3d(0.1, cfg.planning.y_b, -0.06);
    s.footstep.t_liftoff = 0.0;
    s.footstep.t_touchdown = 0.6;
    s.torso = planning::TorsoPose{Eigen::Vector3d(0.05, 0, cfg.planning.torso_height - 0.03), 0.0};
    s.swing.lift = 0.03;
    s.t_transfer = 0.6;
    plan.steps.push_back(s);
    plan.duration = 1.2;
    r.advance(1.0);
    std::string why;
    const bool ok = r.execute(plan, 1, &why);
    if (gate < 0.05) {
      EXPECT_FALSE(ok);
      EXPECT_NE(why.find("the left foot is held up"), std::string::npos) << why;
      EXPECT_EQ(r.ex->stats().touchdowns, 0);
      // It did not push itself off its stance foot.
      EXPECT_GT(r.ex->state(r.t).T_world_base.translation.z(), cfg.planning.torso_height - 0.1);
      EXPECT_LT(r.ex->state(r.t).T_world_base.translation.z(), cfg.planning.torso_height + 0.05);
    } else {
      EXPECT_EQ(why.find("held up"), std::string::npos) << why;
      EXPECT_EQ(r.ex->stats().touchdowns, 1);
    }
  }
}

TEST(WalkingController, AJointTooWeakToHoldTheRobotUpEndsInAFall) {
  Config weak;
  weak.robot.joints.knee.max_torque = 5.0;
  weak.robot.joints.hip_pitch.max_torque = 5.0;
  const Scene scene = floorScene(6, 3);
  const Pose base0 = Pose::fromXYZYaw(0, 0, weak.planning.torso_height, 0);
  std::array<Pose, 2> soles{Pose::fromXYZYaw(0, weak.planning.y_b, 0, 0), Pose::fromXYZYaw(0, -weak.planning.y_b, 0, 0)};
  PhysicsExecutor ex(scene, weak, base0, soles);
  ex.advanceTo(3.0);
  const std::string why = ex.failure(3.0);
  EXPECT_EQ(why.rfind("fall:", 0), 0u) << why;
  EXPECT_GE(ex.stats().max_demand_ratio, 1.0);  // it asked for more than the knee can give
}

TEST(WalkingController, RefusesAControllerRateThatDoesNotDivideThePhysicsRate) {
  Config cfg;
  cfg.physics.controller.rate_hz = 300.0;
  const Pose base0 = Pose::fromXYZYaw(0, 0, cfg.planning.torso_height, 0);
  std::array<Pose, 2> soles{Pose::fromXYZYaw(0, cfg.planning.y_b, 0, 0), Pose::fromXYZYaw(0, -cfg.planning.y_b, 0, 0)};
  EXPECT_THROW(PhysicsExecutor(floorScene(6, 3), cfg, base0, soles), InputError);
}
