#pragma once
/// @file Accuracy metrics of an odometry against ground truth: RMSE, high-frequency jitter,
/// final drift and height error (the numbers of `polygmap estimate` and the sim accuracy tests).

#include <vector>

#include <Eigen/Core>

namespace polygmap::estimation {

/// Metrics of one odometry's position error e_k = p_est(t_k) − p_true(t_k), sampled uniformly.
struct OdometryMetrics {
  int samples = 0;
  double rmse = 0.0;         ///< sqrt(mean |e|²), m
  double jitter = 0.0;       ///< RMS of |HP(e)|, HP = zero-phase 2nd-order Butterworth high-pass, m
  double final_drift = 0.0;  ///< |e| at the last sample, m
  double max_z_error = 0.0;  ///< max |e_z|, m
  double max_error = 0.0;    ///< max |e|, m
};

/// Zero-phase high-pass (2nd-order Butterworth at `cutoff_hz`, run forward then backward, so
/// 4th-order magnitude) of a signal sampled at `rate_hz`. Empty or cutoff >= Nyquist: zeros.
std::vector<double> highPass(const std::vector<double>& x, double rate_hz, double cutoff_hz);

/// The metrics of uniformly sampled position errors at `rate_hz`; the jitter ignores
/// `edge_seconds` at both ends (filter transients).
OdometryMetrics odometryMetrics(const std::vector<Eigen::Vector3d>& errors, double rate_hz, double highpass_hz = 2.0,
                                double edge_seconds = 0.5);

}  // namespace polygmap::estimation
