#pragma once
/// @file The closed loop's state-estimation accuracy: the three odometries of a climb's trajectory
/// (leg-kinematic odom_base, LIO odom_lidar, fused odom_fused) against the true base, with the
/// metrics `polygmap estimate` gives a recorded dataset (RMSE, 2 Hz high-pass jitter, drift).

#include <optional>
#include <vector>

#include "polygmap/estimation/odometry_metrics.hpp"
#include "sim/closed_loop.hpp"

namespace polygmap::sim {

/// The odometries' position errors (odometry − true base translation, world = odometry frame,
/// which the loop starts on the true pose), each through estimation::odometryMetrics at the
/// trajectory's sample rate. odom_lidar counts only the rows after its first LIO sample.
struct TrajectoryMetrics {
  estimation::OdometryMetrics base, lidar, fused;
  double rate_hz = 0.0;  ///< the trajectory's sample rate (its median interval's inverse)
};

/// std::nullopt with fewer than two rows or no positive interval between them (nothing to rate).
std::optional<TrajectoryMetrics> trajectoryMetrics(const std::vector<TrajectoryRow>& rows);

}  // namespace polygmap::sim
