#pragma once
/// @file Leg kinematics from a URDF (urdfdom parses it, orocos-kdl solves the chains), so a real
/// robot plugs in its own model and names its contact frames.

#include <memory>
#include <string>
#include <vector>

#include "polygmap/core/humanoid.hpp"
#include "polygmap/estimation/leg_kinematics.hpp"

namespace polygmap::estimation {

/// `LegKinematics` over the kinematic chains of a URDF: for each of the 8 contact frames the
/// chain from `base_frame` to it (fixed joints included) is solved with KDL (position: recursive
/// FK; velocity: the chain's geometric Jacobian times the joint rates). The URDF's leg joints are
/// mapped to `kLegJointNames` order by `joint_names`; any other movable joint on a chain is an
/// error (the estimator knows only leg joints). Frames: everything in `base_frame` coordinates.
class UrdfLegKinematics final : public LegKinematics {
 public:
  /// Parses `urdf_xml`. `contact_frames`: 8 link names in contact order; `joint_names`: the 12
  /// URDF joints in `kLegJointNames` order. Throws InputError naming the missing link/joint.
  UrdfLegKinematics(const std::string& urdf_xml, const std::string& base_frame,
                    const std::vector<std::string>& contact_frames, const std::vector<std::string>& joint_names);
  ~UrdfLegKinematics() override;
  UrdfLegKinematics(const UrdfLegKinematics&) = delete;
  UrdfLegKinematics& operator=(const UrdfLegKinematics&) = delete;

  /// See LegKinematics: each contact frame's origin and velocity in `base_frame`, m and m/s.
  void contacts(const LegJointVector& q, const LegJointVector& dq, ContactKinematics& out) const override;
  std::string name() const override { return "urdf"; }

  /// Pose of any link of the model in `base_frame` at joint angles q (for tests and tools).
  Pose linkInBase(const std::string& link, const LegJointVector& q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The URDF of the project's humanoid legs (the simulator's robot) for the given dimensions:
/// base_link, per leg hip yaw (z), hip roll (x), hip pitch (y) at the hip joint, knee (y) a thigh
/// below, ankle pitch (y) and roll (x) a shank below the knee, the sole frame `<l|r>_sole`
/// `sole_height` below the ankle, and the 4 corner contact frames (`l_toe_left`, `l_toe_right`,
/// `l_heel_left`, `l_heel_right`, same for `r_`). `urdf/humanoid.urdf` is this for the defaults.
std::string humanoidUrdf(const HumanoidDimensions& dims);

}  // namespace polygmap::estimation
