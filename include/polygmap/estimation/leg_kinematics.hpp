#pragma once
/// @file Leg kinematics for the state estimator: joint angles and rates -> the 8 foot contact
/// points (4 sole corners per foot) and their velocities, in the base frame.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/foot.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"
#include "polygmap/core/sensor_data.hpp"

namespace polygmap::estimation {

/// The 8 contact points of the filter state, relative to the base: position ᴮp_ci (m) and
/// velocity ᴮv_ci = J_i(q) q̇ (m/s), both in base_link coordinates. Index = contactIndex(side,
/// corner) (left foot first; toe-left, toe-right, heel-left, heel-right).
struct ContactKinematics {
  std::array<Eigen::Vector3d, kNumContacts> position;
  std::array<Eigen::Vector3d, kNumContacts> velocity;
};

/// Forward kinematics of both legs for the estimator: joint angles q and rates q̇ (12, in
/// `kLegJointNames` order) -> the contact points relative to base_link. Implementations must be
/// thread-compatible (const methods may run concurrently on different objects only).
class LegKinematics {
 public:
  virtual ~LegKinematics() = default;
  /// Contact positions and velocities in the base frame. Non-finite input gives non-finite
  /// output (the estimator validates samples before calling).
  virtual void contacts(const LegJointVector& q, const LegJointVector& dq, ContactKinematics& out) const = 0;
  /// A short name for logs ("analytic", "urdf").
  virtual std::string name() const = 0;
};

/// `LegKinematics` of the project's humanoid through the core's analytic chain
/// (`HumanoidKinematics`: positions from the closed-form FK, velocities from its contact
/// Jacobians). Corners are `FootGeometry::corners()` of the dimensions' foot.
class AnalyticLegKinematics final : public LegKinematics {
 public:
  /// The chain of `dims`.
  explicit AnalyticLegKinematics(const HumanoidDimensions& dims = HumanoidDimensions()) : fk_(dims) {}
  /// See LegKinematics (positions from the closed-form FK, velocities from the contact Jacobians).
  void contacts(const LegJointVector& q, const LegJointVector& dq, ContactKinematics& out) const override;
  std::string name() const override { return "analytic"; }
  /// The analytic chain it evaluates (base frame).
  const HumanoidKinematics& chain() const { return fk_; }

 private:
  HumanoidKinematics fk_;
};

/// Splits "a,b, c" into {"a", "b", "c"} (spaces trimmed, empty items dropped).
std::vector<std::string> splitNames(const std::string& comma_separated);

}  // namespace polygmap::estimation
