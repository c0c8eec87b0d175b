#pragma once
/// @file The robot the closed-loop climb drives: where its true motion comes from, what its
/// sensors read, and how it executes and is judged on the plan's steps. Two robots implement it:
/// the kinematic one (moved exactly along the plan with a landing-error model,
/// sim/kinematic_executor.hpp) and the physical one (MuJoCo dynamics under a walking
/// controller, sim/physics/physics_executor.hpp).

#include <optional>
#include <string>

#include <Eigen/Core>

#include "polygmap/core/foot.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/core/sensor_data.hpp"
#include "polygmap/planning/footstep_planner.hpp"
#include "sim/scripted_walk.hpp"

namespace polygmap::sim {

class MujocoWorld;

/// One executed footstep and its judgement (world = the scene's true frame; "odom" = the frame
/// the plan was made in, the fused odometry's, or the world for plans on the true treads).
struct StepRecord {
  int index = 0;          ///< executed step number, from 0
  int plan = 0;           ///< which plan it came from
  Side side = Side::Left;
  Timestamp t_liftoff = 0.0, t_touchdown = 0.0;
  Eigen::Vector3d planned = Eigen::Vector3d::Zero();   ///< planned sole origin, odom frame
  Eigen::Vector3d executed = Eigen::Vector3d::Zero();  ///< landed sole origin, true world
  Eigen::Vector3d executed_odom = Eigen::Vector3d::Zero();  ///< the same in the plan's odom frame
  double planned_yaw = 0.0, executed_yaw = 0.0;
  double error = 0.0;          ///< |executed_odom - planned| in xy: footstep error, m
  double support = 0.0;        ///< fraction of the sole area on the surface it rests on
  int surface_id = 0;          ///< true surface under the sole centre
  double planned_height = 0.0, true_height = 0.0;  ///< planned sole z (in world) vs true tread height
  double max_penetration = 0.0;  ///< deepest swept-box point inside a solid during the swing, m
  double apex = 0.0;           ///< executed swing apex (world z), m
  int edge_contacts = 0;       ///< physics: control ticks in which a foot touched a riser, nosing or side (not a tread's top)
  std::string edge_contact;    ///< the first such contact, described
  std::optional<Eigen::Vector3d> edge_point;  ///< ... and where it was (world)
  std::string failure;         ///< empty = the step passed
};

/// The robot the closed loop drives. Time only moves forward (advanceTo); the sensor readings
/// and the state are those at the time asked, which must be the time last advanced to (the
/// kinematic robot also answers for earlier times).
class RobotExecutor {
 public:
  virtual ~RobotExecutor() = default;

  /// The world the depth camera renders (the scene and the robot's links).
  virtual MujocoWorld& world() = 0;
  /// Moves the robot on to time t (the physical robot steps its simulation up to t).
  virtual void advanceTo(Timestamp t) = 0;
  /// The true state at time t.
  virtual RobotState state(Timestamp t) = 0;
  /// The robot's sensors at time t, with their noise models (in the order the loop asks for them).
  virtual ImuSample imu(Timestamp t) = 0;
  virtual JointSample joints(Timestamp t) = 0;
  virtual ContactSample contacts(Timestamp t) = 0;
  /// Poses the robot's links in world() for a depth frame at t; returns the camera's optical frame.
  virtual Pose prepareFrame(Timestamp t) = 0;
  /// True when the loop adds the depth model's mount jitter to the camera pose (the kinematic
  /// robot's stand-in for body vibration; the physical robot's camera moves for real).
  virtual bool jitterCamera() const = 0;

  /// A new plan, received at t0 (now): `corr` maps the plan's frame to the world (the plan was
  /// made from the odometry's pose, corr = true base * odometry⁻¹ at the plan's stamp);
  /// `T_plan_base` is the base pose in the plan's frame at t0.
  virtual void startPlan(const planning::Plan& plan, const Pose& corr, const Pose& T_plan_base, Timestamp t0) = 0;
  /// Starts step k of the current plan (fills rec's plan side); returns the time to advance to
  /// before asking stepDone().
  virtual Timestamp startStep(size_t k, StepRecord& rec) = 0;
  /// After advancing to `now`: true when step k is over (rec holds the landing and the judgement;
  /// rec.failure is non-empty when it failed), else false and `next` = the time to advance to.
  virtual bool stepDone(size_t k, Timestamp now, StepRecord& rec, Timestamp& next) = 0;
  /// The plan ends here (no next plan came): the robot comes to a stable stance.
  virtual void stop(Timestamp now) = 0;
  /// Empty while the robot stands; else why the run must end (a fall).
  virtual std::string failure(Timestamp now) = 0;
};

}  // namespace polygmap::sim
