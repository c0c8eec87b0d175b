#pragma once
/// @file ZMP preview control (Kajita et al., "Biped walking pattern generation by using preview
/// control of zero-moment point", ICRA 2003): the centre-of-mass trajectory of a linear inverted
/// pendulum (cart-table model) whose ZMP follows a reference known `preview_time` ahead.
///
/// Per horizontal axis, state x = [c, ċ, c̈] (CoM position, velocity, acceleration), input the
/// jerk u, period T:
///   x(k+1) = A x(k) + B u(k),  A = [1 T T²/2; 0 1 T; 0 0 1],  B = [T³/6; T²/2; T]
///   p(k)   = C x(k),           C = [1 0 −z_c/g]                   (the cart-table ZMP)
/// The controller (Kajita's eq. 11-13, from Katayama's optimal preview servo) is
///   u(k) = −G_i Σ_{j≤k} (p(j) − p_ref(j)) − G_x x(k) − Σ_{j=1}^{N} G_p(j) p_ref(k+j),
/// its gains from the discrete algebraic Riccati equation of the system augmented with the
/// ZMP error's sum, with weights Q_e on the error and R on the jerk.

#include <vector>

#include <Eigen/Core>

namespace polygmap::sim {

/// One axis of the cart-table model and its preview servo's integral state.
struct PreviewAxis {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  ///< [c, ċ, c̈]: m, m/s, m/s²
  double error_sum = 0.0;                       ///< Σ (p − p_ref), m
};

/// The preview controller's gains for a CoM height z_c, and its update.
class ZmpPreview {
 public:
  /// `dt`: control period T (s); `z_c`: CoM height above the ZMP plane (m); `preview_time`: how
  /// far ahead the reference is known (s; N = round(preview_time / dt) samples); `q`, `r`: Q_e and R.
  /// @throws InputError for non-positive dt, z_c, preview_time or weights, or when the Riccati
  /// iteration does not converge.
  ZmpPreview(double dt, double z_c, double preview_time, double q, double r, double gravity = 9.81);

  double dt() const { return dt_; }
  double comHeight() const { return z_c_; }
  /// N: the number of future reference samples step() reads.
  int previewSamples() const { return static_cast<int>(gp_.size()); }

  /// The cart-table ZMP of a state: c − z_c/g c̈.
  double zmp(const PreviewAxis& a) const { return a.x[0] - z_c_ / g_ * a.x[2]; }

  /// One period: `p_ref` holds the reference at k, k+1, ..., k+N (N + 1 values; the last is
  /// repeated when fewer are given, at least 1). Advances `a` to k+1.
  void step(PreviewAxis& a, const double* p_ref, int n) const;

  double integralGain() const { return gi_; }                 ///< G_i
  const Eigen::RowVector3d& stateGain() const { return gx_; } ///< G_x
  const std::vector<double>& previewGains() const { return gp_; }  ///< G_p(1..N)

 private:
  double dt_, z_c_, g_;
  Eigen::Matrix3d A_;
  Eigen::Vector3d B_;
  Eigen::RowVector3d C_;
  double gi_ = 0.0;
  Eigen::RowVector3d gx_;
  std::vector<double> gp_;
};

}  // namespace polygmap::sim
