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
template <typename Rhs>
Rhs dampedSolve(const Eigen::Matrix<double, 6, 6>& J, const Rhs& B, double threshold) {
  const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix<double, 6, 1>& s = svd.singularValues();
  const double smin = s[5];
  if (smin >= threshold) return J.partialPivLu().solve(B);
  const double l2 = threshold * threshold - smin * smin;
  const Eigen::Matrix<double, 6, 1> gain = s.array() / (s.array().square() + l2);
  return svd.matrixV() * gain.asDiagonal() * svd.matrixU().transpose() * B;
}

}  // namespace polygmap::sim
