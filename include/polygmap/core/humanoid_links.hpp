#pragma once
/// @file The humanoid's rigid links with their mass properties: the one source of the inertials
/// that the URDF (estimation::humanoidUrdf) and the MuJoCo physics robot (sim/physics) carry.
///
/// Link frames (all as in `HumanoidKinematics`' chain, joint angles zero = legs straight down):
///  - `pelvis`, `torso`, `head`, `l_arm`, `r_arm`: base_link (the upper body is rigid on it);
///  - `<s>_hip_yaw_link`, `<s>_hip_roll_link`, `<s>_thigh`: at the hip point, axes after the
///    joint that moves them (thigh: R_h);
///  - `<s>_shank`: at the knee point; `<s>_ankle_link`: at the ankle point after ankle pitch;
///  - `<s>_foot`: at the ankle point, sole axes (the sole origin is sole_height below it).
/// Each link is a solid of uniform density shaped as what the simulator draws: boxes for the
/// pelvis, torso and feet (the foot: the sole rectangle up to body.foot_top), a sphere for the
/// head and the small motor links, cylinders for thighs, shanks and arms.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/humanoid.hpp"

namespace polygmap {

/// Mass properties of one link in its own frame.
struct LinkInertial {
  std::string name;
  double mass = 0.0;                                    ///< kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();        ///< centre of mass in the link frame, m
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();    ///< principal moments about the CoM along the link axes, kg m^2
};

/// Every link: pelvis, torso, head, l_arm, r_arm, then per leg (left first) hip_yaw_link,
/// hip_roll_link, thigh, shank, ankle_link, foot.
std::vector<LinkInertial> humanoidLinks(const HumanoidDimensions& dims);

/// The whole robot's mass, kg.
double humanoidMass(const HumanoidDimensions& dims);

/// Principal moments of uniform solids about their centres (axes along the shape's), kg m^2.
Eigen::Vector3d boxInertia(double mass, const Eigen::Vector3d& size);
Eigen::Vector3d cylinderInertia(double mass, double radius, double length);  ///< axis along z
Eigen::Vector3d sphereInertia(double mass, double radius);

}  // namespace polygmap
