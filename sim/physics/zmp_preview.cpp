#include "sim/physics/zmp_preview.hpp"

#include <cmath>

#include <Eigen/Dense>

#include "polygmap/core/error.hpp"

namespace polygmap::sim {

ZmpPreview::ZmpPreview(double dt, double z_c, double preview_time, double q, double r, double gravity)
    : dt_(dt), z_c_(z_c), g_(gravity) {
  if (!(dt > 0) || !(z_c > 0) || !(preview_time >= dt) || !(q > 0) || !(r > 0) || !(gravity > 0)) {
    throw InputError("ZMP preview: need dt > 0, z_c > 0, preview_time >= dt, positive weights and gravity");
  }
  const double T = dt;
  A_ << 1, T, T * T / 2, 0, 1, T, 0, 0, 1;
  B_ << T * T * T / 6, T * T / 2, T;
  C_ << 1, 0, -z_c / gravity;
  // Augmented system (Katayama): X = [Σe; x], Ã = [1 CA; 0 A], B̃ = [CB; B], Q̃ = diag(q, 0, 0, 0).
  Eigen::Matrix4d At = Eigen::Matrix4d::Zero();
  At(0, 0) = 1.0;
  At.block<1, 3>(0, 1) = C_ * A_;
  At.block<3, 3>(1, 1) = A_;
  Eigen::Vector4d Bt;
  Bt << C_ * B_, B_;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Q(0, 0) = q;
  // Riccati iteration P ← Q + ÃᵀPÃ − ÃᵀPB̃ (R + B̃ᵀPB̃)⁻¹ B̃ᵀPÃ to its fixed point.
  Eigen::Matrix4d P = Q;
  bool converged = false;
  for (int it = 0; it < 200000; ++it) {
    const double s = r + Bt.dot(P * Bt);
    const Eigen::RowVector4d K = (Bt.transpose() * P * At) / s;
    const Eigen::Matrix4d Pn = Q + At.transpose() * P * At - At.transpose() * P * Bt * K;
    const double change = (Pn - P).cwiseAbs().maxCoeff();
    P = Pn;
    if (change <= 1e-11 * std::max(1.0, P.cwiseAbs().maxCoeff())) {
      converged = true;
      break;
    }
  }
  if (!converged || !P.allFinite()) throw InputError("ZMP preview: the Riccati iteration did not converge");
  const double s = r + Bt.dot(P * Bt);
  const Eigen::RowVector4d K = (Bt.transpose() * P * At) / s;
  gi_ = K(0);
  gx_ = K.tail<3>();
  // Preview gains: G_p(1) = −G_i, G_p(j) = (R + B̃ᵀPB̃)⁻¹ B̃ᵀ X(j−1), X(j) = A_cᵀ X(j−1),
  // X(1) = −A_cᵀ P Ĩ with A_c = Ã − B̃K and Ĩ = [1 0 0 0]ᵀ.
  const Eigen::Matrix4d Ac = At - Bt * K;
  Eigen::Vector4d X = -Ac.transpose() * P * Eigen::Vector4d::UnitX();
  const int n = std::max(1, static_cast<int>(std::lround(preview_time / dt)));
  gp_.resize(static_cast<size_t>(n));
  gp_[0] = -gi_;
  for (int j = 1; j < n; ++j) {
    gp_[static_cast<size_t>(j)] = Bt.dot(X) / s;
    X = Ac.transpose() * X;
  }
}

void ZmpPreview::step(PreviewAxis& a, const double* p_ref, int n) const {
  if (n < 1) throw InputError("ZMP preview: step needs at least the current reference");
  auto ref = [&](int j) { return p_ref[std::min(j, n - 1)]; };
  a.error_sum += C_ * a.x - ref(0);
  double u = -gi_ * a.error_sum - gx_ * a.x;
  for (size_t j = 0; j < gp_.size(); ++j) u -= gp_[j] * ref(static_cast<int>(j) + 1);
  a.x = A_ * a.x + B_ * u;
}

}  // namespace polygmap::sim
