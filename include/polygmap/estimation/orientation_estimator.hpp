#pragma once
/// @file Base orientation from the IMU for the linear Kalman filter (which takes it as known).

#include <Eigen/Geometry>

#include "polygmap/core/sensor_data.hpp"
#include "polygmap/estimation/estimation_params.hpp"

namespace polygmap::estimation {

/// Estimates ᵂR_base from an IMU mounted in base_link: gyro integration R ← R exp((ω − b̂ + ωc) Δt)
/// with a Mahony-style accelerometer tilt correction ωc = k_p (f̂ × R̂ᵀe_z) (skipped while
/// | |f| − g | > accel_gate, i.e. during strong accelerations) and an integral gyro-bias estimate
/// b̂̇ = −k_i (f̂ × R̂ᵀe_z). When the IMU gives its own orientation (and `use_imu_orientation`),
/// that is used instead, through a fixed world alignment R_align (ᵂR = R_align ᴵᴹᵁR) so a
/// different IMU yaw reference or an external correction (LIO) carries over.
class OrientationEstimator {
 public:
  /// An estimator with the gains of `params`; the first update() initialises it.
  explicit OrientationEstimator(const OrientationParams& params = {});

  /// Forgets everything; the next sample initialises (from `initial` when given, else from the
  /// accelerometer's tilt with yaw 0).
  void reset();
  void reset(const Eigen::Quaterniond& initial);

  /// One IMU sample; dt = time since the previous sample (ignored for the first). Samples must
  /// be validated by the caller (finite values). `tilt_correction` false: gyro integration only
  /// (another source, the LIO, corrects the tilt).
  void update(const ImuSample& s, double dt, bool tilt_correction = true);

  /// Applies a world-frame correction: R ← ΔR R (e.g. from LIO fusion).
  void correct(const Eigen::Quaterniond& delta_world);

  /// True once a sample has initialised it; the estimate ᵂR_base (world <- base).
  bool initialized() const { return initialized_; }
  const Eigen::Quaterniond& orientation() const { return q_; }
  /// The latest bias-corrected angular rate in the base frame, rad/s.
  const Eigen::Vector3d& angularVelocity() const { return omega_; }
  /// The gyro bias estimate b̂, base frame, rad/s.
  const Eigen::Vector3d& gyroBias() const { return bias_; }

 private:
  OrientationParams params_;
  bool initialized_ = false;
  bool has_initial_ = false;
  Eigen::Quaterniond initial_ = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond align_ = Eigen::Quaterniond::Identity();  ///< world <- IMU reference
  Eigen::Vector3d omega_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
};

/// The orientation whose z axis (in the body) is along the measured specific force, yaw zero.
Eigen::Quaterniond tiltFromAccel(const Eigen::Vector3d& specific_force);

}  // namespace polygmap::estimation
