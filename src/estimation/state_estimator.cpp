#include "polygmap/estimation/state_estimator.hpp"

#include <algorithm>
#include <cmath>

#include "polygmap/core/error.hpp"
#include "polygmap/estimation/lio_fusion.hpp"

namespace polygmap::estimation {

namespace {

constexpr double kDeg = M_PI / 180.0;

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
bool finite(const Eigen::Quaterniond& q) {
  return q.coeffs().allFinite() && std::abs(q.norm() - 1.0) < 1e-3;
}
bool finite(const Pose& p) { return p.translation.allFinite() && finite(p.rotation); }

}  // namespace

StateEstimator::StateEstimator(const EstimationParams& params, std::shared_ptr<const LegKinematics> kinematics)
    : params_(params), kinematics_(std::move(kinematics)) {
  if (!kinematics_) throw InputError("StateEstimator: no leg kinematics given");
  base_.orientation = OrientationEstimator(params.orientation);
  fused_.orientation = OrientationEstimator(params.orientation);
  base_.kf = LegKalmanFilter(params.kf);
  fused_.kf = LegKalmanFilter(params.kf);
  const Eigen::Vector3d rpy = params.fusion.lidar_rpy_deg * kDeg;
  T_base_lidar_ = Pose::fromXYZRPY(params.fusion.lidar_in_base.x(), params.fusion.lidar_in_base.y(),
                                   params.fusion.lidar_in_base.z(), rpy.x(), rpy.y(), rpy.z());
}

void StateEstimator::setInitialPose(const Pose& T) {
  if (!finite(T)) throw InputError("StateEstimator: initial pose is not finite");
  initial_pose_ = T;
  base_.orientation.reset(T.rotation);
  fused_.orientation.reset(T.rotation);
  aligned_ = true;
}

void StateEstimator::setLidarInBase(const Pose& T) {
  if (!finite(T)) throw InputError("StateEstimator: LiDAR extrinsic is not finite");
  T_base_lidar_ = T;
}

bool StateEstimator::addJoints(const JointSample& s) {
  if (!isValidTimestamp(s.t) || !s.q.allFinite() || !s.dq.allFinite()) {
    ++stats_.rejected_non_finite;
    return false;
  }
  if (joints_ && s.t < joints_->t) {
    ++stats_.rejected_backward;
    return false;
  }
  joints_ = s;
  ++stats_.joints;
  return true;
}

bool StateEstimator::addContacts(const ContactSample& s) {
  if (!isValidTimestamp(s.t)) {
    ++stats_.rejected_non_finite;
    return false;
  }
  if (have_contacts_ && s.t < contacts_.t) {
    ++stats_.rejected_backward;
    return false;
  }
  contacts_ = s;
  have_contacts_ = true;
  ++stats_.contacts;
  return true;
}

bool StateEstimator::addLio(const LioSample& s) {
  if (!isValidTimestamp(s.t) || !std::isfinite(s.t_arrival) || !finite(s.T_world_lidar)) {
    ++stats_.rejected_non_finite;
    return false;
  }
  if (s.t <= t_lio_received_ || s.t_arrival < s.t) {
    ++stats_.rejected_backward;
    return false;
  }
  t_lio_received_ = s.t;
  ++stats_.lio;
  has_lidar_ = true;
  t_lidar_ = s.t;
  odom_lidar_ = lidarToBase(s.T_world_lidar, T_base_lidar_);
  pending_lio_.push_back(s);
  // Blend now what the filter has already passed; the rest waits for the IMU.
  while (!pending_lio_.empty() && !history_.empty() && pending_lio_.front().t <= history_.back().t) {
    processLio(pending_lio_.front());
    pending_lio_.pop_front();
  }
  return true;
}

std::optional<Odometry> StateEstimator::addImu(const ImuSample& s) {
  if (!isValidTimestamp(s.t) || !finite(s.accel) || !finite(s.gyro) || (s.has_orientation && !finite(s.orientation))) {
    ++stats_.rejected_non_finite;
    return std::nullopt;
  }
  if (s.t <= t_imu_) {
    ++stats_.rejected_backward;
    return std::nullopt;
  }
  if (!joints_) {
    ++stats_.waiting;
    return std::nullopt;
  }
  double dt = t_imu_ < 0 ? 0.0 : s.t - t_imu_;
  if (dt > params_.max_imu_gap) {
    ++stats_.imu_gaps;
    dt = params_.max_imu_gap;
  }
  t_imu_ = s.t;
  ++stats_.imu;

  kinematics_->contacts(joints_->q, joints_->dq, kin_);
  LegKalmanFilter::Stance stance;
  for (int i = 0; i < kNumContacts; ++i) stance[i] = !have_contacts_ || contacts_.in_contact[i / 4];
  stepChannel(base_, s, dt, kin_, stance, false);
  stepChannel(fused_, s, dt, kin_, stance, true);

  history_.push_back({s.t, fused_.kf.basePosition(), fused_.orientation.orientation()});
  while (history_.size() > 2 && history_.front().t < s.t - params_.fusion.history) history_.pop_front();
  while (!pending_lio_.empty() && pending_lio_.front().t <= s.t) {
    processLio(pending_lio_.front());
    pending_lio_.pop_front();
  }

  Odometry out;
  out.t = s.t;
  out.odom_base = channelPose(base_);
  out.v_base = base_.kf.baseVelocity();
  out.odom_fused = channelPose(fused_);
  out.v_fused = fused_.kf.baseVelocity();
  out.has_lidar = has_lidar_;
  out.t_lidar = t_lidar_;
  out.odom_lidar = odom_lidar_;
  return out;
}

void StateEstimator::stepChannel(Channel& c, const ImuSample& s, double dt, const ContactKinematics& kin,
                                 const LegKalmanFilter::Stance& stance, bool use_map) {
  // The fused channel's tilt comes from the LIO while it arrives (OrientationParams::tilt_with_lio);
  // after 1 s of LIO silence the accelerometer's correction takes over again.
  const bool lio_tilt = use_map && params_.fusion.enabled && has_lidar_ && s.t - t_lidar_ <= 1.0 && !params_.orientation.tilt_with_lio;
  c.orientation.update(s, dt, !lio_tilt);
  const Eigen::Matrix3d R = c.orientation.orientation().toRotationMatrix();
  if (!c.started) {
    const Eigen::Vector3d p0 = initial_pose_ ? initial_pose_->translation : Eigen::Vector3d::Zero();
    std::array<Eigen::Vector3d, kNumContacts> pc;
    for (int i = 0; i < kNumContacts; ++i) {
      pc[i] = p0 + R * kin.position[i];
      c.heights[i] = pc[i].z();
      c.height_from_map[i] = false;
      if (use_map && tread_height_ && stance[i]) {
        if (const auto h = tread_height_(pc[i]); h && std::isfinite(*h) && std::abs(*h - pc[i].z()) <= params_.tread_height_gate) {
          c.heights[i] = *h;
          c.height_from_map[i] = true;
        }
      }
    }
    c.kf.reset(p0, Eigen::Vector3d::Zero(), pc);
    c.stance = stance;
    c.started = true;
    return;
  }
  const Eigen::Vector3d a_world = R * s.accel - Eigen::Vector3d(0, 0, params_.orientation.gravity);
  c.kf.predict(a_world, dt, stance);
  for (int i = 0; i < kNumContacts; ++i) {
    if (stance[i] && !c.stance[i]) {
      // Touchdown: the tread's height when the map knows it, else the contact's height now.
      const Eigen::Vector3d p = c.kf.basePosition() + R * kin.position[i];
      c.heights[i] = p.z();
      c.height_from_map[i] = false;
      if (use_map && tread_height_) {
        if (const auto h = tread_height_(p); h && std::isfinite(*h) && std::abs(*h - p.z()) <= params_.tread_height_gate) {
          c.heights[i] = *h;
          c.height_from_map[i] = true;
        }
      }
    }
  }
  c.stance = stance;
  c.kf.update(LegKalmanFilter::measurement(R, c.orientation.angularVelocity(), kin, c.heights), stance);
}

void StateEstimator::applyCorrection(Channel& c, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  LegKalmanFilter::StateVector x = c.kf.state();
  x.head<3>() = R * x.head<3>() + t;
  x.segment<3>(3) = R * x.segment<3>(3);
  for (int i = 0; i < kNumContacts; ++i) {
    const Eigen::Vector3d before = x.segment<3>(6 + 3 * i);
    x.segment<3>(6 + 3 * i) = R * before + t;
    if (!c.height_from_map[i]) c.heights[i] += x(6 + 3 * i + 2) - before.z();
  }
  c.kf.setState(x);
  c.orientation.correct(Eigen::Quaterniond(R));
}

namespace {

// The complementary weight alpha, or, while the samples after an alignment on LIO are averaged
// (k > 0: the k-th since), the running mean's k / (k + 1) as long as that is smaller; k drops to
// 0 for good once alpha takes over.
double averagingWeight(double alpha, int& k) {
  if (k > 0) {
    const double mean = k / (k + 1.0);
    if (mean < alpha) {
      ++k;
      return mean;
    }
  }
  k = 0;
  return alpha;
}

}  // namespace

void StateEstimator::processLio(const LioSample& s) {
  if (!params_.fusion.enabled || history_.empty()) return;
  if (s.t < history_.front().t) {
    ++stats_.lio_too_old;
    return;
  }
  // The fused channel's pose at the LIO time (interpolated between buffered IMU steps).
  auto it = std::lower_bound(history_.begin(), history_.end(), s.t,
                             [](const HistoryEntry& e, Timestamp t) { return e.t < t; });
  Pose T_kf;
  if (it == history_.end()) {
    T_kf = Pose(history_.back().q, history_.back().p);
  } else if (it == history_.begin() || it->t == s.t) {
    T_kf = Pose(it->q, it->p);
  } else {
    const auto prev = std::prev(it);
    const double u = (s.t - prev->t) / (it->t - prev->t);
    T_kf = interpolate(Pose(prev->q, prev->p), Pose(it->q, it->p), u);
  }
  const Pose T_lio = lidarToBase(s.T_world_lidar, T_base_lidar_);

  Pose T_fused;
  if (!aligned_) {
    // No initial pose: the first LIO sample fixes the world frame for both channels.
    T_fused = T_lio;
    aligned_ = true;
    lio_averaged_ = 1;
    lio_z_averaged_ = 1;
    const Pose C = T_fused * T_kf.inverse();
    applyCorrection(base_, C.R(), C.translation);
  } else {
    const Eigen::Vector3d dp = T_lio.translation - T_kf.translation;
    const Eigen::Vector3d dtheta = so3Log(T_kf.R().transpose() * T_lio.R());
    const bool jump = dp.norm() > params_.fusion.gate_position ||
                      dtheta.norm() > params_.fusion.gate_rotation_deg * kDeg;
    if (jump) {
      if (gate_since_ < 0) gate_since_ = s.t;
      if (s.t - gate_since_ < params_.fusion.gate_hold) {
        ++stats_.lio_gated;
        return;
      }
      ++stats_.lio_followed_jump;  // persistent: follow, but only at the clipped rate below
    } else {
      gate_since_ = -1.0;
    }
    const double dt = t_lio_used_ < 0 ? params_.fusion.max_dt : std::clamp(s.t - t_lio_used_, 1e-6, params_.fusion.max_dt);
    // Aligned on one LIO sample, the fused pose carries that sample's error (the LIO's own noise,
    // mm); the filter then forgets it with time constant tau. Until the complementary weight
    // takes over, the k-th sample after the alignment gets weight 1/(k+1) instead: the fused pose
    // follows the running mean of the samples (the exponential filter started as an average),
    // so the world frame is their average, not the first one's error. Not after an initial pose,
    // which is taken as exact.
    const double alpha = averagingWeight(complementaryAlpha(params_.fusion.tau, dt), lio_averaged_);
    T_fused = complementaryBlend(T_kf, T_lio, alpha);
    // The height with its own weight (tau_z): the legs measure it from the contact heights, to a
    // mm per tread where the map gives them, while the LIO's vertical drift is a random walk.
    // After an alignment on LIO its running mean sets the world frame's height the same way.
    const double alpha_z = averagingWeight(complementaryAlpha(params_.fusion.tau_z, dt), lio_z_averaged_);
    T_fused.translation.z() = alpha_z * T_kf.translation.z() + (1.0 - alpha_z) * T_lio.translation.z();
    // Clip the correction step (a glitch that passes the gate never moves the output far).
    Eigen::Vector3d cp = T_fused.translation - T_kf.translation;
    Eigen::Vector3d cr = so3Log(T_kf.R().transpose() * T_fused.R());
    bool limited = false;
    if (cp.norm() > params_.fusion.max_step) {
      cp *= params_.fusion.max_step / cp.norm();
      limited = true;
    }
    const double max_rot = params_.fusion.max_step_rotation_deg * kDeg;
    if (cr.norm() > max_rot) {
      cr *= max_rot / cr.norm();
      limited = true;
    }
    if (limited) ++stats_.lio_limited;
    T_fused = Pose(Eigen::Matrix3d(T_kf.R() * so3Exp(cr)), Eigen::Vector3d(T_kf.translation + cp));
  }
  t_lio_used_ = s.t;

  // C maps the filter's pose at t onto the fused pose; carry it forward to now and to the
  // buffered states after t (a later LIO sample compares against corrected states).
  const Pose C = T_fused * T_kf.inverse();
  const Eigen::Matrix3d CR = C.R();
  applyCorrection(fused_, CR, C.translation);
  for (auto h = it; h != history_.end(); ++h) {
    h->p = CR * h->p + C.translation;
    h->q = (C.rotation * h->q).normalized();
  }
}

}  // namespace polygmap::estimation
