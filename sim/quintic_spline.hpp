#pragma once
/// @file Piecewise quintic Hermite interpolation (C2: position, velocity and acceleration
/// continuous) with analytic derivatives; the smooth trajectories of the scripted walk.

#include <algorithm>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

namespace polygmap::sim {

/// Value, first and second time derivative of a trajectory at one instant.
template <int N>
struct SplineSample {
  Eigen::Matrix<double, N, 1> p, v, a;
};

/// Quintic smoothstep s(u) = 10u^3 - 15u^4 + 6u^5 on [0, 1] (clamped outside), with its
/// first and second derivative: zero velocity and acceleration at both ends.
inline void smoothstep5(double u, double& s, double& ds, double& dds) {
  if (u <= 0.0) { s = 0; ds = 0; dds = 0; return; }
  if (u >= 1.0) { s = 1; ds = 0; dds = 0; return; }
  const double u2 = u * u, u3 = u2 * u;
  s = u3 * (10.0 - 15.0 * u + 6.0 * u2);
  ds = 30.0 * u2 * (1.0 - 2.0 * u + u2);
  dds = 60.0 * u * (1.0 - 3.0 * u + 2.0 * u2);
}

/// Piecewise quintic Hermite spline in R^N through knots (t_i, p_i, v_i, a_i); each segment
/// matches position, velocity and acceleration at both ends. Outside [t_0, t_n] it holds the
/// end value (zero velocity), so give zero end velocities for a trajectory that starts and
/// ends at rest.
template <int N>
class QuinticSpline {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  /// Knot times must increase strictly; all vectors the same size (>= 1).
  QuinticSpline(std::vector<double> t, std::vector<Vec> p, std::vector<Vec> v, std::vector<Vec> a)
      : t_(std::move(t)), p_(std::move(p)), v_(std::move(v)), a_(std::move(a)) {
    if (t_.empty() || p_.size() != t_.size() || v_.size() != t_.size() || a_.size() != t_.size())
      throw std::invalid_argument("QuinticSpline: knot arrays differ in size or are empty");
    for (size_t i = 1; i < t_.size(); ++i)
      if (!(t_[i] > t_[i - 1])) throw std::invalid_argument("QuinticSpline: knot times must increase");
  }
  QuinticSpline() : QuinticSpline({0.0}, {Vec::Zero()}, {Vec::Zero()}, {Vec::Zero()}) {}

  /// Knots with Catmull-Rom velocities (v_i = (p_{i+1} - p_{i-1}) / (t_{i+1} - t_{i-1})) and zero
  /// accelerations, except that the first and last knot, and any knot equal to a neighbour
  /// (a hold), get zero velocity so the curve never overshoots a pause.
  static QuinticSpline catmullRom(const std::vector<double>& t, const std::vector<Vec>& p) {
    const size_t n = t.size();
    std::vector<Vec> v(n, Vec::Zero()), a(n, Vec::Zero());
    for (size_t i = 1; i + 1 < n; ++i) {
      if ((p[i] - p[i - 1]).norm() < 1e-12 || (p[i + 1] - p[i]).norm() < 1e-12) continue;
      v[i] = (p[i + 1] - p[i - 1]) / (t[i + 1] - t[i - 1]);
    }
    return QuinticSpline(t, p, v, a);
  }

  SplineSample<N> operator()(double t) const {
    SplineSample<N> out;
    if (t <= t_.front() || t_.size() == 1) return hold(0);
    if (t >= t_.back()) return hold(t_.size() - 1);
    const size_t i = static_cast<size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
    const double T = t_[i + 1] - t_[i], s = (t - t_[i]) / T;
    // Power-basis coefficients of p(s) on the unit interval.
    const Vec c0 = p_[i], c1 = T * v_[i], c2 = 0.5 * T * T * a_[i];
    const Vec P = p_[i + 1] - c0 - c1 - c2, V = T * v_[i + 1] - c1 - 2.0 * c2, A = T * T * a_[i + 1] - 2.0 * c2;
    const Vec c3 = 10.0 * P - 4.0 * V + 0.5 * A, c4 = -15.0 * P + 7.0 * V - A, c5 = 6.0 * P - 3.0 * V + 0.5 * A;
    out.p = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))));
    out.v = (c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))) / T;
    out.a = (2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5))) / (T * T);
    return out;
  }

  double startTime() const { return t_.front(); }
  double endTime() const { return t_.back(); }

 private:
  SplineSample<N> hold(size_t i) const { return {p_[i], Vec::Zero(), Vec::Zero()}; }

  std::vector<double> t_;
  std::vector<Vec> p_, v_, a_;
};

}  // namespace polygmap::sim
