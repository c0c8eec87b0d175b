#pragma once
/// @file The walking controller's inverse of a leg Jacobian, damped near its singularities.

#include <Eigen/Dense>
#include <Eigen/SVD>

namespace polygmap::sim {

/// J⁻¹ B for a 6×6 Jacobian J (a leg's: its six joints' rates to its sole's twist): exact while
/// J's smallest singular value σ_min is at least `threshold`, else damped least squares, Σ σᵢ/(σᵢ² + λ²) vᵢ uᵢᵀ B with λ² = threshold² −
/// σ_min² (Nakamura & Hanafusa 1986, with the damping scheduled on σ_min): the motion along the
/// singular direction (a straight knee's leg axis) is given up smoothly instead of being asked
/// for with unbounded joint accelerations.
class DampedLegInverse {
 public:
  DampedLegInverse(const Eigen::Matrix<double, 6, 6>& J, double threshold)
      : svd_(J, Eigen::ComputeFullU | Eigen::ComputeFullV), exact_(svd_.singularValues()[5] >= threshold) {
    if (exact_) {
      lu_.compute(J);
    } else {
      const Eigen::Matrix<double, 6, 1>& s = svd_.singularValues();
      gain_ = s.array() / (s.array().square() + (threshold * threshold - s[5] * s[5]));
    }
  }
  /// J⁻¹ B (damped as above); one decomposition of J serves every right-hand side.
  template <typename Rhs>
  Rhs solve(const Rhs& B) const {
    if (exact_) return lu_.solve(B);
    return svd_.matrixV() * gain_.asDiagonal() * svd_.matrixU().transpose() * B;
  }

 private:
  Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd_;
  bool exact_;
  Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu_;
  Eigen::Matrix<double, 6, 1> gain_ = Eigen::Matrix<double, 6, 1>::Zero();
};

/// DampedLegInverse(J, threshold).solve(B), for a single right-hand side.
template <typename Rhs>
Rhs dampedSolve(const Eigen::Matrix<double, 6, 6>& J, const Rhs& B, double threshold) {
  return DampedLegInverse(J, threshold).solve(B);
}

}  // namespace polygmap::sim
