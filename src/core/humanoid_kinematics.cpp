#include "polygmap/core/humanoid_kinematics.hpp"

#include <cmath>

namespace polygmap {
namespace {

Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

/// Every intermediate frame of the chain, in the base frame.
struct Chain {
  Eigen::Vector3d o_hip, o_knee, o_ankle, p_sole;
  Eigen::Matrix3d R_yaw, R_hip, R_sole;
};

Chain chain(const HumanoidDimensions& d, Side side, const LegAngles& q) {
  Chain c;
  c.o_hip = d.hipInBase(side);
  c.R_yaw = Rz(q[0]);
  c.R_hip = c.R_yaw * Rx(q[1]) * Ry(q[2]);
  c.o_knee = c.o_hip + c.R_hip * Eigen::Vector3d(0, 0, -d.thigh);
  const Eigen::Matrix3d R_knee = c.R_hip * Ry(q[3]);
  c.o_ankle = c.o_knee + R_knee * Eigen::Vector3d(0, 0, -d.shank);
  c.R_sole = R_knee * Ry(q[4]) * Rx(q[5]);
  c.p_sole = c.o_ankle + c.R_sole * Eigen::Vector3d(0, 0, -d.foot.sole_height);
  return c;
}

/// Joint axes (unit, base frame) and the point each passes through, joint order q0..q5.
void axes(const Chain& c, std::array<Eigen::Vector3d, 6>& axis, std::array<Eigen::Vector3d, 6>& origin) {
  axis[0] = Eigen::Vector3d::UnitZ();
  axis[1] = c.R_yaw.col(0);
  axis[2] = axis[3] = axis[4] = c.R_hip.col(1);  // the three pitch axes are parallel
  axis[5] = c.R_sole.col(0);
  origin[0] = origin[1] = origin[2] = c.o_hip;
  origin[3] = c.o_knee;
  origin[4] = origin[5] = c.o_ankle;
}

Eigen::Matrix<double, 3, 6> pointJacobian(const Chain& c, const Eigen::Vector3d& p) {
  std::array<Eigen::Vector3d, 6> a, o;
  axes(c, a, o);
  Eigen::Matrix<double, 3, 6> J;
  for (int i = 0; i < 6; ++i) J.col(i) = a[i].cross(p - o[i]);
  return J;
}

LegAngles legOf(const Eigen::Matrix<double, 12, 1>& q, Side s) { return q.segment<6>(6 * static_cast<int>(s)); }

}  // namespace

Pose HumanoidKinematics::soleInBase(Side side, const LegAngles& q) const {
  const Chain c = chain(dims_, side, q);
  return Pose(c.R_sole, c.p_sole);
}

LegFrames HumanoidKinematics::legFrames(Side side, const LegAngles& q) const {
  const Chain c = chain(dims_, side, q);
  LegFrames f;
  f.thigh = Pose(c.R_hip, c.o_hip);
  f.shank = Pose(Eigen::Matrix3d(c.R_hip * Ry(q[3])), c.o_knee);
  f.ankle = Pose(c.R_sole, c.o_ankle);
  f.sole = Pose(c.R_sole, c.p_sole);
  return f;
}

std::array<Eigen::Vector3d, 4> HumanoidKinematics::contactsInBase(Side side, const LegAngles& q) const {
  const Chain c = chain(dims_, side, q);
  const auto corners = dims_.foot.corners();
  std::array<Eigen::Vector3d, 4> out;
  for (int i = 0; i < 4; ++i) out[i] = c.p_sole + c.R_sole * corners[i];
  return out;
}

std::array<Eigen::Vector3d, kNumContacts> HumanoidKinematics::contactsInBase(const Eigen::Matrix<double, 12, 1>& q) const {
  std::array<Eigen::Vector3d, kNumContacts> out;
  for (Side s : {Side::Left, Side::Right}) {
    const auto p = contactsInBase(s, legOf(q, s));
    for (int i = 0; i < 4; ++i) out[contactIndex(s, static_cast<Corner>(i))] = p[i];
  }
  return out;
}

Eigen::Matrix<double, 3, 6> HumanoidKinematics::contactJacobian(Side side, Corner corner, const LegAngles& q) const {
  const Chain c = chain(dims_, side, q);
  const Eigen::Vector3d p = c.p_sole + c.R_sole * dims_.foot.corners()[static_cast<int>(corner)];
  return pointJacobian(c, p);
}

Eigen::Matrix<double, 6, 6> HumanoidKinematics::soleJacobian(Side side, const LegAngles& q) const {
  const Chain c = chain(dims_, side, q);
  std::array<Eigen::Vector3d, 6> a, o;
  axes(c, a, o);
  Eigen::Matrix<double, 6, 6> J;
  J.topRows<3>() = pointJacobian(c, c.p_sole);
  for (int i = 0; i < 6; ++i) J.block<3, 1>(3, i) = a[i];
  return J;
}

bool HumanoidKinematics::inverse(Side side, const Pose& T_base_sole, LegAngles& q_out) const {
  if (!T_base_sole.isFinite()) return false;
  const double A = dims_.thigh, L = dims_.shank;
  const Eigen::Matrix3d Rs = T_base_sole.R();
  const Eigen::Vector3d o_ankle = T_base_sole.translation + Rs * Eigen::Vector3d(0, 0, dims_.foot.sole_height);
  // The hip seen from the ankle in the sole frame: r = Rx(-q5) Ry(-q4) [(-A sin q3, 0, A cos q3 + L)].
  const Eigen::Vector3d r = Rs.transpose() * (dims_.hipInBase(side) - o_ankle);
  const double C2 = r.squaredNorm();
  // Law of cosines: |r|^2 = A^2 + L^2 + 2 A L cos q3.
  double cos_knee = (C2 - A * A - L * L) / (2.0 * A * L);
  constexpr double kReachTol = 1e-12;  // admits the fully stretched / fully folded leg up to rounding
  if (!(std::abs(cos_knee) <= 1.0 + kReachTol)) return false;
  cos_knee = std::clamp(cos_knee, -1.0, 1.0);
  LegAngles q;
  q[3] = std::acos(cos_knee);
  // Ankle roll: r_y = w_z sin q5, r_z = w_z cos q5 with w_z = |(r_y, r_z)| >= 0.
  q[5] = std::atan2(r.y(), r.z());
  const double wz = std::hypot(r.y(), r.z());
  // Ankle pitch: the knee-plane vector v = (-A sin q3, 0, A cos q3 + L) rotated by -q4 gives (r_x, 0, w_z).
  const double beta = std::atan2(-A * std::sin(q[3]), A * std::cos(q[3]) + L);
  q[4] = beta - std::atan2(r.x(), wz);
  // Hip: R_h = Rz(q0) Rx(q1) Ry(q2) = R_s Rx(-q5) Ry(-(q3 + q4)); Z-X-Y Euler angles.
  const Eigen::Matrix3d Rh = Rs * Rx(-q[5]) * Ry(-(q[3] + q[4]));
  const double cos_roll = std::hypot(Rh(0, 1), Rh(1, 1));
  if (cos_roll < 1e-9) return false;  // hip roll at ±90°: yaw and pitch not separable
  q[1] = std::atan2(Rh(2, 1), cos_roll);
  q[0] = std::atan2(-Rh(0, 1), Rh(1, 1));
  q[2] = std::atan2(-Rh(2, 0), Rh(2, 2));
  if (!q.allFinite()) return false;
  q_out = q;
  return true;
}

}  // namespace polygmap
