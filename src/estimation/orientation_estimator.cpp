#include "polygmap/estimation/orientation_estimator.hpp"

#include <cmath>

#include "polygmap/core/pose.hpp"

namespace polygmap::estimation {

Eigen::Quaterniond tiltFromAccel(const Eigen::Vector3d& f) {
  if (f.norm() < 1e-9) return Eigen::Quaterniond::Identity();
  // At rest f = Rᵀ (0, 0, g): roll and pitch follow; yaw is unobservable and set to 0.
  const Eigen::Vector3d u = f.normalized();
  const double roll = std::atan2(u.y(), u.z());
  const double pitch = std::atan2(-u.x(), std::sqrt(u.y() * u.y() + u.z() * u.z()));
  return Eigen::Quaterniond(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

OrientationEstimator::OrientationEstimator(const OrientationParams& params) : params_(params) {}

void OrientationEstimator::reset() {
  initialized_ = false;
  has_initial_ = false;
  bias_.setZero();
  omega_.setZero();
}

void OrientationEstimator::reset(const Eigen::Quaterniond& initial) {
  reset();
  has_initial_ = true;
  initial_ = initial.normalized();
}

void OrientationEstimator::update(const ImuSample& s, double dt, bool tilt_correction) {
  const bool use_imu = params_.use_imu_orientation && s.has_orientation;
  if (!initialized_) {
    q_ = has_initial_ ? initial_ : (use_imu ? s.orientation.normalized() : tiltFromAccel(s.accel));
    if (use_imu) align_ = q_ * s.orientation.normalized().conjugate();
    omega_ = s.gyro;
    initialized_ = true;
    return;
  }
  if (use_imu) {
    q_ = (align_ * s.orientation).normalized();
    omega_ = s.gyro - bias_;
    return;
  }
  Eigen::Vector3d w = s.gyro - bias_;
  omega_ = w;
  const double fn = s.accel.norm();
  if (tilt_correction && fn > 1e-6 && std::abs(fn - params_.gravity) <= params_.accel_gate) {
    // Mahony: e = f̂ × v̂ with v̂ = R̂ᵀ e_z the estimated "up" in the body; ω + k_p e turns v̂ to f̂.
    const Eigen::Vector3d v = q_.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d e = (s.accel / fn).cross(v);
    w += params_.tilt_gain * e;
    bias_ -= params_.bias_gain * e * dt;
  }
  q_ = (q_ * Eigen::Quaterniond(so3Exp(w * dt))).normalized();
}

void OrientationEstimator::correct(const Eigen::Quaterniond& delta) {
  q_ = (delta * q_).normalized();
  align_ = (delta * align_).normalized();
}

}  // namespace polygmap::estimation
