#pragma once
/// @file The humanoid's visible body in MuJoCo: one mocap body per link (pelvis + torso, thighs,
/// shanks, feet), posed from the base pose and the joint angles, so the depth camera sees the
/// robot's own legs and feet.

#include <string>
#include <vector>

#include "polygmap/core/humanoid.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"
#include "polygmap/core/sensor_data.hpp"

namespace polygmap::sim {

class MujocoWorld;

/// The robot's links as MuJoCo mocap bodies (all named `robot_*`, geoms `robot_*_geom`, never
/// `surface_*`; collisions off: contype = conaffinity = 0).
///
/// Links and their frames (world pose = ᵂT_base · the link's frame in the base, see `LegFrames`):
///  - `robot_pelvis`: the base frame. A pelvis box (0.16 × hip_spacing + 0.1 × 0.16 m) around the
///    base origin and a torso box above it (0.16 × 0.3 × 0.3 m, from 0.08 to 0.38 m above the
///    base; kept behind x = 0.08 so a torso camera at x >= 0.1 looking ahead/down is not blocked).
///  - `robot_{l,r}_thigh`: hip point, R_h; capsule of radius `body.thigh_radius` from the hip to the knee.
///  - `robot_{l,r}_shank`: knee point, R_h Ry(q3); capsule of radius `body.shank_radius` from the knee to the ankle.
///  - `robot_{l,r}_foot`: the sole frame; a box over the sole rectangle from 2 mm above the sole
///    (no z-fighting with the tread) up to `body.foot_top`.
class HumanoidBody {
 public:
  explicit HumanoidBody(const HumanoidDimensions& dims = HumanoidDimensions());

  /// MJCF `<body mocap="true">` elements, for `MjcfOptions::robot_bodies`.
  std::string mjcf() const;

  /// Body names, in the order of linkPoses().
  const std::vector<std::string>& linkNames() const { return names_; }

  /// World pose of every link from the base pose and the 12 joint angles (`kLegJointNames`).
  std::vector<Pose> linkPoses(const Pose& T_world_base, const LegJointVector& q) const;

  /// Sets every link's mocap pose in `world` (call world.forward() before rendering).
  void apply(MujocoWorld& world, const Pose& T_world_base, const LegJointVector& q) const;

 private:
  HumanoidDimensions dims_;
  HumanoidKinematics kin_;
  std::vector<std::string> names_;
};

}  // namespace polygmap::sim
