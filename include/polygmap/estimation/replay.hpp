#pragma once
/// @file Offline replay of recorded sensor streams through the StateEstimator and evaluation of
/// its three odometries against ground truth (used by `polygmap estimate` and the sim tests).

#include <vector>

#include "polygmap/core/sensor_data.hpp"
#include "polygmap/estimation/odometry_metrics.hpp"
#include "polygmap/estimation/state_estimator.hpp"

namespace polygmap::estimation {

/// Recorded streams, each sorted by time (LIO by measurement time; fed at t_arrival).
struct SensorLog {
  std::vector<ImuSample> imu;
  std::vector<JointSample> joints;
  std::vector<ContactSample> contacts;
  std::vector<LioSample> lio;
};

/// Feeds the log in arrival order (before each IMU sample: the joint and contact samples stamped
/// at or before it and the LIO samples that arrived by then) and returns every output.
std::vector<Odometry> replay(StateEstimator& estimator, const SensorLog& log);

/// The ground-truth pose at t (linear / slerp between the two neighbouring samples; clamped at
/// the ends). `truth` sorted by time, non-empty.
Pose interpolatePose(const std::vector<StampedPose>& truth, Timestamp t);

/// The three odometries' metrics (position errors against `truth`): odom_base and odom_fused at
/// the outputs' times (IMU rate), odom_lidar at the LIO measurement times (its own rate, so
/// its jitter is the LIO's). Samples outside the ground truth's time span are ignored.
struct OdometryEvaluation {
  OdometryMetrics base, lidar, fused;
  double output_rate_hz = 0.0, lidar_rate_hz = 0.0;
};
/// The evaluation above; `highpass_hz`: the jitter's high-pass cut-off, Hz.
OdometryEvaluation evaluate(const std::vector<Odometry>& outputs, const std::vector<LioSample>& lio,
                            const Pose& T_base_lidar, const std::vector<StampedPose>& truth, double highpass_hz = 2.0);

}  // namespace polygmap::estimation
