#pragma once
/// @file Dimensions of the project's humanoid model (KUAVO-class, the paper's robot).
///
/// Base frame (`base_link`): at the pelvis centre, x forward, y left, z up. Each hip joint sits at
/// (0, +-hip_spacing/2, -hip_below_base) in the base frame; thigh and shank lengths are the
/// hip-to-knee and knee-to-ankle distances; the sole is `foot.sole_height` below the ankle.

#include "polygmap/core/foot.hpp"
#include "polygmap/core/param_registry.hpp"

namespace polygmap {

/// The envelope of the robot's legs as the depth camera sees them (the self-filter removes what
/// lies inside it): a capsule per thigh (hip to knee) and shank (knee to ankle), a box over each
/// sole rectangle from the sole up to `foot_top`. The simulator draws exactly these shapes.
struct BodyEnvelope {
  double thigh_radius = 0.055;  ///< thigh capsule radius, m
  double shank_radius = 0.045;  ///< shank capsule radius, m
  double foot_top = 0.05;       ///< the foot's top above the sole, m
};

/// The upper body as the physics robot carries it: rigid links on the pelvis (no joints). Heights
/// are above the base origin, m. With the default legs (base 0.72 m above the soles) the head's
/// top is 1.66 m above the ground, KUAVO's height.
struct UpperBodyShape {
  double torso_top = 0.60;       ///< the torso box spans z = 0.08 .. torso_top, m
  double torso_depth = 0.16;     ///< along x (its front at x = depth / 2, behind the camera), m
  double torso_width = 0.30;     ///< along y, m
  double head_radius = 0.11;     ///< head sphere, its centre neck + radius above torso_top, m
  double neck = 0.12;            ///< gap between the torso top and the head sphere, m
  double shoulder_width = 0.42;  ///< distance between the shoulder joints, m
  double arm_length = 0.55;      ///< shoulder to hand (arms hang straight down), m
  double arm_radius = 0.04;      ///< arm capsule radius, m
};

/// Link masses, kg. The defaults total 44.5 kg (KUAVO 4Pro: about 45 kg); the URDF and the
/// MuJoCo model take their inertials from humanoidLinks(), so both carry these.
struct LinkMasses {
  double pelvis = 7.0;          ///< pelvis box (the base link)
  double torso = 12.0;          ///< torso box, rigid on the pelvis
  double head = 2.5;            ///< head sphere, rigid on the torso
  double arm = 2.5;             ///< each arm, rigid on the torso
  double hip_yaw_link = 0.8;    ///< each hip yaw motor link
  double hip_roll_link = 1.2;   ///< each hip roll motor link
  double thigh = 3.5;           ///< each thigh (hip pitch to knee)
  double shank = 2.2;           ///< each shank (knee to ankle)
  double ankle_link = 0.3;      ///< each ankle pitch link (between the ankle axes)
  double foot = 1.0;            ///< each foot
};

/// Range, torque and speed of one leg joint. Ranges are the left leg's (rad); the right leg's
/// hip yaw and the roll joints are mirrored (lower, upper) -> (-upper, -lower).
struct JointLimit {
  double lower = -1.0;        ///< rad
  double upper = 1.0;         ///< rad
  double max_torque = 150.0;  ///< N m
  double max_velocity = 15.0; ///< rad/s
};

/// The limits of the 6 joints of a leg, in `kLegJointNames` order.
struct LegJointLimits {
  JointLimit hip_yaw{-0.8, 0.8, 150.0, 15.0};
  JointLimit hip_roll{-0.3, 0.6, 150.0, 15.0};   ///< left leg: + moves the foot outward
  JointLimit hip_pitch{-2.0, 1.0, 150.0, 15.0};  ///< - swings the leg forward
  JointLimit knee{0.0, 2.6, 150.0, 15.0};        ///< + bends the knee
  JointLimit ankle_pitch{-1.2, 1.0, 80.0, 15.0};
  JointLimit ankle_roll{-0.5, 0.5, 80.0, 15.0};

  /// Joint `i` of a leg (0 = hip yaw ... 5 = ankle roll).
  const JointLimit& operator[](int i) const;
  /// The limit of joint `i` of leg `side` with the right leg's mirroring applied.
  JointLimit forLeg(Side side, int i) const;
};

/// The humanoid (config section "robot"): the leg chain of the paper's robot (hip spacing,
/// thigh, shank; base frame and joint layout as in the file comment), the foot, and what the
/// self-filter, the URDF and the physics robot need (body envelope, upper body, link masses,
/// joint limits). Lengths in m.
struct HumanoidDimensions {
  double hip_spacing = 0.174;    ///< distance between the two hip joints, m (paper's robot)
  double hip_below_base = 0.08;  ///< hip joints below the base origin, m
  double thigh = 0.284;          ///< hip to knee, m
  double shank = 0.346;          ///< knee to ankle, m
  FootGeometry foot;             ///< sole rectangle and ankle height
  BodyEnvelope body;             ///< link shapes the camera sees (self-filter, simulator)
  UpperBodyShape upper;          ///< torso, head and arms (the physics robot)
  LinkMasses mass;               ///< link masses (URDF inertials, the physics robot)
  LegJointLimits joints;         ///< joint ranges, torques and speeds (URDF, the physics robot)

  /// Hip joint position in the base frame.
  Eigen::Vector3d hipInBase(Side s) const {
    return {0.0, (s == Side::Left ? 0.5 : -0.5) * hip_spacing, -hip_below_base};
  }
};

/// Binds the dimensions to config keys under `scope` (e.g. "robot").
void registerParams(const ParamRegistry::Scope& scope, HumanoidDimensions& p);

}  // namespace polygmap
