#pragma once
/// @file The scripted walk: a footstep plan on the ground-truth surfaces of a scene and the
/// continuous base, sole and joint trajectories that drive the kinematic (mocap) humanoid.

#include <array>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/foot.hpp"
#include "polygmap/core/humanoid.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/core/sensor_data.hpp"
#include "polygmap/core/surface.hpp"
#include "sim/quintic_spline.hpp"
#include "sim/scene.hpp"
#include "sim/sim_params.hpp"

namespace polygmap::sim {

/// The ground-truth state of the kinematic robot at one instant. World frame = the scene's
/// frame (z up); base = base_link (also the IMU frame).
struct RobotState {
  Timestamp t = 0.0;
  Pose T_world_base;
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();      ///< base origin velocity, world, m/s
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();      ///< base origin acceleration, world, m/s^2 (no gravity)
  Eigen::Vector3d omega_world = Eigen::Vector3d::Zero();  ///< base angular velocity, world, rad/s
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();   ///< base angular velocity, base frame, rad/s
  Eigen::Vector3d alpha_world = Eigen::Vector3d::Zero();  ///< base angular acceleration, world, rad/s^2
  std::array<Pose, 2> T_world_sole;                       ///< sole frames [left, right], world
  std::array<Eigen::Vector3d, 2> v_sole_world{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};  ///< sole origin velocity
  LegJointVector q = LegJointVector::Zero();   ///< joint angles, `kLegJointNames` order, rad
  LegJointVector dq = LegJointVector::Zero();  ///< joint rates, rad/s
  std::array<bool, 2> in_contact{true, true};  ///< [left, right]: foot on the ground (not swinging)
};

/// Both feet at rest: sole origins (world) and headings, and the surface each stands on.
struct Stance {
  std::array<Eigen::Vector3d, 2> position;
  std::array<double, 2> yaw{0.0, 0.0};
  std::array<int, 2> surface{-1, -1};
};

/// A walk of the kinematic humanoid over a scene's route, planned on the ground truth.
///
/// Footstep plan (world frame): the route's surfaces are grouped into flights of treads
/// (surface name "tread*", or — for unnamed user scenes — narrower than two foot lengths) and
/// flat areas (floor, landings). On each tread the travel heading is the tangent of the curve
/// through the tread centroids (chord of the neighbours' centroids; a spiral gives the tangent),
/// each foot sits ±hip_spacing/2 to the side of the centroid line and is centred in the tread's
/// depth along the heading at its own lateral band (the whole sole width). When the pair does
/// not fit there with `tread_margin` to spare front and back (the inner foot on a spiral), the
/// pair shifts sideways to the nearest offset that does (or, failing that, the best one). Gait "DS" puts both
/// feet on each tread (left, right alternately), "SS" one foot per tread. Before a flight both
/// feet stop side by side with the toes `tread_margin` behind the first tread's front edge;
/// after a flight they land side by side with the heels `tread_margin` past the last tread's back
/// edge. On flat ground the feet alternate with swing displacements <= max_flat_step and heading
/// changes <= 0.4 rad per step.
///
/// Timing: 1 s standing, then per footstep a double support of `double_support` s followed by a
/// swing of `step_duration` s; after the last footstep a double support and 1 s standing.
/// Swing: the sole rises vertically to an apex `swing_clearance` above the higher of its start
/// and end (first 30 % of the swing), moves horizontally (and turns) at the apex (middle 40 %),
/// then descends vertically (last 30 %), each phase a quintic smoothstep, so it clears the
/// tread edge whenever the edge is no higher than the higher sole.
/// Base: position is a C2 quintic spline through the mid-double-support knots (midpoint of the
/// soles, `base_height` above their mean height); yaw likewise (mean sole heading); a roll
/// sway of 0.02 rad toward the stance foot at mid-swing. Joints: closed-form IK of ᴮT_sole;
/// joint rates from the sole Jacobian and the analytic relative twist.
class ScriptedWalk {
 public:
  /// Plans on `surfaces` along `route` (surface ids, floor first) from the base pose `start`
  /// (x, y and yaw used; the feet stand on route[0]). Throws InputError for an empty or
  /// unknown route, and when the legs cannot reach a planned sole pose (e.g. base_height too
  /// high for the leg length).
  ScriptedWalk(const std::vector<Surface>& surfaces, const std::vector<int>& route, const Pose& start,
               const WalkParams& params, const HumanoidDimensions& dims = HumanoidDimensions());

  /// Plans on the scene's ground-truth surfaces along its route.
  ScriptedWalk(const Scene& scene, const Pose& start, const WalkParams& params,
               const HumanoidDimensions& dims = HumanoidDimensions())
      : ScriptedWalk(scene.surfaces, scene.route, start, params, dims) {}

  /// The full state at time t (held constant before 0 and after duration()).
  RobotState at(Timestamp t) const;
  Timestamp duration() const { return duration_; }
  const std::vector<Footstep>& footsteps() const { return steps_; }
  const Stance& initialStance() const { return initial_; }
  const HumanoidKinematics& kinematics() const { return kin_; }

 private:
  struct SwingPlan {
    Footstep step;
    Eigen::Vector3d from;
    double from_yaw = 0.0, apex = 0.0;
  };
  void planFootsteps(const std::vector<Surface>& surfaces, const std::vector<int>& route, const Pose& start);
  void buildTrajectories();
  void checkReachable() const;
  /// Sole pose and its world linear / yaw velocity of one side at t.
  void sole(Side side, Timestamp t, Pose& T, Eigen::Vector3d& v, double& yaw_rate) const;

  WalkParams params_;
  HumanoidDimensions dims_;
  HumanoidKinematics kin_;
  Stance initial_;
  std::vector<Footstep> steps_;
  std::array<std::vector<SwingPlan>, 2> swings_;  ///< per side, in time order
  std::array<Eigen::Vector3d, 2> initial_pos_;
  QuinticSpline<3> base_pos_;
  QuinticSpline<1> base_yaw_, base_roll_;
  Timestamp duration_ = 0.0;
};

}  // namespace polygmap::sim
