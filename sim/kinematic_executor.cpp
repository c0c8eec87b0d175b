#include "sim/kinematic_executor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "polygmap/core/error.hpp"

namespace polygmap::sim {

// --- RobotMotion -------------------------------------------------------------------------------

namespace {
/// Quintic smoothstep s(u) = 10u^3 - 15u^4 + 6u^5: s' = s'' = 0 at both ends (C2 joins).
double smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}
}  // namespace

RobotMotion::RobotMotion(const HumanoidDimensions& dims, const Pose& base0, const std::array<Pose, 2>& soles0)
    : kin_(dims), base0_(base0.yawOnly()), soles0_(soles0) {}

void RobotMotion::addBaseMove(Timestamp t0, Timestamp t1, const Pose& to) {
  if (!base_.empty() && t0 < base_.back().t1 - 1e-9) throw InputError("RobotMotion: base moves overlap");
  base_.push_back({t0, std::max(t1, t0 + 1e-6), base(t0), to.yawOnly()});
}

void RobotMotion::addSwing(Side side, Timestamp t0, const planning::SwingRequest& req, const planning::SwingSolution& sol) {
  auto& v = swings_[static_cast<int>(side)];
  const Timestamp t1 = t0 + sol.profile.duration();
  if (!v.empty() && t0 < v.back().t1 - 1e-9) throw InputError("RobotMotion: swings of one foot overlap");
  v.push_back({t0, t1, req, sol});
}

Pose RobotMotion::base(Timestamp t) const {
  // The last move starting at or before t.
  auto it = std::upper_bound(base_.begin(), base_.end(), t, [](Timestamp x, const BaseMove& m) { return x < m.t0; });
  if (it == base_.begin()) return base0_;
  const BaseMove& m = *(it - 1);
  if (t >= m.t1) return m.to;
  const double s = smoothstep((t - m.t0) / (m.t1 - m.t0));
  const Eigen::Vector3d p = m.from.translation + s * (m.to.translation - m.from.translation);
  const double yaw = m.from.yaw() + s * wrapAngle(m.to.yaw() - m.from.yaw());
  return Pose::fromXYZYaw(p.x(), p.y(), p.z(), yaw);
}

Pose RobotMotion::sole(Side side, Timestamp t) const {
  const auto& v = swings_[static_cast<int>(side)];
  auto it = std::upper_bound(v.begin(), v.end(), t, [](Timestamp x, const Swing& s) { return x < s.t0; });
  if (it == v.begin()) return soles0_[static_cast<int>(side)];
  const Swing& s = *(it - 1);
  const double ts = std::min(t - s.t0, s.t1 - s.t0);
  const Eigen::Vector3d p = planning::swingPosition(s.req, s.sol, ts);
  return Pose::fromXYZYaw(p.x(), p.y(), p.z(), planning::swingYaw(s.req, s.sol, ts));
}

bool RobotMotion::swinging(Side side, Timestamp t) const {
  for (const Swing& s : swings_[static_cast<int>(side)]) {
    if (t > s.t0 && t < s.t1) return true;
  }
  return false;
}

bool RobotMotion::legAngles(Timestamp t, LegJointVector& q) const {
  const Pose B = base(t);
  bool ok = true;
  for (Side s : {Side::Left, Side::Right}) {
    LegAngles qs = q.segment<kJointsPerLeg>(kJointsPerLeg * static_cast<int>(s));
    if (!kin_.inverse(s, B.inverse() * sole(s, t), qs)) ok = false;
    q.segment<kJointsPerLeg>(kJointsPerLeg * static_cast<int>(s)) = qs;
  }
  return ok;
}

RobotState RobotMotion::at(Timestamp t, bool* reachable) const {
  constexpr double h = 1e-3;
  RobotState s;
  s.t = t;
  const Pose Bm = base(t - h), B0 = base(t), Bp = base(t + h);
  s.T_world_base = B0;
  s.v_world = (Bp.translation - Bm.translation) / (2 * h);
  s.a_world = (Bp.translation - 2 * B0.translation + Bm.translation) / (h * h);
  const double yr = wrapAngle(Bp.yaw() - Bm.yaw()) / (2 * h);
  const double ya = (wrapAngle(Bp.yaw() - B0.yaw()) - wrapAngle(B0.yaw() - Bm.yaw())) / (h * h);
  s.omega_world = Eigen::Vector3d(0, 0, yr);
  s.omega_body = B0.R().transpose() * s.omega_world;
  s.alpha_world = Eigen::Vector3d(0, 0, ya);
  for (Side side : {Side::Left, Side::Right}) {
    const int i = static_cast<int>(side);
    s.T_world_sole[i] = sole(side, t);
    s.v_sole_world[i] = (sole(side, t + h).translation - sole(side, t - h).translation) / (2 * h);
    s.in_contact[i] = !swinging(side, t);
  }
  LegJointVector qm = LegJointVector::Zero(), qp = LegJointVector::Zero();
  bool ok = legAngles(t, s.q);
  qm = s.q;
  qp = s.q;
  ok = legAngles(t - h, qm) && ok;
  ok = legAngles(t + h, qp) && ok;
  s.dq = (qp - qm) / (2 * h);
  if (reachable) *reachable = ok;
  return s;
}

// --- KinematicExecutor -------------------------------------------------------------------------

namespace {
/// The executor's landing-error stream: the sensor models' stream type, its own id.
constexpr uint64_t kExecutorStream = 0x4558454355ull;
}  // namespace

KinematicExecutor::KinematicExecutor(const Scene& scene, const Config& cfg, const Pose& base0, const std::array<Pose, 2>& soles0)
    : cfg_(cfg), lp_(cfg.loop), foot_(cfg.robot.foot), solids_(scene), motion_(cfg.robot, base0, soles0), body_(cfg.robot),
      imu_(cfg.sim.imu, static_cast<uint64_t>(cfg.sim.seed)), enc_(cfg.sim.encoders, static_cast<uint64_t>(cfg.sim.seed)),
      exec_rng_(static_cast<uint64_t>(cfg.sim.seed), kExecutorStream), T_base_cam_(cameraMountInBase(cfg.sim.camera)) {
  bool ok = true;
  motion_.at(0.0, &ok);
  if (!ok) throw InputError("climb: the legs cannot reach the initial stance (planning.torso_height too high?)");
  MjcfOptions mo;
  mo.robot_bodies = body_.mjcf();
  mo.offwidth = std::max(mo.offwidth, cfg.sim.camera.intrinsics.width);
  mo.offheight = std::max(mo.offheight, cfg.sim.camera.intrinsics.height);
  world_ = std::make_unique<MujocoWorld>(MujocoWorld::fromXml(toMjcf(scene, mo)));
}

const RobotState& KinematicExecutor::at(Timestamp t) {
  if (!cached_valid_ || cached_.t != t) {
    cached_ = motion_.at(t);
    cached_valid_ = true;
  }
  return cached_;
}

Pose KinematicExecutor::prepareFrame(Timestamp t) {
  const RobotState& s = at(t);
  body_.apply(*world_, s.T_world_base, s.q);  // the camera sees the robot's own legs and feet
  world_->forward();
  return s.T_world_base * T_base_cam_;
}

void KinematicExecutor::startPlan(const planning::Plan& plan, const Pose& corr, const Pose&, Timestamp t0) {
  plan_ = &plan;
  corr_ = corr;
  t0_ = t0;
}

Timestamp KinematicExecutor::startStep(size_t k, StepRecord& rec) {
  if (!plan_ || k >= plan_->steps.size()) throw InputError("kinematic robot: no planned step " + std::to_string(k));
  cached_valid_ = false;  // the motion changes from here on
  step_failure_.clear();
  const planning::PlannedStep& ps = plan_->steps[k];
  const Pose& corr = corr_;
  const Timestamp t0 = t0_;
  const Side side = ps.footstep.side;
  const Timestamp t_lift = t0 + ps.footstep.t_liftoff;
  const double T = ps.swing.profile.duration();
  const Timestamp t_touch = t_lift + T;
  const Timestamp t_end = t0 + ps.footstep.t_touchdown + ps.t_transfer;
  rec.side = side;
  rec.t_liftoff = t_lift;
  rec.t_touchdown = t_touch;
  rec.planned = ps.footstep.position;
  rec.planned_yaw = ps.footstep.yaw;

  // The controller tracks the plan in its odometry frame: the true target is corr * planned,
  // plus the landing error (bias along / across the heading, white Gaussian per step).
  const double corr_yaw = corr.yaw();
  const double yaw_true = wrapAngle(ps.footstep.yaw + corr_yaw + lp_.landing_yaw_sigma_deg * M_PI / 180.0 * exec_rng_());
  Eigen::Vector3d target = corr * ps.footstep.position;
  const Eigen::Vector2d e_local(lp_.landing_bias_x + lp_.landing_sigma * exec_rng_(), lp_.landing_bias_y + lp_.landing_sigma * exec_rng_());
  target.head<2>() += Eigen::Rotation2Dd(yaw_true) * e_local;
  // The foot comes down until it touches: the highest true surface under the sole.
  const Pose sole_xy = Pose::fromXYZYaw(target.x(), target.y(), 0.0, yaw_true);
  const std::optional<double> land = landingHeight(solids_, foot_, sole_xy);
  if (!land) {
    step_failure_ = "no ground under the landing foot";
    return -std::numeric_limits<double>::infinity();  // nothing to advance to
  }
  const double z_land = *land;
  target.z() = z_land;
  // Support: the sole's area on a surface within support_tolerance of the landing height, on
  // 1 x 1.2 cm cells (26 x 8 for the 26 x 9.6 cm foot).
  const SoleSupport sup = soleSupport(solids_, foot_, sole_xy, z_land, lp_.support_tolerance);
  rec.support = sup.support;
  rec.surface_id = sup.surface_id;
  rec.executed = target;
  rec.executed_yaw = yaw_true;
  rec.executed_odom = corr.inverse() * target;
  rec.error = (rec.executed_odom - rec.planned).head<2>().norm();
  rec.planned_height = (corr * ps.footstep.position).z();
  rec.true_height = z_land;

  // The executed swing: the plan's profile and lift delay between the true ends.
  const Pose start = motion_.sole(side, t_lift);
  planning::SwingRequest req = ps.request;
  req.start = start.translation;
  req.yaw_start = start.yaw();
  req.end = target;
  req.yaw_end = yaw_true;
  planning::SwingSolution sol = ps.swing;
  sol.profile.z_start = req.start.z();
  sol.profile.z_land = z_land;
  sol.profile.z_apex = std::max(ps.swing.profile.z_apex + (corr * ps.start).z() - ps.start.z(),
                                std::max(req.start.z(), z_land) + 1e-3);
  rec.apex = sol.profile.z_apex;
  motion_.addSwing(side, t_lift, req, sol);
  const Eigen::Vector3d& tp = ps.torso.position;
  motion_.addBaseMove(t_lift, t_end, corr * Pose::fromXYZYaw(tp.x(), tp.y(), tp.z(), ps.torso.yaw));

  // Judge the swing: the swept sole box against the true solids (toe/heel vs riser/nosing).
  const double box_h = cfg_.planning.box_height;
  std::vector<Eigen::Vector3d> box = soleGrid(foot_, 7, 3, 0.0);
  for (const auto& p : soleGrid(foot_, 7, 3, 0.5 * box_h)) box.push_back(p);
  for (const auto& p : soleGrid(foot_, 7, 3, box_h)) box.push_back(p);
  std::string fail;
  for (double ts = 0.0; ts <= T + 1e-9 && fail.empty(); ts += 0.005) {
    const Pose S = motion_.sole(side, t_lift + ts);
    for (const auto& p : box) {
      const std::string* name = nullptr;
      const double d = solids_.depth(S * p, &name);
      rec.max_penetration = std::max(rec.max_penetration, d);
      if (d > lp_.collision_tolerance) {
        char b[256];
        std::snprintf(b, sizeof b, "%s of the %s foot hit '%s' during the swing (%.1f mm deep, %.2f s after lift-off)",
                      p.x() > 0 ? "toe" : "heel", toString(side), name ? name->c_str() : "?", d * 1e3, ts);
        fail = b;
        break;
      }
    }
  }
  rec.max_penetration = std::max(rec.max_penetration, 0.0);
  // Reach: IK of both legs along the whole step.
  for (double t = t_lift; t <= t_end + 1e-9 && fail.empty(); t += 0.02) {
    bool ok = true;
    motion_.at(t, &ok);
    if (!ok) {
      char b[160];
      std::snprintf(b, sizeof b, "legs cannot reach the executed poses (IK) at t = %.2f s", t);
      fail = b;
    }
  }
  if (fail.empty() && rec.support < lp_.min_support) {
    char b[200];
    std::snprintf(b, sizeof b, "%s foot landed with %.0f%% of the sole on surface %d (< %.0f%%)", toString(side),
                  rec.support * 100, rec.surface_id, lp_.min_support * 100);
    fail = b;
  }
  if (fail.empty() && std::abs(rec.planned_height - rec.true_height) > lp_.tread_height_tolerance) {
    char b[200];
    std::snprintf(b, sizeof b, "planned tread height %.3f m vs true %.3f m (error %.0f mm)", rec.planned_height,
                  rec.true_height, (rec.planned_height - rec.true_height) * 1e3);
    fail = b;
  }
  step_failure_ = fail;
  return fail.empty() ? t_end : t_touch;
}

bool KinematicExecutor::stepDone(size_t, Timestamp, StepRecord& rec, Timestamp&) {
  rec.failure = step_failure_;
  return true;
}

}  // namespace polygmap::sim
