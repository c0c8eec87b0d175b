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

struct HumanoidDimensions {
  double hip_spacing = 0.174;    ///< distance between the two hip joints, m (paper's robot)
  double hip_below_base = 0.08;  ///< hip joints below the base origin, m
  double thigh = 0.284;          ///< hip to knee, m
  double shank = 0.346;          ///< knee to ankle, m
  FootGeometry foot;             ///< sole rectangle and ankle height
  BodyEnvelope body;             ///< link shapes the camera sees (self-filter, simulator)

  /// Hip joint position in the base frame.
  Eigen::Vector3d hipInBase(Side s) const {
    return {0.0, (s == Side::Left ? 0.5 : -0.5) * hip_spacing, -hip_below_base};
  }
};

/// Binds the dimensions to config keys under `scope` (e.g. "robot").
void registerParams(const ParamRegistry::Scope& scope, HumanoidDimensions& p);

}  // namespace polygmap
