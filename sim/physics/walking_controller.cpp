#include "sim/physics/walking_controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <tuple>

#include <Eigen/Dense>
#include <mujoco/mujoco.h>

#include "polygmap/core/error.hpp"
#include "polygmap/mapping/polygon_ops.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/physics/damped_solve.hpp"
#include "sim/physics/robot_model.hpp"

namespace polygmap::sim {

std::string robotOnlyMjcf(const HumanoidDimensions& dims, const PhysicsParams& params, const RobotMounts& mounts) {
  const RobotMjcf r = physicsRobotMjcf(dims, params, mounts);
  return "<mujoco model=\"polygmap_robot\">\n  <compiler angle=\"radian\"/>\n" + r.option + "\n  <worldbody>\n" + r.body +
         "\n  </worldbody>\n" + r.sections + "\n</mujoco>\n";
}

namespace {

constexpr double kGravity = 9.81;

/// The point of a convex CCW polygon closest to p (p itself when inside).
Eigen::Vector2d closestInConvex(const mapping::Ring2& poly, const Eigen::Vector2d& p) {
  const size_t n = poly.size();
  if (n == 0) return p;
  if (n == 1) return poly[0];
  bool inside = n >= 3;
  for (size_t i = 0; i < n && inside; ++i) {
    const Eigen::Vector2d a = poly[i], e = poly[(i + 1) % n] - a, w = p - a;
    inside = e.x() * w.y() - e.y() * w.x() >= 0.0;
  }
  if (inside) return p;
  Eigen::Vector2d best = poly[0];
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = poly[i], e = poly[(i + 1) % n] - a;
    const double u = e.squaredNorm() > 0 ? std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
    const Eigen::Vector2d q = a + u * e;
    if ((q - p).squaredNorm() < best_d) {
      best_d = (q - p).squaredNorm();
      best = q;
    }
  }
  return best;
}

}  // namespace

/// The controller's own model of the robot: a MuJoCo model of the robot alone, posed from the
/// controller's estimates, for the CoM, the mass matrix, the bias forces and the sole Jacobians.
struct WalkingController::Model {
  MujocoWorld world;
  PhysicsRobot robot;
  int nv = 0;
  Eigen::MatrixXd M;
  Eigen::VectorXd h;
  std::array<Eigen::Matrix<double, 6, Eigen::Dynamic>, 2> J;  ///< [linear; angular] of each sole site, world
  Eigen::VectorXd qvel;  ///< the state's generalized velocity
  Model(const std::string& xml, const HumanoidDimensions& dims) : world(MujocoWorld::fromXml(xml)), robot(world, dims) {
    nv = world.model()->nv;
    M.resize(nv, nv);
    h.resize(nv);
    qvel.resize(nv);
    for (auto& j : J) j.resize(6, nv);
  }
  void setPosition(const Pose& T, const LegJointVector& q) { robot.setPosition(T, q); }
  /// CoM − pelvis origin (world axes) for a pose and posture.
  Eigen::Vector3d comOffset(const Pose& T, const LegJointVector& q) {
    setPosition(T, q);
    mj_kinematics(world.model(), world.data());
    mj_comPos(world.model(), world.data());
    return robot.centreOfMass() - T.translation;
  }
  /// The base columns of the Jacobian ([linear; angular], world) of a world point moving with
  /// the base: a wrench w at that point acts on the base's rows as Aᵀ w.
  Eigen::Matrix<double, 6, 6> baseJacobianAt(const Eigen::Vector3d& p) {
    const mjModel* m = world.model();
    std::vector<mjtNum> jp(static_cast<size_t>(3 * nv)), jr(static_cast<size_t>(3 * nv));
    const mjtNum point[3] = {p.x(), p.y(), p.z()};
    mj_jac(m, world.data(), jp.data(), jr.data(), point, robot.baseBody());
    Eigen::Matrix<double, 6, 6> A;
    const int b0 = robot.baseDofAdr();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 6; ++c) {
        A(r, c) = jp[static_cast<size_t>(r * nv + b0 + c)];
        A(3 + r, c) = jr[static_cast<size_t>(r * nv + b0 + c)];
      }
    }
    return A;
  }
  /// M, h and the sole Jacobians at a state (base velocity in world, angular rate in the base frame).
  void dynamics(const Pose& T, const Eigen::Vector3d& v, const Eigen::Vector3d& w_body, const LegJointVector& q,
                const LegJointVector& dq) {
    const mjModel* m = world.model();
    mjData* d = world.data();
    setPosition(T, q);
    double* qv = d->qvel + robot.baseDofAdr();
    for (int i = 0; i < 3; ++i) {
      qv[i] = v[i];
      qv[3 + i] = w_body[i];
    }
    for (int i = 0; i < kNumLegJoints; ++i) d->qvel[robot.jointDofAdr(i)] = dq[i];
    for (int i = 0; i < nv; ++i) qvel[i] = d->qvel[i];
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    mj_comVel(m, d);
    std::vector<mjtNum> full(static_cast<size_t>(nv * nv)), bias(static_cast<size_t>(nv));
    mj_fullM(m, full.data(), d->qM);
    mj_rne(m, d, 0, bias.data());
    for (int r = 0; r < nv; ++r) {
      h[r] = bias[static_cast<size_t>(r)];
      for (int c = 0; c < nv; ++c) M(r, c) = full[static_cast<size_t>(r * nv + c)];
    }
    std::vector<mjtNum> jp(static_cast<size_t>(3 * nv)), jr(static_cast<size_t>(3 * nv));
    for (Side s : {Side::Left, Side::Right}) {
      mj_jacSite(m, d, jp.data(), jr.data(), robot.soleSite(s));
      auto& Jx = J[static_cast<int>(s)];
      for (int c = 0; c < nv; ++c) {
        for (int r = 0; r < 3; ++r) {
          Jx(r, c) = jp[static_cast<size_t>(r * nv + c)];
          Jx(3 + r, c) = jr[static_cast<size_t>(r * nv + c)];
        }
      }
    }
  }
};

WalkingController::WalkingController(const HumanoidDimensions& dims, const PhysicsParams& params, const std::string& xml,
                                     const Pose& T_base0, const LegJointVector& q0)
    : dims_(dims),
      p_(params),
      kin_(dims),
      model_(std::make_unique<Model>(xml, dims)),
      detectors_{ContactDetector(params.contact_detection, true), ContactDetector(params.contact_detection, true)},
      preview_(params.controller.preview_dt, 0.76, params.controller.preview_time, params.controller.preview_q,
               params.controller.preview_r) {
  if (!T_base0.isFinite() || !q0.allFinite()) throw InputError("walking controller: non-finite initial state");
  T_base_ = T_base0;
  T_base_ref_ = T_base0.yawOnly();
  q_ref_ = q0;
  for (Side s : {Side::Left, Side::Right}) anchor_[static_cast<int>(s)] = (T_base0 * kin_.soleInBase(s, q0.segment<6>(6 * static_cast<int>(s)))).yawOnly();
  // The pendulum height: the model's CoM above the soles in the initial posture.
  com_offset_ = model_->comOffset(T_base0, q0);
  com_ = T_base0.translation + com_offset_;
  const double z_c = com_.z() - 0.5 * (anchor_[0].translation.z() + anchor_[1].translation.z());
  if (!(z_c > 0.2)) throw InputError("walking controller: the initial CoM is not above the feet");
  preview_ = ZmpPreview(params.controller.preview_dt, z_c, params.controller.preview_time, params.controller.preview_q,
                        params.controller.preview_r);
  omega_ = std::sqrt(kGravity / z_c);
  ax_.x = Eigen::Vector3d(com_.x(), 0, 0);
  ay_.x = Eigen::Vector3d(com_.y(), 0, 0);
  zmp_ref_ = com_.head<2>();
  zmp_cmd_ = zmp_ref_;
  torso_ref_ = T_base0.translation;
  yaw_ref_ = T_base0.yaw();
  R_att_ = T_base0.R();
}

WalkingController::~WalkingController() = default;

Eigen::Vector3d WalkingController::comReferenceVelocity() const {
  const double s = preview_phase_;
  auto vel = [&](const PreviewAxis& a, double u) { return a.x[1] + a.x[2] * s + 0.5 * u * s * s; };
  return {vel(ax_, preview_u_x_), vel(ay_, preview_u_y_), 0.0};
}

Eigen::Vector3d WalkingController::comReferenceAcceleration() const {
  const double s = preview_phase_;
  return {ax_.x[2] + preview_u_x_ * s, ay_.x[2] + preview_u_y_ * s, 0.0};
}

Eigen::Vector3d WalkingController::comReference() const {
  const double s = preview_phase_;
  auto pos = [&](const PreviewAxis& a, double u) { return a.x[0] + a.x[1] * s + 0.5 * a.x[2] * s * s + u * s * s * s / 6.0; };
  return {pos(ax_, preview_u_x_), pos(ay_, preview_u_y_), com_.z()};
}

void WalkingController::fail(const std::string& why) {
  if (status_ == ControllerStatus::Failed) return;
  status_ = ControllerStatus::Failed;
  failure_ = why;
}

void WalkingController::setPlan(const KuavoTargets& msg, const Pose& T_plan_base, Timestamp now) {
  if (status_ == ControllerStatus::Failed) return;
  if (!T_plan_base.isFinite()) throw InputError("walking controller: non-finite plan base pose");
  // The plan's frame -> the controller's: the yaw and translation that put the plan's base pose
  // on the controller's estimate of it now.
  const Pose est = T_base_.yawOnly();
  T_ctrl_plan_ = est * T_plan_base.yawOnly().inverse();
  // Continuing (SS replanning) when the old plan still has swings to come and the new plan's
  // first swing is the foot the old plan would have swung next: the CoM is already on its way to
  // the other foot. Else from rest: the ZMP first goes to the new first stance foot (a plan
  // that swings the foot just landed on, with the CoM moving onto it, would lift it from under
  // the robot: the SS planner picks the leg by the turn when the feet are side by side).
  const int new_first = msg.foot_index.empty() ? -1 : [&] {
    for (int idx : msg.foot_index) {
      if (idx == 0 || idx == 1) return idx;
    }
    return -1;
  }();
  const bool continuing = schedule_ && status_ == ControllerStatus::Walking && swing_ < static_cast<int>(schedule_->swings().size()) &&
                          new_first == static_cast<int>(schedule_->swings()[static_cast<size_t>(swing_)].side);
  const bool from_rest = !continuing;
  const double t_start = from_rest ? -(p_.controller.start_hold_time + p_.controller.weight_shift_time) : 0.0;
  // A swing in progress (a plan arriving mid-swing) finishes on the old plan's target first;
  // the loop sends plans at touchdowns, so this does not happen in the closed loop.
  schedule_.emplace(msg, T_ctrl_plan_, anchor_, Pose::fromXYZYaw(torso_ref_.x(), torso_ref_.y(), torso_ref_.z(), yaw_ref_),
                    zmp_ref_, t_start, from_rest ? p_.controller.start_hold_time : 0.0, dims_.foot);
  ++plan_count_;
  tau_ = t_start;
  held_ = 0.0;
  swing_ = 0;
  swings_done_ = 0;
  swinging_ = false;
  t_ = now;
  status_ = schedule_->swings().empty() ? ControllerStatus::Standing : ControllerStatus::Walking;
}

void WalkingController::stop(Timestamp now) {
  if (status_ == ControllerStatus::Failed || swinging_) return;
  setPlan(KuavoTargets(), T_base_.yawOnly(), now);
}

void WalkingController::estimate(const ControllerSensors& in) {
  // Attitude: the gyro integrated at each new IMU sample ...
  if (in.imu.t > t_last_imu_) {
    if (t_last_imu_ >= 0) {
      const Eigen::Vector3d dth = in.imu.gyro * (in.imu.t - t_last_imu_);
      if (dth.norm() > 0) R_att_ = R_att_ * Eigen::AngleAxisd(dth.norm(), dth.normalized()).toRotationMatrix();
    }
    t_last_imu_ = in.imu.t;
  }
  omega_base_ = in.imu.gyro;
  // ... pulled towards the orientation the loaded soles' kinematics give (a flat, resting sole
  // fixes the base's whole orientation), weighted by the soles' loads.
  const double dt = 1.0 / p_.controller.rate_hz;
  std::array<Pose, 2> sole_b;
  double wsum = 0.0;
  Eigen::Vector3d corr = Eigen::Vector3d::Zero();
  for (int i = 0; i < 2; ++i) {
    sole_b[i] = kin_.soleInBase(static_cast<Side>(i), in.q.segment<6>(6 * i));
    if (!stance_[i]) continue;
    const double w = std::max(1.0, in.foot_force[i]);
    const Eigen::AngleAxisd e(Eigen::Matrix3d(anchor_[i].R() * sole_b[i].R().transpose() * R_att_.transpose()));
    corr += w * e.angle() * e.axis();
    wsum += w;
  }
  if (wsum > 0) {
    Eigen::Vector3d d = std::min(1.0, p_.controller.attitude_gain * dt) * corr / wsum;
    // Roll and pitch from the accelerometer instead: the joints' calibration errors tilt the
    // kinematic attitude (0.3 deg per joint: up to 1 deg, a centimetre at the feet), gravity does
    // not. The specific force, less the base's reference acceleration (the walking's own
    // acceleration, which biases a plain tilt reference), points up; impacts are skipped.
    if (p_.controller.tilt_from_imu) {
      d = Eigen::Vector3d(0, 0, d.z());
      const Eigen::Vector3d up = R_att_ * in.imu.accel - a_base_ref_;
      if (std::abs(up.norm() - kGravity) < p_.controller.tilt_gate) {
        const Eigen::Vector3d axis = up.normalized().cross(Eigen::Vector3d::UnitZ());
        d += std::min(1.0, p_.controller.tilt_gain * dt) * axis;
      }
    }
    if (d.norm() > 0) R_att_ = Eigen::AngleAxisd(d.norm(), d.normalized()).toRotationMatrix() * R_att_;
  }
  // Re-orthonormalise against rounding.
  R_att_ = Eigen::Quaterniond(R_att_).normalized().toRotationMatrix();
  // Position and velocity from the loaded soles at rest at their anchors, weighted by their loads.
  if (wsum <= 0) return;  // no foot loaded: keep the last estimate
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  for (int i = 0; i < 2; ++i) {
    if (!stance_[i]) continue;
    const double w = std::max(1.0, in.foot_force[i]);
    const Side s = static_cast<Side>(i);
    p += w * (anchor_[i].translation - R_att_ * sole_b[i].translation);
    // The sole at rest: v_base = −R (ω × p_sole + J_v q̇).
    const Eigen::Matrix<double, 6, 6> J = kin_.soleJacobian(s, in.q.segment<6>(6 * i));
    v += w * (-R_att_ * (omega_base_.cross(sole_b[i].translation) + J.topRows<3>() * in.dq.segment<6>(6 * i)));
  }
  T_base_ = Pose(R_att_, Eigen::Vector3d(p / wsum));
  v_base_ = v / wsum;
  const Eigen::Vector3d off = model_->comOffset(T_base_, in.q);
  // CoM velocity: the base's plus the offset's rate, the latter by a filtered difference.
  const Eigen::Vector3d vel = v_base_ + (started_ ? Eigen::Vector3d((off - (com_ - T_base_.translation)) / dt) : Eigen::Vector3d::Zero());
  const double a = std::min(1.0, dt / 0.01);
  com_vel_ = started_ ? Eigen::Vector3d((1 - a) * com_vel_ + a * vel) : v_base_;
  com_ = T_base_.translation + off;
}

void WalkingController::stepPreview() {
  const StepSchedule* sch = schedule_ ? &*schedule_ : nullptr;
  const int n = preview_.previewSamples() + 1;
  std::vector<double> rx(static_cast<size_t>(n)), ry(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector2d z = sch ? sch->zmp(tau_ + j * preview_.dt()) : zmp_ref_;
    rx[static_cast<size_t>(j)] = z.x();
    ry[static_cast<size_t>(j)] = z.y();
  }
  // The period's jerk from the preview servo; the state stays at the period's start (the CoM
  // reference in between is the cart-table polynomial of that state and jerk).
  const double T = preview_.dt();
  for (auto [a, r, u] : {std::tuple{&ax_, &rx, &preview_u_x_}, std::tuple{&ay_, &ry, &preview_u_y_}}) {
    PreviewAxis next = *a;
    preview_.step(next, r->data(), n);
    *u = (next.x[2] - a->x[2]) / T;
    a->error_sum = next.error_sum;
  }
}

void WalkingController::endPreviewPeriod() {
  const double T = preview_.dt();
  for (auto [a, u] : {std::pair{&ax_, preview_u_x_}, std::pair{&ay_, preview_u_y_}}) {
    const Eigen::Vector3d x = a->x;
    a->x = Eigen::Vector3d(x[0] + x[1] * T + 0.5 * x[2] * T * T + u * T * T * T / 6, x[1] + x[2] * T + 0.5 * u * T * T, x[2] + u * T);
  }
}

void WalkingController::advancePlan(const ControllerSensors& in) {
  const double dt = 1.0 / p_.controller.rate_hz;
  // Contact detection on both feet.
  for (int i = 0; i < 2; ++i) detectors_[i].update(in.t, in.foot_force[i]);
  if (!schedule_ || status_ != ControllerStatus::Walking) return;
  const auto& swings = schedule_->swings();
  if (swing_ >= static_cast<int>(swings.size())) {
    if (tau_ >= schedule_->endTime()) status_ = ControllerStatus::Standing;
    return;
  }
  const ScheduledSwing& s = swings[static_cast<size_t>(swing_)];
  const int i = static_cast<int>(s.side);
  if (!swinging_ && tau_ >= s.t_lift && tau_ < s.t_touch) {
    // Lift-off: the foot leaves its anchor.
    swinging_ = true;
    stance_[i] = false;

    swing_start_ = anchor_[i];
    search_ = 0.0;
    held_ = 0.0;
  }
  if (swinging_) {
    const double T = s.t_touch - s.t_lift;
    const double phase = T > 0 ? (tau_ - s.t_lift) / T : 1.0;
    // A loaded foot has landed late enough in its swing and near its target's height; loaded
    // higher up, it is on an edge on its way (the nosing it leaves when descending).
    const Pose sole = T_base_ * kin_.soleInBase(s.side, in.q.segment<6>(6 * i));
    const bool high = sole.translation.z() > s.target.translation.z() + p_.controller.touchdown_height_gate;
    const bool contact = detectors_[i].loaded() && phase >= p_.controller.early_contact_phase && !high;
    // Held up on the way: the reference stops pressing down (a foot pushed into what holds it
    // would lift the robot off its stance foot) and moves on across, off the edge.
    blocked_z_ = detectors_[i].loaded() && high ? std::optional<double>(sole.translation.z()) : std::nullopt;
    if (blocked_z_ && tau_ >= s.t_touch) {
      char b[160];
      std::snprintf(b, sizeof b, "the %s foot is held up %.0f mm above its planned landing", toString(s.side),
                    (sole.translation.z() - s.target.translation.z()) * 1e3);
      fail(b);
      return;
    }
    if (contact) {
      // Touchdown: the foot is anchored where the kinematics put it (level, its yaw).
      anchor_[i] = sole.yawOnly();
      stance_[i] = true;
      swinging_ = false;
      blocked_z_.reset();
      TouchdownEvent e;
      e.swing = swing_;
      e.plan = plan_count_ - 1;
      e.side = s.side;
      e.t = in.t;
      e.delay = held_;
      e.early = tau_ < s.t_touch;
      touchdowns_.push_back(e);
      if (tau_ < s.t_touch) tau_ = s.t_touch;  // the plan's clock jumps to the touchdown
    } else if (tau_ >= s.t_touch) {
      // Late: hold the clock and keep reaching down.
      search_ += p_.controller.search_speed * dt;
      held_ += dt;
      if (search_ > p_.controller.search_depth) {
        char b[160];
        std::snprintf(b, sizeof b, "no support under the %s foot %.0f mm below its planned landing", toString(s.side),
                      p_.controller.search_depth * 1e3);
        fail(b);
      }
      return;  // the clock does not advance
    }
  }
  if (!swinging_ && stance_[i] && tau_ >= s.t_done) {
    ++swing_;
    ++swings_done_;
  }
}

Pose WalkingController::swingReference(double tau) {
  const ScheduledSwing& s = schedule_->swings()[static_cast<size_t>(swing_)];
  Pose ref = schedule_->swingPose(s, swing_start_, std::min(tau, s.t_touch));
  ref.translation.z() -= search_;
  return ref;
}

void WalkingController::computeTargets() {
  // Torso reference (height and yaw) and the CoM reference -> the pelvis target.
  Eigen::Vector3d torso_v = Eigen::Vector3d::Zero(), torso_a = Eigen::Vector3d::Zero();
  if (schedule_) schedule_->torso(tau_, torso_ref_, yaw_ref_, &torso_v, &torso_a);
  Eigen::Vector3d c_ref = comReference();
  // DCM stabiliser: the CoM reference follows the measured divergent component's error, so a
  // body that runs ahead of its reference (a foot tipping over its toe) is not pulled back
  // against the tipping (which would push the ZMP further out) but caught up with.
  const Eigen::Vector2d xi = com_.head<2>() + com_vel_.head<2>() / omega_;
  const Eigen::Vector3d cr_vel = comReferenceVelocity();
  const Eigen::Vector2d xi_ref = c_ref.head<2>() + cr_vel.head<2>() / omega_;
  c_ref.head<2>() += p_.controller.dcm_gain * (xi - xi_ref);
  const Eigen::Vector3d pelvis(c_ref.x() - com_offset_.x(), c_ref.y() - com_offset_.y(), torso_ref_.z());
  T_base_ref_ = Pose::fromXYZYaw(pelvis.x(), pelvis.y(), pelvis.z(), yaw_ref_);
  // The pelvis reference's rates: the CoM reference's (the preview's, analytic) across, the
  // torso reference's along z. The posture's own CoM shifts are left to the PD.
  const Eigen::Vector3d cv = comReferenceVelocity(), ca = comReferenceAcceleration();
  v_base_ref_ = Eigen::Vector3d(cv.x(), cv.y(), torso_v.z());
  a_base_ref_ = Eigen::Vector3d(ca.x(), ca.y(), torso_a.z());
  const LegJointVector q_prev = q_ref_;
  for (Side s : {Side::Left, Side::Right}) {
    const int i = static_cast<int>(s);
    LegAngles q = q_ref_.segment<6>(6 * i);
    bool ok;
    if (stance_[i]) {
      ok = kin_.inverse(s, T_base_ref_.inverse() * anchor_[i], q);
    } else {
      swing_ref_ = swingReference(tau_);
      if (blocked_z_) swing_ref_.translation.z() = std::max(swing_ref_.translation.z(), *blocked_z_);
      ok = kin_.inverse(s, T_base_.inverse() * swing_ref_, q);
      // The reference's velocity and acceleration (central differences on the plan's clock; a
      // held clock means the foot is searching downwards at search_speed).
      const bool held = tau_ >= schedule_->swings()[static_cast<size_t>(swing_)].t_touch;
      if (held) {
        swing_v_ref_ << 0, 0, -p_.controller.search_speed, 0;
        swing_a_ref_.setZero();
      } else {
        constexpr double h = 0.002;
        const Pose a = swingReference(tau_ - h), b = swingReference(tau_ + h);
        const Eigen::Vector3d pa = a.translation, pb = b.translation, p0 = swing_ref_.translation;
        swing_v_ref_ << (pb - pa) / (2 * h), wrapAngle(b.yaw() - a.yaw()) / (2 * h);
        swing_a_ref_ << (pb - 2 * p0 + pa) / (h * h), (wrapAngle(b.yaw() - swing_ref_.yaw()) - wrapAngle(swing_ref_.yaw() - a.yaw())) / (h * h);
      }
      if (blocked_z_) swing_v_ref_[2] = swing_a_ref_[2] = 0.0;
    }
    if (ok) {
      for (int j = 0; j < 6; ++j) {
        const JointLimit lim = dims_.joints.forLeg(s, j);
        q[j] = std::clamp(q[j], lim.lower, lim.upper);
      }
      q_ref_.segment<6>(6 * i) = q;
    }
  }
  const double dt = 1.0 / p_.controller.rate_hz;
  const LegJointVector dq = have_ref_ ? LegJointVector((q_ref_ - q_prev) / dt) : LegJointVector::Zero();
  const double a = std::min(1.0, dt / 0.01);
  dq_ref_ = (1 - a) * dq_ref_ + a * dq;
  have_ref_ = true;
  // The CoM offset of the reference posture, for the next tick's pelvis.
  com_offset_ = model_->comOffset(T_base_ref_, q_ref_);
}

LegJointVector WalkingController::torques(const ControllerSensors& in) {
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  Model& m = *model_;
  m.dynamics(T_base_, v_base_, omega_base_, in.q, in.dq);
  const int nv = m.nv;
  const int b0 = m.robot.baseDofAdr();
  const WalkingControllerParams& c = p_.controller;
  // Desired base acceleration (computed torque): the pelvis reference's acceleration plus PD on
  // its position and on the torso's attitude (a free joint's angular part is in the body frame).
  const Eigen::Vector3d a_lin = a_base_ref_ + c.base_kp * (T_base_ref_.translation - T_base_.translation) +
                                c.base_kd * (v_base_ref_ - v_base_);
  const Eigen::AngleAxisd err(T_base_ref_.R() * T_base_.R().transpose());
  const Eigen::Vector3d w_world = T_base_.R() * omega_base_;
  const Eigen::Vector3d alpha = c.attitude_kp * err.angle() * err.axis() - c.attitude_kd * w_world;
  Vec6 ab_des;
  ab_des << a_lin, T_base_.R().transpose() * alpha;
  // Every acceleration as an affine function of the base's: q̈ = G q̈_b + g0. A stance leg moves
  // as its resting sole allows (J_leg q̈_leg = −J_base q̈_b); the swing leg by PD on its
  // inverse-kinematics targets.
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(nv, 6);
  Eigen::VectorXd g0 = Eigen::VectorXd::Zero(nv);
  G.middleRows<6>(b0).setIdentity();
  for (int i = 0; i < 2; ++i) {
    Mat6 J_leg;
    for (int j = 0; j < 6; ++j) J_leg.col(j) = m.J[i].col(m.robot.jointDofAdr(6 * i + j));
    const DampedLegInverse inv(J_leg, c.leg_singular_threshold);  // one decomposition per leg and tick
    if (stance_[i]) {
      const Mat6 Gi = -inv.solve(Mat6(m.J[i].middleCols<6>(b0)));
      for (int j = 0; j < 6; ++j) G.row(m.robot.jointDofAdr(6 * i + j)) = Gi.row(j);
      // A stance sole that its contact does not hold (a landing foot bouncing off the tread it
      // hit, unloaded while the weight already shifts onto it) would drift with the body: PD
      // on its horizontal position and yaw keeps it over its anchor, where the estimate and the
      // next footstep take it to be. Held by its contact, the sole does not move and this asks
      // for nothing but what the estimate's millimetres give.
      if (c.stance_hold) {
        const Pose X = T_base_ * kin_.soleInBase(static_cast<Side>(i), in.q.segment<6>(6 * i));
        const Vec6 v = m.J[i] * m.qvel;
        Vec6 a_hold = Vec6::Zero();
        a_hold.head<2>() = c.swing_kp * (anchor_[i].translation - X.translation).head<2>() - c.swing_kd * v.head<2>();
        a_hold[5] = c.swing_kp * wrapAngle(anchor_[i].yaw() - X.yaw()) - c.swing_kd * v[5];
        const Vec6 gi = inv.solve(a_hold);
        for (int j = 0; j < 6; ++j) g0[m.robot.jointDofAdr(6 * i + j)] = gi[j];
      }
    } else {
      // The swing sole's task: the reference's acceleration plus PD on its pose, in the world
      // (its measured pose from the estimated base and the leg's kinematics), then the leg's
      // accelerations that give it (J_leg q̈_leg = a_sole − J_base q̈_b).
      const Pose X = T_base_ * kin_.soleInBase(static_cast<Side>(i), in.q.segment<6>(6 * i));
      const Vec6 v = m.J[i] * m.qvel;
      const Eigen::AngleAxisd e(Eigen::Matrix3d(swing_ref_.R() * X.R().transpose()));
      Vec6 a_sole;
      a_sole.head<3>() = swing_a_ref_.head<3>() + c.swing_kp * (swing_ref_.translation - X.translation) +
                         c.swing_kd * (swing_v_ref_.head<3>() - v.head<3>());
      a_sole.tail<3>() = Eigen::Vector3d(0, 0, swing_a_ref_[3]) + c.swing_kp * e.angle() * e.axis() +
                         c.swing_kd * (Eigen::Vector3d(0, 0, swing_v_ref_[3]) - v.tail<3>());
      const Mat6 Gi = -inv.solve(Mat6(m.J[i].middleCols<6>(b0)));
      const Vec6 gi = inv.solve(a_sole);
      for (int j = 0; j < 6; ++j) {
        G.row(m.robot.jointDofAdr(6 * i + j)) = Gi.row(j);
        g0[m.robot.jointDofAdr(6 * i + j)] = gi[j];
      }
    }
  }
  // The floating base's rows: H q̈_b + r = Σ J_i,baseᵀ λ_i (λ_i: sole wrenches, world, about the sole origins).
  const Mat6 H = (m.M.middleRows<6>(b0) * G);
  const Vec6 r = m.M.middleRows<6>(b0) * g0 + m.h.segment<6>(b0);
  // The ZMP the base's desired acceleration needs (where the net contact wrench has no
  // horizontal moment, on the stance soles' plane) is kept inside the support polygon (the
  // stance soles' CoP boxes): the horizontal CoM acceleration gives way, the torso's attitude
  // and height do not. The ZMP is affine in the horizontal acceleration (slope by differences).
  const FootGeometry& f = dims_.foot;
  const double xc = f.ankle_to_toe - 0.5 * f.length;
  std::vector<Eigen::Vector2d> corners;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  int n_stance = 0;
  for (int i = 0; i < 2; ++i) {
    if (!stance_[i]) continue;
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        corners.push_back((anchor_[i] * Eigen::Vector3d(xc + sx * c.cop_half_length, sy * c.cop_half_width, 0)).head<2>());
      }
    }
    p0 += anchor_[i].translation;
    ++n_stance;
  }
  if (n_stance > 0) {
    p0 /= n_stance;
    const Mat6 Ap = m.baseJacobianAt(p0).transpose();
    const auto lu = Ap.partialPivLu();
    auto zmpOf = [&](const Vec6& ab) -> Eigen::Vector2d {
      const Vec6 wp = lu.solve(Vec6(H * ab + r));
      const double fz = std::max(wp[2], 1.0);
      return {p0.x() - wp[4] / fz, p0.y() + wp[3] / fz};
    };
    const Eigen::Vector2d z0 = zmpOf(ab_des);
    const mapping::Ring2 support = mapping::convexHull(corners);
    const Eigen::Vector2d zs = closestInConvex(support, z0);
    zmp_des_ = z0;
    if ((zs - z0).norm() > 1e-6) {
      Vec6 ax = ab_des, ay = ab_des;
      ax[0] += 1.0;
      ay[1] += 1.0;
      Eigen::Matrix2d S;
      S.col(0) = zmpOf(ax) - z0;
      S.col(1) = zmpOf(ay) - z0;
      if (std::abs(S.determinant()) > 1e-9) ab_des.head<2>() += S.partialPivLu().solve(zs - z0);
    }
  }
  const Vec6 b = H * ab_des + r;
  std::array<Vec6, 2> w{Vec6::Zero(), Vec6::Zero()};
  std::array<bool, 2> carries = stance_;
  auto solveSingle = [&](int i) { w[i] = Mat6(m.J[i].middleCols<6>(b0).transpose()).partialPivLu().solve(b); };
  if (carries[0] && carries[1]) {
    Eigen::Matrix<double, 6, 12> A;
    A.leftCols<6>() = m.J[0].middleCols<6>(b0).transpose();
    A.rightCols<6>() = m.J[1].middleCols<6>(b0).transpose();
    // Least-norm about a prior that splits the force by where the ZMP reference lies between
    // the sole centres (moments weighted 10 times the forces).
    const Eigen::Vector2d cl = soleCentreXY(dims_.foot, anchor_[0]), cr = soleCentreXY(dims_.foot, anchor_[1]);
    const Eigen::Vector2d d = cl - cr;
    const double share = d.squaredNorm() > 1e-9 ? std::clamp((zmp_ref_ - cr).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.5;
    Eigen::Matrix<double, 12, 1> prior = Eigen::Matrix<double, 12, 1>::Zero();
    prior.segment<3>(0) = share * b.head<3>();
    prior.segment<3>(6) = (1 - share) * b.head<3>();
    Eigen::Matrix<double, 12, 1> winv;
    winv << 1, 1, 1, 0.1, 0.1, 0.1, 1, 1, 1, 0.1, 0.1, 0.1;
    const Mat6 S = A * winv.asDiagonal() * A.transpose();
    const Eigen::Matrix<double, 12, 1> lam = prior + winv.asDiagonal() * A.transpose() * S.ldlt().solve(b - A * prior);
    w[0] = lam.head<6>();
    w[1] = lam.tail<6>();
    // A foot that would have to pull carries nothing; the other takes it all.
    for (int i = 0; i < 2; ++i) {
      if (w[i][2] < c.min_foot_force) {
        carries[i] = false;
        w[i].setZero();
        solveSingle(1 - i);
        break;
      }
    }
  } else if (carries[0] || carries[1]) {
    solveSingle(carries[0] ? 0 : 1);
  }
  // Feasibility: no pulling, each foot's centre of pressure within the CoP box about its sole
  // centre, its tangential force within the friction cone and its yaw moment within the torsional
  // friction.
  Eigen::Vector2d cop_sum = Eigen::Vector2d::Zero();
  double fz_sum = 0.0;
  for (int i = 0; i < 2; ++i) {
    if (!carries[i]) continue;
    const Eigen::Matrix3d R = anchor_[i].R();
    Eigen::Vector3d F = R.transpose() * w[i].head<3>(), Mo = R.transpose() * w[i].tail<3>();
    F.z() = std::max(F.z(), c.min_foot_force);
    // Inside the friction cone (with a margin: MuJoCo's friction constraint is soft).
    const double ft = F.head<2>().norm(), ft_max = 0.8 * p_.contact.friction * F.z();
    if (ft > ft_max) F.head<2>() *= ft_max / ft;
    const double cx = std::clamp(-Mo.y() / F.z(), xc - c.cop_half_length, xc + c.cop_half_length);
    const double cy = std::clamp(Mo.x() / F.z(), -c.cop_half_width, c.cop_half_width);
    Mo.x() = cy * F.z();
    Mo.y() = -cx * F.z();
    const double mz_max = p_.contact.friction * c.yaw_moment_arm * F.z();
    Mo.z() = std::clamp(Mo.z(), -mz_max, mz_max);
    w[i] << R * F, R * Mo;
    cop_sum += F.z() * (anchor_[i] * Eigen::Vector3d(cx, cy, 0)).head<2>();
    fz_sum += F.z();
  }
  if (fz_sum > 0) zmp_cmd_ = cop_sum / fz_sum;
  // The base acceleration those feasible wrenches give, and the accelerations that go with it.
  Vec6 Aw = Vec6::Zero();
  for (int i = 0; i < 2; ++i) Aw += m.J[i].middleCols<6>(b0).transpose() * w[i];
  const Vec6 ab = (carries[0] || carries[1]) ? Vec6(H.partialPivLu().solve(Aw - r)) : ab_des;
  const Eigen::VectorXd qacc = G * ab + g0;
  Eigen::VectorXd tau = m.M * qacc + m.h;
  for (int i = 0; i < 2; ++i) tau -= m.J[i].transpose() * w[i];
  LegJointVector out;
  for (int j = 0; j < kNumLegJoints; ++j) {
    const int dof = m.robot.jointDofAdr(j);
    tau_ff_[j] = tau[dof];
    const JointGroupParams& g = (j % 6) < 3 ? c.hip : ((j % 6) == 3 ? c.knee : c.ankle);
    const double t = tau_ff_[j] + g.kp * (q_ref_[j] - in.q[j]) + g.kd * (dq_ref_[j] - in.dq[j]);
    const double lim = dims_.joints.forLeg(j < 6 ? Side::Left : Side::Right, j % 6).max_torque;
    demand_[j] = t;
    out[j] = std::clamp(t, -lim, lim);
  }
  return out;
}

LegJointVector WalkingController::update(const ControllerSensors& in) {
  if (!in.q.allFinite() || !in.dq.allFinite() || !in.imu.accel.allFinite() || !in.imu.gyro.allFinite()) {
    throw InputError("walking controller: non-finite sensor reading");
  }
  const double dt = 1.0 / p_.controller.rate_hz;
  estimate(in);
  advancePlan(in);
  // The preview servo runs at its own period; between its steps the CoM reference follows the
  // period's jerk.
  if (!started_) {
    stepPreview();
  } else if (preview_phase_ >= preview_.dt() - 1e-9) {
    endPreviewPeriod();
    preview_phase_ = 0.0;
    stepPreview();
  }
  zmp_ref_ = schedule_ ? schedule_->zmp(tau_) : zmp_ref_;
  computeTargets();
  const LegJointVector tau = torques(in);
  started_ = true;
  preview_phase_ += dt;
  const bool held = swinging_ && schedule_ && tau_ >= schedule_->swings()[static_cast<size_t>(swing_)].t_touch;
  if (!held && schedule_ && status_ != ControllerStatus::Failed) tau_ += dt;
  t_ = in.t;
  return tau;
}

}  // namespace polygmap::sim
