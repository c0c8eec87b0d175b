// The physical humanoid's MuJoCo model (sim/physics/robot_model.hpp): the same masses, limits
// and kinematics as the analytic robot, and contacts that hold a standing robot up.
#include <cmath>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "io/config.hpp"
#include "polygmap/core/error.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"
#include "polygmap/core/humanoid_links.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/physics/robot_model.hpp"
#include "sim/physics/walking_controller.hpp"
#include "sim/sensor_models.hpp"

using namespace polygmap;
using namespace polygmap::sim;

namespace {

struct Rig {
  Config cfg = Config();
  MujocoWorld world;
  PhysicsRobot robot;
  Pose base0 = Pose::fromXYZYaw(0, 0, 0.72, 0);
  LegJointVector q0 = LegJointVector::Zero();
  explicit Rig(const Config& c = Config())
      : cfg(c), world(build(c)), robot(world, c.robot) {
    const HumanoidKinematics kin(cfg.robot);
    for (Side s : {Side::Left, Side::Right}) {
      LegAngles q;
      const double y = s == Side::Left ? cfg.planning.y_b : -cfg.planning.y_b;
      EXPECT_TRUE(kin.inverse(s, base0.inverse() * Pose::fromXYZYaw(0, y, 0, 0), q));
      q0.segment<6>(6 * static_cast<int>(s)) = q;
    }
    robot.setState(base0, q0);
  }
  static MujocoWorld build(const Config& c) {
    MjcfOptions mo;
    addPhysicsRobot(mo, c.robot, c.physics, RobotMounts{cameraMountInBase(c.sim.camera), LioModel::lidarInBase(c.sim.lio)});
    return MujocoWorld::fromXml(toMjcf(floorScene(5, 5), mo));
  }
};

}  // namespace

TEST(PhysicsRobot, CarriesTheHumanoidsMassesAndLimits) {
  Rig r;
  const mjModel* m = r.world.model();
  double mass = 0.0;
  for (int b = 0; b < m->nbody; ++b) {
    if (m->body_rootid[b] == r.robot.baseBody()) mass += m->body_mass[b];
  }
  EXPECT_NEAR(mass, humanoidMass(r.cfg.robot), 1e-9);
  EXPECT_EQ(m->nv, 18);  // free base + 12 leg joints
  for (int i = 0; i < kNumLegJoints; ++i) {
    const JointLimit lim = r.cfg.robot.joints.forLeg(i < 6 ? Side::Left : Side::Right, i % 6);
    const int j = mj_name2id(m, mjOBJ_JOINT, kLegJointNames[i]);
    ASSERT_GE(j, 0) << kLegJointNames[i];
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], lim.lower);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], lim.upper);
    const int a = mj_name2id(m, mjOBJ_ACTUATOR, (std::string("robot_motor_") + kLegJointNames[i]).c_str());
    ASSERT_GE(a, 0);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * a + 1], lim.max_torque);
  }
  EXPECT_DOUBLE_EQ(m->opt.timestep, r.cfg.physics.timestep);
}

TEST(PhysicsRobot, ItsSolesAndCameraAreWhereTheKinematicsPutThem) {
  Rig r;
  const HumanoidKinematics kin(r.cfg.robot);
  for (Side s : {Side::Left, Side::Right}) {
    const Pose expected = r.base0 * kin.soleInBase(s, r.q0.segment<6>(6 * static_cast<int>(s)));
    const Pose got = r.robot.solePose(s);
    EXPECT_LT((got.translation - expected.translation).norm(), 1e-9);
    EXPECT_LT(got.rotation.angularDistance(expected.rotation), 1e-9);
  }
  const Pose cam = r.base0 * cameraMountInBase(r.cfg.sim.camera);
  EXPECT_LT((r.robot.cameraPose().translation - cam.translation).norm(), 1e-9);
  EXPECT_LT(r.robot.cameraPose().rotation.angularDistance(cam.rotation), 1e-8);
}

TEST(PhysicsRobot, AStandingFootSinksLessThanTwoMillimetresAndTheSensorsCarryTheWeight) {
  Rig r;
  mjModel* m = r.world.model();
  mjData* d = r.world.data();
  // Joint PD about the stance (no controller), 2 s.
  for (int k = 0; k < 2000; ++k) {
    const LegJointVector q = r.robot.q(), dq = r.robot.dq();
    r.robot.setTorques(LegJointVector(600.0 * (r.q0 - q) - 20.0 * dq));
    mj_step(m, d);
  }
  mj_forward(m, d);
  const double weight = humanoidMass(r.cfg.robot) * 9.81;
  EXPECT_NEAR(r.robot.footForce(Side::Left) + r.robot.footForce(Side::Right), weight, 0.01 * weight);
  double sink = 0.0;
  for (int c = 0; c < d->ncon; ++c) sink = std::max(sink, -d->contact[c].dist);
  EXPECT_GT(sink, 0.0);
  EXPECT_LT(sink, 0.002);
  for (Side s : {Side::Left, Side::Right}) EXPECT_GT(r.robot.solePose(s).translation.z(), -0.002);
  // Each foot's four quadrants share its load (no quadrant carries nothing on flat ground).
  const auto f = r.robot.cornerForces();
  for (int i = 0; i < kNumContacts; ++i) EXPECT_GT(f[i], 0.05 * weight / 2) << i;
  // At rest the accelerometer reads +g along the base's z.
  EXPECT_NEAR(r.robot.accelerometer().z(), 9.81, 0.05);
  // Static balance: the contacts' centre of pressure is under the centre of mass, and their
  // vertical force is the weight.
  double fz = 0.0;
  const auto cop = r.robot.centreOfPressure(&fz);
  ASSERT_TRUE(cop.has_value());
  EXPECT_NEAR(fz, weight, 0.01 * weight);
  EXPECT_LT((*cop - r.robot.centreOfMass().head<2>()).norm(), 0.003);
}

TEST(PhysicsRobot, TheControllersOwnModelIsTheRobotAlone) {
  const Config cfg;
  const RobotMounts mounts{cameraMountInBase(cfg.sim.camera), LioModel::lidarInBase(cfg.sim.lio)};
  MujocoWorld w = MujocoWorld::fromXml(robotOnlyMjcf(cfg.robot, cfg.physics, mounts));
  EXPECT_EQ(w.model()->nv, 18);
  EXPECT_EQ(w.model()->nu, 12);
}

TEST(PhysicsRobot, RefusesAMasslessLink) {
  Config cfg;
  cfg.robot.mass.thigh = 0.0;
  const RobotMounts mounts{cameraMountInBase(cfg.sim.camera), LioModel::lidarInBase(cfg.sim.lio)};
  EXPECT_THROW(physicsRobotMjcf(cfg.robot, cfg.physics, mounts), InputError);
}
