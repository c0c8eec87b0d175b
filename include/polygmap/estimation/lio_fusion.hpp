#pragma once
/// @file The paper's LIO complementary fusion on SE(3) ("Odometry Fusion").

#include "polygmap/core/pose.hpp"

namespace polygmap::estimation {

/// ᵂT_base⁽ᴸ⁾ = ᵂT_lidar (ᴮT_lidar)⁻¹: the base pose implied by a LIO pose of the LiDAR and the
/// LiDAR's mount (extrinsic) in base_link.
inline Pose lidarToBase(const Pose& T_world_lidar, const Pose& T_base_lidar) {
  return T_world_lidar * T_base_lidar.inverse();
}

/// α = τ / (τ + Δt): the complementary coefficient of a first-order filter with time constant
/// τ sampled every Δt (both s, > 0).
inline double complementaryAlpha(double tau, double dt) { return tau / (tau + dt); }

/// The blend of the filter's base pose and the LIO's:
///   p = α p_kf + (1 − α) p_L,   R = R_kf exp((1 − α) log(R_kfᵀ R_L)).
/// α = 1 keeps the filter, α = 0 takes the LIO.
inline Pose complementaryBlend(const Pose& T_kf, const Pose& T_lio, double alpha) {
  const Eigen::Matrix3d Rk = T_kf.R();
  const Eigen::Vector3d dtheta = so3Log(Rk.transpose() * T_lio.R());
  return Pose(Eigen::Matrix3d(Rk * so3Exp((1.0 - alpha) * dtheta)),
              Eigen::Vector3d(alpha * T_kf.translation + (1.0 - alpha) * T_lio.translation));
}

}  // namespace polygmap::estimation
