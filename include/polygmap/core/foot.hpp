#pragma once
/// @file Feet, their contact points and footsteps.

#include <array>
#include <string>

#include <Eigen/Core>

#include "polygmap/core/time.hpp"

namespace polygmap {

/// Which foot. The integer values are the KUAVO controller's footIndex (0 = left, 1 = right).
enum class Side : int { Left = 0, Right = 1 };

/// "left" or "right".
inline const char* toString(Side s) { return s == Side::Left ? "left" : "right"; }
/// The other foot.
inline Side other(Side s) { return s == Side::Left ? Side::Right : Side::Left; }

/// The rectangular sole of the robot's foot, in the sole frame: origin on the sole under the
/// ankle, x forward (toe), y left, z up. The paper's KUAVO foot is 0.26 x 0.096 m.
struct FootGeometry {
  double length = 0.26;        ///< sole length along x, m
  double width = 0.096;        ///< sole width along y, m
  double ankle_to_toe = 0.15;  ///< x of the toe edge from the point under the ankle, m
  double sole_height = 0.06;   ///< ankle joint height above the sole, m

  /// Distance along x from the point under the ankle back to the heel edge, m.
  double ankleToHeel() const { return length - ankle_to_toe; }
  /// The 4 contact points (sole corners) in the sole frame, in `ContactPoint` order.
  std::array<Eigen::Vector3d, 4> corners() const {
    const double h = ankleToHeel();
    const double w = 0.5 * width;
    return {Eigen::Vector3d(ankle_to_toe, w, 0), Eigen::Vector3d(ankle_to_toe, -w, 0), Eigen::Vector3d(-h, w, 0),
            Eigen::Vector3d(-h, -w, 0)};
  }
};

/// The 8 contact points of the paper's state (4 per foot). Index = 4 * side + corner, corners
/// ordered toe-left, toe-right, heel-left, heel-right.
enum class Corner : int { ToeLeft = 0, ToeRight = 1, HeelLeft = 2, HeelRight = 3 };
constexpr int kNumContacts = 8;
/// Index 0..7 of a contact point in the estimator's state and measurement.
constexpr int contactIndex(Side s, Corner c) { return 4 * static_cast<int>(s) + static_cast<int>(c); }

/// One planned or executed footstep: where the sole frame's origin lands, in the world frame.
struct Footstep {
  Side side = Side::Left;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< sole origin (under the ankle), world, m
  double yaw = 0.0;                                    ///< sole heading about world z, rad
  Timestamp t_liftoff = 0.0;                           ///< swing start, s
  Timestamp t_touchdown = 0.0;                         ///< swing end (landing), s
  int tread_id = -1;                                   ///< surface it is meant to land on (-1: unknown)
};

}  // namespace polygmap
