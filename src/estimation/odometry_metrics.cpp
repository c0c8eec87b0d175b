#include "polygmap/estimation/odometry_metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace polygmap::estimation {

namespace {

// One pass of the biquad high-pass, started from the first sample at rest (no step transient).
void biquadHighPass(std::vector<double>& x, double rate, double fc) {
  const double K = std::tan(M_PI * fc / rate);
  const double norm = 1.0 / (1.0 + std::sqrt(2.0) * K + K * K);
  const double b0 = norm, b1 = -2.0 * norm, b2 = norm;
  const double a1 = 2.0 * (K * K - 1.0) * norm, a2 = (1.0 - std::sqrt(2.0) * K + K * K) * norm;
  double x1 = x.front(), x2 = x.front(), y1 = 0.0, y2 = 0.0;
  for (double& v : x) {
    const double y = b0 * v + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
    x2 = x1;
    x1 = v;
    y2 = y1;
    y1 = y;
    v = y;
  }
}

}  // namespace

std::vector<double> highPass(const std::vector<double>& x, double rate, double fc) {
  std::vector<double> y(x);
  if (y.empty() || !(fc > 0.0) || fc >= 0.5 * rate) {
    std::fill(y.begin(), y.end(), 0.0);
    return y;
  }
  biquadHighPass(y, rate, fc);
  std::reverse(y.begin(), y.end());
  biquadHighPass(y, rate, fc);
  std::reverse(y.begin(), y.end());
  return y;
}

OdometryMetrics odometryMetrics(const std::vector<Eigen::Vector3d>& e, double rate, double hp, double edge) {
  OdometryMetrics m;
  m.samples = static_cast<int>(e.size());
  if (e.empty()) return m;
  double ss = 0;
  for (const auto& v : e) {
    ss += v.squaredNorm();
    m.max_z_error = std::max(m.max_z_error, std::abs(v.z()));
    m.max_error = std::max(m.max_error, v.norm());
  }
  m.rmse = std::sqrt(ss / e.size());
  m.final_drift = e.back().norm();
  std::array<std::vector<double>, 3> hpa;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> c(e.size());
    for (size_t k = 0; k < e.size(); ++k) c[k] = e[k][a];
    hpa[a] = highPass(c, rate, hp);
  }
  const size_t skip = static_cast<size_t>(edge * rate);
  double js = 0;
  size_t n = 0;
  for (size_t k = skip; k + skip < e.size(); ++k, ++n) js += hpa[0][k] * hpa[0][k] + hpa[1][k] * hpa[1][k] + hpa[2][k] * hpa[2][k];
  m.jitter = n ? std::sqrt(js / n) : 0.0;
  return m;
}

}  // namespace polygmap::estimation
