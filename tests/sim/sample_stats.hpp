#pragma once
// Sample statistics shared by the sensor-model tests.

#include <cmath>
#include <vector>

namespace polygmap::test {

/// Unbiased sample standard deviation (n - 1 in the denominator).
inline double stddev(const std::vector<double>& x) {
  double m = 0;
  for (double v : x) m += v;
  m /= static_cast<double>(x.size());
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

}  // namespace polygmap::test
