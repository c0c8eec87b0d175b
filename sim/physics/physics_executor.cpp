#include "sim/physics/physics_executor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdlib>

#include <mujoco/mujoco.h>

#include "polygmap/core/error.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"

namespace polygmap::sim {
namespace {

/// A contact's normal counts as a tread's top pushing a sole up within this angle of +z.
const double kCosSupport = std::cos(25.0 * M_PI / 180.0);
/// How often the report's physics samples are taken, s.
constexpr double kSamplePeriod = 0.01;

/// The physical robot's encoders: sim.encoders' backlash and noise, its own calibration.
EncoderParams physicalEncoders(const Config& cfg) {
  EncoderParams p = cfg.sim.encoders;
  p.calibration_sigma = cfg.physics.encoder_calibration_sigma;
  return p;
}

int surfaceOfGeom(const char* name) {
  if (!name || std::strncmp(name, "surface_", 8) != 0) return 0;
  return std::atoi(name + 8);
}

}  // namespace

PhysicsExecutor::PhysicsExecutor(const Scene& scene, const Config& cfg, const Pose& base0, const std::array<Pose, 2>& soles0)
    : cfg_(cfg), scene_(scene), lp_(cfg.loop), foot_(cfg.robot.foot), solids_(scene),
      imu_(cfg.sim.imu, static_cast<uint64_t>(cfg.sim.seed)), enc_(physicalEncoders(cfg), static_cast<uint64_t>(cfg.sim.seed), cfg.robot),
      contact_stream_{ContactDetector(cfg.physics.contact_detection, true), ContactDetector(cfg.physics.contact_detection, true)},
      dt_(cfg.physics.timestep) {
  const double per = 1.0 / (cfg.physics.controller.rate_hz * dt_);
  control_every_ = static_cast<int>(std::lround(per));
  if (control_every_ < 1 || std::abs(per - control_every_) > 1e-6) {
    throw InputError("physics: controller.rate_hz (" + std::to_string(cfg.physics.controller.rate_hz) +
                     " Hz) must divide the physics rate (1 / timestep = " + std::to_string(1.0 / dt_) + " Hz)");
  }
  // The legs' angles for the stance.
  const HumanoidKinematics kin(cfg.robot);
  LegJointVector q0 = LegJointVector::Zero();
  for (Side s : {Side::Left, Side::Right}) {
    LegAngles q;
    if (!kin.inverse(s, base0.inverse() * soles0[static_cast<int>(s)], q)) {
      throw InputError("climb: the legs cannot reach the initial stance (planning.torso_height too high?)");
    }
    q0.segment<6>(6 * static_cast<int>(s)) = q;
  }
  const RobotMounts mounts{cameraMountInBase(cfg.sim.camera), LioModel::lidarInBase(cfg.sim.lio)};
  MjcfOptions mo;
  mo.offwidth = std::max(mo.offwidth, cfg.sim.camera.intrinsics.width);
  mo.offheight = std::max(mo.offheight, cfg.sim.camera.intrinsics.height);
  addPhysicsRobot(mo, cfg.robot, cfg.physics, mounts);
  world_ = std::make_unique<MujocoWorld>(MujocoWorld::fromXml(toMjcf(scene, mo)));
  robot_ = std::make_unique<PhysicsRobot>(*world_, cfg.robot);
  robot_->setState(base0, q0);
  controller_ = std::make_unique<WalkingController>(cfg.robot, cfg.physics, robotOnlyMjcf(cfg.robot, cfg.physics, mounts), base0, q0);
  const mjModel* m = world_->model();
  surface_geoms_.assign(static_cast<size_t>(m->ngeom), 0);
  for (int g = 0; g < m->ngeom; ++g) surface_geoms_[static_cast<size_t>(g)] = surfaceOfGeom(mj_id2name(m, mjOBJ_GEOM, g));
  // The first readings (t = 0).
  mj_forward(m, world_->data());
  enc_sample_ = enc_.measure(0.0, robot_->q(), robot_->dq());
  imu_sample_ = imu_.measure(0.0, robot_->accelerometer(), robot_->gyro());
  n_imu_ = 1;
}

PhysicsExecutor::~PhysicsExecutor() = default;

void PhysicsExecutor::tick() {
  mjModel* m = world_->model();
  mjData* d = world_->data();
  // The IMU at its own rate, the encoders at every control tick (both read the physics state
  // as of the last step: the acceleration-stage sensors lag by one step, as a real sensor does).
  if (t_ >= n_imu_ / cfg_.sim.imu.rate_hz - 1e-9) {
    imu_sample_ = imu_.measure(t_, robot_->accelerometer(), robot_->gyro());
    ++n_imu_;
  }
  const std::array<double, 2> force{robot_->footForce(Side::Left), robot_->footForce(Side::Right)};
  for (int i = 0; i < 2; ++i) contact_stream_[i].update(t_, force[i]);
  const size_t before = controller_->touchdowns().size();
  if (tick_ % control_every_ == 0) {
    if (enc_sample_.t < t_ - 1e-12) enc_sample_ = enc_.measure(t_, robot_->q(), robot_->dq());
    ControllerSensors in;
    in.t = t_;
    in.q = enc_sample_.q;
    in.dq = enc_sample_.dq;
    in.imu = imu_sample_;
    in.foot_force = force;
    tau_ = controller_->update(in);
    robot_->setTorques(tau_);
    for (int j = 0; j < kNumLegJoints; ++j) {
      const double lim = cfg_.robot.joints.forLeg(j < 6 ? Side::Left : Side::Right, j % 6).max_torque;
      stats_.max_demand_ratio = std::max(stats_.max_demand_ratio, std::abs(controller_->demand()[j]) / lim);
      const double r = std::abs(tau_[j]) / lim;
      if (r > stats_.max_torque_ratio) {
        stats_.max_torque_ratio = r;
        stats_.max_torque_joint = kLegJointNames[j];
      }
    }
  }
  mj_step(m, d);
  ++tick_;
  ++stats_.sim_steps;
  t_ = tick_ * dt_;
  // A touchdown the controller saw in this tick: the judge's landing is the true sole as the
  // force detector said "loaded" (the state it saw, before this step).
  for (size_t i = before; i < controller_->touchdowns().size(); ++i) {
    const TouchdownEvent& e = controller_->touchdowns()[i];
    ++stats_.touchdowns;
    if (e.early) ++stats_.early_touchdowns;
    if (e.delay > 0.0) ++stats_.late_touchdowns;
    stats_.max_touchdown_delay = std::max(stats_.max_touchdown_delay, e.delay);
    if (e.plan == plan_index_ && e.swing >= 0 && static_cast<size_t>(e.swing) < landings_.size()) {
      Landing& l = landings_[static_cast<size_t>(e.swing)];
      l.seen = true;
      l.sole = robot_->solePose(e.side);
      l.t = e.t;
    }
  }
  judgeContacts();
  for (Side s : {Side::Left, Side::Right}) {
    if (!controller_->loaded(s)) step_apex_ = std::max(step_apex_, robot_->solePose(s).translation.z());
  }
  if (t_ >= next_sample_ - 1e-9) {
    PhysicsSample p;
    p.t = t_;
    // The controller's references are in its own frame (its base estimate); to world by where
    // its estimate is against the true base now (heading and position), to put them beside the
    // true CoP and CoM.
    const Pose world_from_ctrl = robot_->basePose().yawOnly() * controller_->baseEstimate().yawOnly().inverse();
    const Eigen::Vector2d zr = controller_->zmpReference();
    p.zmp_reference = (world_from_ctrl * Eigen::Vector3d(zr.x(), zr.y(), 0.0)).head<2>();
    p.com = robot_->centreOfMass();
    p.zmp_measured = robot_->centreOfPressure().value_or(Eigen::Vector2d(p.com.head<2>()));
    p.com_reference = world_from_ctrl * controller_->comReference();
    p.foot_force = force;
    p.torque = tau_;
    samples_.push_back(p);
    next_sample_ += kSamplePeriod;
  }
}

void PhysicsExecutor::judgeContacts() {
  const mjModel* m = world_->model();
  const mjData* d = world_->data();
  bool edge = false;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const bool r1 = robot_->isRobotGeom(con.geom1), r2 = robot_->isRobotGeom(con.geom2);
    if (r1 == r2) continue;  // world-world (never) or robot-robot (filtered)
    const int rg = r1 ? con.geom1 : con.geom2, wg = r1 ? con.geom2 : con.geom1;
    // The normal points from geom1 to geom2: the world pushes the robot along n_up.
    const Eigen::Vector3d n(con.frame[0], con.frame[1], con.frame[2]);
    const Eigen::Vector3d n_up = r1 ? Eigen::Vector3d(-n) : n;
    const bool foot = robot_->isFootGeom(rg, Side::Left) || robot_->isFootGeom(rg, Side::Right);
    const double pen = std::max(0.0, -con.dist);
    if (foot && n_up.z() >= kCosSupport && surface_geoms_[static_cast<size_t>(wg)] > 0) {
      stats_.max_penetration = std::max(stats_.max_penetration, pen);
      continue;  // a sole on a tread's top
    }
    edge = true;
    step_penetration_ = std::max(step_penetration_, pen);
    if (step_edge_.empty()) {
      const char* rn = mj_id2name(m, mjOBJ_GEOM, rg);
      const char* wn = mj_id2name(m, mjOBJ_GEOM, wg);
      std::string part = rn ? rn : "robot";
      if (part.rfind("robot_", 0) == 0) part = part.substr(6);
      char b[256];
      std::snprintf(b, sizeof b, "%s against '%s' at (%.3f %.3f %.3f) normal (%.2f %.2f %.2f) %.1f mm deep at t = %.3f s",
                    part.c_str(), wn ? wn : "?", con.pos[0], con.pos[1], con.pos[2], n_up.x(), n_up.y(), n_up.z(), pen * 1e3, t_);
      step_edge_ = b;
      step_edge_point_ = Eigen::Vector3d(con.pos[0], con.pos[1], con.pos[2]);
    }
  }
  if (edge) {
    ++step_edge_ticks_;
    ++stats_.edge_contact_ticks;
  }
}

void PhysicsExecutor::advanceTo(Timestamp t) {
  while (t_ + 0.5 * dt_ < t) tick();
  // The readings of the current time, for the loop's sensor events.
  if (t_ >= n_imu_ / cfg_.sim.imu.rate_hz - 1e-9) {
    imu_sample_ = imu_.measure(t_, robot_->accelerometer(), robot_->gyro());
    ++n_imu_;
  }
  if (enc_sample_.t < t_ - 1e-12) enc_sample_ = enc_.measure(t_, robot_->q(), robot_->dq());
}

RobotState PhysicsExecutor::state(Timestamp) {
  RobotState s;
  s.t = t_;
  s.T_world_base = robot_->basePose();
  s.v_world = robot_->baseVelocity();
  s.omega_body = robot_->baseAngularVelocity();
  s.omega_world = s.T_world_base.R() * s.omega_body;
  s.a_world = s.T_world_base.R() * robot_->accelerometer() - Eigen::Vector3d(0, 0, kGravity);
  for (Side side : {Side::Left, Side::Right}) {
    const int i = static_cast<int>(side);
    s.T_world_sole[i] = robot_->solePose(side);
    s.in_contact[i] = robot_->footForce(side) >= cfg_.physics.contact_detection.on_force;
  }
  s.q = robot_->q();
  s.dq = robot_->dq();
  return s;
}

ImuSample PhysicsExecutor::imu(Timestamp t) {
  ImuSample s = imu_sample_;
  s.t = t;  // the sample taken at t (advanceTo(t) took it)
  return s;
}

JointSample PhysicsExecutor::joints(Timestamp t) {
  JointSample s = enc_sample_;
  s.t = t;
  return s;
}

ContactSample PhysicsExecutor::contacts(Timestamp t) {
  ContactSample c;
  c.t = t;
  c.in_contact = {contact_stream_[0].loaded(), contact_stream_[1].loaded()};
  return c;
}

Pose PhysicsExecutor::prepareFrame(Timestamp) {
  mj_kinematics(world_->model(), world_->data());  // geom and site poses of the current state
  return robot_->cameraPose();
}

void PhysicsExecutor::startPlan(const planning::Plan& plan, const Pose& corr, const Pose& T_plan_base, Timestamp t0) {
  plan_ = &plan;
  corr_ = corr;
  t0_ = t0;
  ++plan_index_;
  landings_.assign(plan.steps.size(), Landing());
  controller_->setPlan(kuavoTargets(plan, true), T_plan_base, t0);
}

Timestamp PhysicsExecutor::startStep(size_t k, StepRecord& rec) {
  if (!plan_ || k >= plan_->steps.size()) throw InputError("physical robot: no planned step " + std::to_string(k));
  const planning::PlannedStep& ps = plan_->steps[k];
  rec.side = ps.footstep.side;
  rec.t_liftoff = t0_ + ps.footstep.t_liftoff;
  rec.t_touchdown = t0_ + ps.footstep.t_touchdown;
  rec.planned = ps.footstep.position;
  rec.planned_yaw = ps.footstep.yaw;
  rec.planned_height = (corr_ * ps.footstep.position).z();
  step_edge_ticks_ = 0;
  step_edge_.clear();
  step_edge_point_.reset();
  step_penetration_ = 0.0;
  step_apex_ = -1e9;
  return t_ + dt_;
}

bool PhysicsExecutor::stepDone(size_t k, Timestamp now, StepRecord& rec, Timestamp& next) {
  const planning::PlannedStep& ps = plan_->steps[k];
  rec.edge_contacts = step_edge_ticks_;
  rec.edge_contact = step_edge_;
  rec.edge_point = step_edge_point_;
  rec.max_penetration = step_penetration_;
  rec.apex = step_apex_;
  std::string why;
  if (controller_->status() == ControllerStatus::Failed) {
    rec.failure = "the controller gave up: " + controller_->failure();
    return true;
  }
  if (fallen(&why)) {
    rec.failure = why;
    return true;
  }
  if (step_penetration_ > lp_.collision_tolerance) {
    rec.failure = "collision: " + step_edge_;
    return true;
  }
  const Landing& l = landings_[k];
  if (l.seen && controller_->swingsDone() > static_cast<int>(k)) {
    rec.t_touchdown = l.t;
    rec.executed = l.sole.translation;
    rec.executed_yaw = l.sole.yaw();
    rec.executed_odom = corr_.inverse() * rec.executed;
    rec.error = (rec.executed_odom - rec.planned).head<2>().norm();
    const Pose sole_xy = Pose::fromXYZYaw(rec.executed.x(), rec.executed.y(), 0.0, rec.executed_yaw);
    const std::optional<double> land = landingHeight(solids_, foot_, sole_xy);
    rec.true_height = land ? *land : rec.executed.z();
    const SoleSupport sup = soleSupport(solids_, foot_, sole_xy, rec.true_height, lp_.support_tolerance);
    rec.support = sup.support;
    rec.surface_id = sup.surface_id;
    char b[200];
    if (rec.support < lp_.min_support) {
      std::snprintf(b, sizeof b, "%s foot landed with %.0f%% of the sole on surface %d (< %.0f%%)", toString(rec.side),
                    rec.support * 100, rec.surface_id, lp_.min_support * 100);
      rec.failure = b;
    } else if (std::abs(rec.planned_height - rec.true_height) > lp_.tread_height_tolerance) {
      std::snprintf(b, sizeof b, "planned tread height %.3f m vs true %.3f m (error %.0f mm)", rec.planned_height,
                    rec.true_height, (rec.planned_height - rec.true_height) * 1e3);
      rec.failure = b;
    }
    return true;
  }
  // Not done yet: a step that has not landed and finished its transfer 2 s after its plan says
  // (the weight shift from rest included) has stalled.
  const double deadline = t0_ + ps.footstep.t_touchdown + ps.t_transfer + cfg_.physics.controller.start_hold_time +
                          cfg_.physics.controller.weight_shift_time + 2.0;
  if (now > deadline) {
    char b[160];
    std::snprintf(b, sizeof b, "the %s foot's step did not complete by t = %.2f s (its plan: %.2f s)", toString(rec.side),
                  deadline, t0_ + ps.footstep.t_touchdown + ps.t_transfer);
    rec.failure = b;
    return true;
  }
  next = now + dt_;
  return false;
}

void PhysicsExecutor::stop(Timestamp now) { controller_->stop(now); }

bool PhysicsExecutor::fallen(std::string* why) const {
  const Pose B = robot_->basePose();
  const double tilt = std::acos(std::clamp(B.R()(2, 2), -1.0, 1.0)) * 180.0 / M_PI;
  const double low = std::min(robot_->solePose(Side::Left).translation.z(), robot_->solePose(Side::Right).translation.z());
  const double height = B.translation.z() - low;
  char b[200];
  if (tilt > cfg_.physics.fall.max_tilt_deg) {
    std::snprintf(b, sizeof b, "fall: the torso tilted %.0f deg (> %.0f) at t = %.2f s", tilt, cfg_.physics.fall.max_tilt_deg, t_);
    if (why) *why = b;
    return true;
  }
  if (height < cfg_.physics.fall.min_base_height) {
    std::snprintf(b, sizeof b, "fall: the base came down to %.2f m above the lower sole (< %.2f) at t = %.2f s", height,
                  cfg_.physics.fall.min_base_height, t_);
    if (why) *why = b;
    return true;
  }
  return false;
}

std::string PhysicsExecutor::failure(Timestamp) {
  std::string why;
  if (fallen(&why)) return why;
  if (controller_->status() == ControllerStatus::Failed) return "the controller gave up: " + controller_->failure();
  return {};
}

}  // namespace polygmap::sim
