#pragma once
/// @file Rigid transforms (SE(3)) and the SO(3) exponential and logarithm maps.
///
/// Convention: a `Pose` named `T_a_b` (read "pose of frame b in frame a") maps points expressed in
/// frame b into frame a: p_a = T_a_b * p_b. Frames follow ROS REP-103/105: `world` (= odom,
/// z up), `base_link` (x forward, y left, z up), camera optical frame (x right, y down,
/// z forward). Units are metres and radians.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace polygmap {

/// SO(3) exponential: rotation vector (axis * angle, rad) -> rotation matrix (Rodrigues).
/// Accurate near 0 (Taylor series) and for any angle.
Eigen::Matrix3d so3Exp(const Eigen::Vector3d& omega);

/// SO(3) logarithm: rotation matrix -> rotation vector with angle in [0, pi].
/// Accurate near 0 and near pi (where the axis is recovered from the symmetric part).
Eigen::Vector3d so3Log(const Eigen::Matrix3d& R);

/// Skew-symmetric matrix [v]x with [v]x w = v x w.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

/// A rigid transform in SE(3): rotation (unit quaternion) and translation (m).
struct Pose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Pose() = default;
  /// From a rotation (normalised) and a translation (m).
  Pose(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) : rotation(q.normalized()), translation(t) {}
  Pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) : rotation(Eigen::Quaterniond(R).normalized()), translation(t) {}

  /// The identity transform.
  static Pose identity() { return Pose(); }
  /// Rotation about world z by `yaw` (rad), then translation.
  static Pose fromXYZYaw(double x, double y, double z, double yaw);
  /// Intrinsic Z-Y-X (yaw, pitch, roll) Euler angles in radians.
  static Pose fromXYZRPY(double x, double y, double z, double roll, double pitch, double yaw);

  /// The rotation as a matrix; the whole transform as an Eigen isometry.
  Eigen::Matrix3d R() const { return rotation.toRotationMatrix(); }
  Eigen::Isometry3d isometry() const;

  /// T_a_b.inverse() = T_b_a; T_a_b * T_b_c = T_a_c; T_a_b * p_b = p_a (a point, m).
  Pose inverse() const;
  Pose operator*(const Pose& other) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return rotation * p + translation; }

  /// Heading: yaw of the body x axis projected on the world xy plane (rad, in [-pi, pi]).
  double yaw() const;
  /// The same position with roll and pitch removed: a rotation by yaw() about world z.
  Pose yawOnly() const { return fromXYZYaw(translation.x(), translation.y(), translation.z(), yaw()); }

  /// True when every component is finite and the quaternion has unit norm (within 1e-6).
  bool isFinite() const;
};

/// Interpolates between two poses: linear in translation, slerp in rotation; s in [0, 1].
Pose interpolate(const Pose& a, const Pose& b, double s);

/// Wraps an angle to [-pi, pi].
double wrapAngle(double a);

}  // namespace polygmap
