// The climb's odometry metrics (sim/trajectory_metrics.hpp) on trajectories with known errors.
#include <cmath>

#include <gtest/gtest.h>

#include "sim/trajectory_metrics.hpp"

using namespace polygmap;
using namespace polygmap::sim;

TEST(TrajectoryMetrics, ConstantOffsetIsRmseWithoutJitterAndVibrationIsJitter) {
  std::vector<TrajectoryRow> rows;
  const double rate = 50.0;
  for (int k = 0; k <= 1000; ++k) {  // 20 s walking up at 0.3 m/s, 0.15 m/s
    TrajectoryRow r;
    r.t = k / rate;
    r.true_base = Pose::fromXYZYaw(0.3 * r.t, 0.0, 0.8 + 0.15 * r.t, 0.0);
    r.odom_fused = Pose::fromXYZYaw(0.3 * r.t + 0.01, 0.0, 0.8 + 0.15 * r.t, 0.0);  // 1 cm behind the truth, always
    // The leg odometry vibrates 3 mm at 5 Hz in z (impacts), above the 2 Hz high-pass.
    r.odom_base = Pose::fromXYZYaw(0.3 * r.t, 0.0, 0.8 + 0.15 * r.t + 0.003 * std::sin(2 * M_PI * 5.0 * r.t), 0.0);
    r.has_lidar = r.t >= 1.0;
    r.odom_lidar = r.has_lidar ? r.true_base : Pose::fromXYZYaw(100, 100, 100, 0);  // meaningless before the first LIO sample
    rows.push_back(r);
  }
  const auto m = trajectoryMetrics(rows);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->rate_hz, rate, 1e-6);
  EXPECT_NEAR(m->fused.rmse, 0.01, 1e-9);
  EXPECT_NEAR(m->fused.final_drift, 0.01, 1e-9);
  EXPECT_LT(m->fused.jitter, 1e-5);
  EXPECT_NEAR(m->fused.max_z_error, 0.0, 1e-9);
  EXPECT_NEAR(m->base.rmse, 0.003 / std::sqrt(2.0), 2e-5);
  // The zero-phase 2 Hz Butterworth passes 5 Hz at 5^4 / (5^4 + 2^4) of its power.
  EXPECT_NEAR(m->base.jitter, 0.003 / std::sqrt(2.0) * 625.0 / 641.0, 1e-4);
  EXPECT_NEAR(m->base.max_z_error, 0.003 * std::sin(0.4 * M_PI), 1e-9);  // 10 samples a period: the peak at 72 deg
  EXPECT_EQ(m->lidar.samples, 951);  // the rows from t = 1 s on
  EXPECT_NEAR(m->lidar.rmse, 0.0, 1e-12);
}

TEST(TrajectoryMetrics, NothingToRateGivesNoMetrics) {
  EXPECT_FALSE(trajectoryMetrics({}));
  std::vector<TrajectoryRow> same(3);  // every row at t = 0
  EXPECT_FALSE(trajectoryMetrics(same));
}
