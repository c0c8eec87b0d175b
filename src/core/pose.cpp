#include "polygmap/core/pose.hpp"

#include <cmath>

namespace polygmap {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Eigen::Matrix3d so3Exp(const Eigen::Vector3d& omega) {
  const double theta2 = omega.squaredNorm();
  const double theta = std::sqrt(theta2);
  const Eigen::Matrix3d W = skew(omega);
  double a, b;  // R = I + a W + b W^2
  if (theta < 1e-5) {
    a = 1.0 - theta2 / 6.0 + theta2 * theta2 / 120.0;
    b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
  } else {
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

Eigen::Vector3d so3Log(const Eigen::Matrix3d& R) {
  const double cos_theta = std::clamp((R.trace() - 1.0) * 0.5, -1.0, 1.0);
  const double theta = std::acos(cos_theta);
  const Eigen::Vector3d vee(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  if (theta < 1e-5) {
    // sin(theta)/theta ~ 1 - theta^2/6: log = vee / (2 sinc)
    return 0.5 * (1.0 + theta * theta / 6.0) * vee;
  }
  if (M_PI - theta < 1e-3) {
    // Near pi the antisymmetric part vanishes; recover the axis from the symmetric part, which
    // is exactly (R + R^T)/2 = cos(theta) I + (1 - cos(theta)) n n^T for any angle.
    const Eigen::Matrix3d B = (0.5 * (R + R.transpose()) - cos_theta * Eigen::Matrix3d::Identity()) / (1.0 - cos_theta);
    int k;
    B.diagonal().maxCoeff(&k);
    Eigen::Vector3d n = B.col(k) / std::sqrt(std::max(B(k, k), 1e-300));
    n.normalize();
    // Resolve the sign with the small antisymmetric part when it is measurable.
    if (n.dot(vee) < 0) n = -n;
    return theta * n;
  }
  return theta / (2.0 * std::sin(theta)) * vee;
}

Pose Pose::fromXYZYaw(double x, double y, double z, double yaw) {
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(x, y, z));
}

Pose Pose::fromXYZRPY(double x, double y, double z, double roll, double pitch, double yaw) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return Pose(q, Eigen::Vector3d(x, y, z));
}

Eigen::Isometry3d Pose::isometry() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R();
  T.translation() = translation;
  return T;
}

Pose Pose::inverse() const {
  const Eigen::Quaterniond qi = rotation.conjugate();
  return Pose(qi, -(qi * translation));
}

Pose Pose::operator*(const Pose& o) const { return Pose(rotation * o.rotation, rotation * o.translation + translation); }

double Pose::yaw() const {
  const Eigen::Vector3d x = rotation * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

bool Pose::isFinite() const {
  return translation.allFinite() && rotation.coeffs().allFinite() && std::abs(rotation.norm() - 1.0) < 1e-6;
}

Pose interpolate(const Pose& a, const Pose& b, double s) {
  return Pose(a.rotation.slerp(s, b.rotation), (1.0 - s) * a.translation + s * b.translation);
}

double wrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0) a += 2.0 * M_PI;
  return a - M_PI;
}

}  // namespace polygmap
