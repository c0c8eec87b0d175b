#pragma once
/// @file Analytic leg kinematics of the project's humanoid (forward, contact Jacobians, closed-form IK).
///
/// The chain, exactly (this is the reference the URDF/KDL version is compared against):
///
/// Frames: base_link B (x forward, y left, z up). Per leg, with s = +1 (left) or -1 (right),
/// A = `thigh`, L = `shank`, h = `foot.sole_height`, joint angles q = [q0 .. q5] in
/// `kLegJointNames` order (hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll):
///
///   hip point     o_h = (0, s * hip_spacing / 2, -hip_below_base)            (all three hip axes meet here)
///   hip rotation  R_h = Rz(q0) * Rx(q1) * Ry(q2)
///   knee point    o_k = o_h + R_h * (0, 0, -A)
///   shank rotation R_k = R_h * Ry(q3)
///   ankle point   o_a = o_k + R_k * (0, 0, -L)                               (both ankle axes meet here)
///   sole rotation R_s = R_k * Ry(q4) * Rx(q5)
///   sole origin   p_s = o_a + R_s * (0, 0, -h)
///
/// i.e. ᴮT_sole = T(o_h) Rz(q0) Rx(q1) Ry(q2) T(0,0,-A) Ry(q3) T(0,0,-L) Ry(q4) Rx(q5) T(0,0,-h),
/// where Rx, Ry, Rz are right-handed rotations about the current (moving) axes. All q = 0: leg
/// straight down, sole level, toes along base x. Positive knee q3 bends the knee (shank swings
/// back); negative hip pitch swings the leg forward. The sole frame is `FootGeometry`'s frame:
/// origin on the sole under the ankle, x to the toe; contact points are `FootGeometry::corners()`
/// in `Corner` order (toe-left, toe-right, heel-left, heel-right).
///
/// Joint axes in the base frame (for the Jacobian): hip yaw z_B; hip roll Rz(q0) x; hip pitch,
/// knee and ankle pitch all R_h y (parallel); ankle roll R_s x. No joint limits are modelled.

#include <array>

#include <Eigen/Core>

#include "polygmap/core/foot.hpp"
#include "polygmap/core/humanoid.hpp"
#include "polygmap/core/pose.hpp"

namespace polygmap {

/// The 6 joint angles (rad) or rates (rad/s) of one leg, in `kLegJointNames` order.
using LegAngles = Eigen::Matrix<double, 6, 1>;

/// The link frames of one leg in the base frame: thigh (origin at the hip point, rotation R_h),
/// shank (knee point, R_h Ry(q3)), ankle (ankle point, R_s) and sole (sole origin, R_s). Each
/// link extends from its origin along its own -z (thigh: `thigh` long, shank: `shank` long).
struct LegFrames {
  Pose thigh, shank, ankle, sole;
};

/// Analytic kinematics of one humanoid leg chain (see the file comment for the exact chain).
/// Pure math on `HumanoidDimensions`; every result is in the base frame (base_link).
class HumanoidKinematics {
 public:
  /// The chain of `dims` (copied).
  explicit HumanoidKinematics(const HumanoidDimensions& dims = HumanoidDimensions()) : dims_(dims) {}

  /// The dimensions the chain uses.
  const HumanoidDimensions& dimensions() const { return dims_; }

  /// ᴮT_sole: the sole frame of leg `side` in the base frame.
  Pose soleInBase(Side side, const LegAngles& q) const;

  /// Every link frame of leg `side` in the base frame (for drawing the robot).
  LegFrames legFrames(Side side, const LegAngles& q) const;

  /// The 4 contact points (sole corners, `Corner` order) of leg `side` in the base frame.
  std::array<Eigen::Vector3d, 4> contactsInBase(Side side, const LegAngles& q) const;

  /// All 8 contact points in the base frame, index `contactIndex(side, corner)`; `q` is the
  /// 12-vector of both legs (left first).
  std::array<Eigen::Vector3d, kNumContacts> contactsInBase(const Eigen::Matrix<double, 12, 1>& q) const;

  /// Jacobian of a contact point's position in the base frame w.r.t. the leg's 6 joints:
  /// ᴮv_contact = J q̇ (base held fixed).
  Eigen::Matrix<double, 3, 6> contactJacobian(Side side, Corner corner, const LegAngles& q) const;

  /// Jacobian of the sole frame: [ᴮv_sole_origin; ᴮω_sole] = J q̇ (rows 0-2 linear, 3-5 angular,
  /// both in the base frame).
  Eigen::Matrix<double, 6, 6> soleJacobian(Side side, const LegAngles& q) const;

  /// Closed-form inverse kinematics: the joint angles that put leg `side`'s sole at ᴮT_sole.
  /// Picks the branch with the knee bent forward (q3 >= 0), |hip roll| < 90° and the hip above the
  /// ankle along the sole's z (ankle pitch/roll within ±90° for an upright sole). Returns false,
  /// leaving `q` untouched, when the pose is not finite, the ankle is farther from the hip than
  /// thigh + shank (or closer than |thigh - shank|), or the hip is at the singular roll of ±90°.
  bool inverse(Side side, const Pose& T_base_sole, LegAngles& q) const;

 private:
  HumanoidDimensions dims_;
};

}  // namespace polygmap
