#pragma once
/// @file Dimensions of the project's humanoid model (KUAVO-class, the paper's robot).
///
/// Base frame (`base_link`): at the pelvis centre, x forward, y left, z up. Each hip joint sits at
/// (0, +-hip_spacing/2, -hip_below_base) in the base frame; thigh and shank lengths are the
/// hip-to-knee and knee-to-ankle distances; the sole is `foot.sole_height` below the ankle.

#include "polygmap/core/foot.hpp"
#include "polygmap/core/param_registry.hpp"

namespace polygmap {

struct HumanoidDimensions {
  double hip_spacing = 0.174;    ///< distance between the two hip joints, m (paper's robot)
  double hip_below_base = 0.08;  ///< hip joints below the base origin, m
  double thigh = 0.284;          ///< hip to knee, m
  double shank = 0.346;          ///< knee to ankle, m
  FootGeometry foot;             ///< sole rectangle and ankle height

  /// Hip joint position in the base frame.
  Eigen::Vector3d hipInBase(Side s) const {
    return {0.0, (s == Side::Left ? 0.5 : -0.5) * hip_spacing, -hip_below_base};
  }
};

/// Binds the dimensions to config keys under `scope` (e.g. "robot").
void registerParams(const ParamRegistry::Scope& scope, HumanoidDimensions& p);

}  // namespace polygmap
