// Odometry metrics: RMSE, drift and the 2 Hz high-pass jitter on signals with known spectra.
#include <gtest/gtest.h>

#include <cmath>

#include "polygmap/estimation/odometry_metrics.hpp"

using namespace polygmap::estimation;

TEST(OdometryMetrics, HighPassKeepsFastRemovesSlow) {
  const double fs = 500.0;
  std::vector<Eigen::Vector3d> slow, fast;
  for (int k = 0; k < 5000; ++k) {
    const double t = k / fs;
    slow.emplace_back(0.01 * std::sin(2 * M_PI * 0.1 * t) + 0.02, 0.0, 0.0);  // 0.1 Hz + offset
    fast.emplace_back(0.0, 0.004 * std::sin(2 * M_PI * 10.0 * t), 0.0);       // 10 Hz, 4 mm
  }
  const OdometryMetrics ms = odometryMetrics(slow, fs), mf = odometryMetrics(fast, fs);
  EXPECT_LT(ms.jitter, 1e-5);
  EXPECT_NEAR(mf.jitter, 0.004 / std::sqrt(2.0), 1e-4);
  EXPECT_NEAR(mf.rmse, 0.004 / std::sqrt(2.0), 1e-5);
  EXPECT_NEAR(ms.final_drift, std::abs(slow.back().x()), 1e-15);
  EXPECT_NEAR(mf.max_error, 0.004, 1e-5);
  // The cutoff: -3 dB per pass at 2 Hz, forward-backward gives half the power there.
  std::vector<double> at_cut(5000);
  for (int k = 0; k < 5000; ++k) at_cut[k] = std::sin(2 * M_PI * 2.0 * k / fs);
  const auto y = highPass(at_cut, fs, 2.0);
  double p = 0;
  for (int k = 1000; k < 4000; ++k) p += y[k] * y[k];
  EXPECT_NEAR(std::sqrt(p / 3000), 0.5 / std::sqrt(2.0), 0.01);
}

TEST(OdometryMetrics, EmptyAndDegenerate) {
  EXPECT_EQ(odometryMetrics({}, 500.0).samples, 0);
  EXPECT_EQ(highPass({1.0, 2.0}, 10.0, 6.0), (std::vector<double>{0.0, 0.0}));  // cutoff above Nyquist
}
