#pragma once
/// @file The simulated closed-loop climb: a robot (the kinematic one, moved along the plan with
/// a landing-error model, or the physical one, MuJoCo dynamics under a walking controller;
/// sim/robot_executor.hpp) executes the plans of the `Pipeline`, which sees the world only
/// through the simulated depth camera, IMU, encoders, contacts and LIO; every step is judged
/// against the scene's ground truth.

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "io/dataset.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"
#include "polygmap/pipeline/pipeline.hpp"
#include "polygmap/planning/footstep_planner.hpp"
#include "sim/loop_params.hpp"
#include "sim/physics/physics_executor.hpp"
#include "sim/robot_executor.hpp"
#include "sim/scene.hpp"
#include "sim/scripted_walk.hpp"

namespace polygmap::sim {


/// One row of the trajectories file.
struct TrajectoryRow {
  Timestamp t = 0.0;
  Pose true_base, planned_base;          ///< planned: the reference the executor tracks, odom frame
  std::array<Pose, 2> true_sole, planned_sole;
  Pose odom_base, odom_lidar, odom_fused;
  bool has_lidar = false;
};

/// One depth frame perception processed (the pipeline's frames_processed: not refused, no
/// perception failure), for the report's per-frame timing plot.
struct FrameRecord {
  Timestamp stamp = 0.0;               ///< the frame's capture time (simulated), s
  perception::StageTimings timings;    ///< wall time of each perception stage, ms
  int polygons = 0;                    ///< walkable polygons perception extracted
  double map_ms = 0.0;                 ///< wall time of the map update with them, ms
  double estimation_ms = 0.0;          ///< the estimator's wall time on the samples since the previous frame, ms
  double self_filter_ms = 0.0;         ///< wall time of cutting the robot's legs out of the frame, ms
  mapping::MapUpdateStats map;         ///< the map update (its parts' wall times: map.timings)
  /// The plans made after this frame and before the next one (0 when none): wall time, ms.
  pipeline::PlanTimings plan;
  int plans = 0;                       ///< ... how many
};

/// Live progress for the command line.
struct ClimbProgress {
  int step = 0, steps_planned = 0;  ///< executed so far / executed + still planned
  Timestamp t = 0.0;
  double perception_hz = 0.0;       ///< frames processed per simulated second
  double wall = 0.0;                ///< wall time so far, s
};

/// How to run.
struct ClimbOptions {
  std::string gait = "DS";
  /// "kinematic" (moved along the plan) or "physics" (MuJoCo dynamics, walking controller).
  std::string robot = "kinematic";
  /// Plan on the scene's true treads from the true base pose and soles instead of the map and
  /// the odometry (the pipeline still runs): judges the robot and its controller apart from
  /// perception and estimation.
  bool map_from_truth = false;
  std::function<void(const ClimbProgress&)> progress;
  /// When set: every sensor input up to the first plan is written as a dataset here (for the
  /// offline replay test), and `first_plan` of the result holds that plan.
  std::string record_dir;
};

/// The run's outcome and metrics.
struct ClimbResult {
  bool success = false;
  bool fall = false;           ///< the physical robot fell (the reason says how and when)
  std::string robot;           ///< "kinematic" or "physics"
  bool map_from_truth = false;
  bool safe_stop = false;      ///< ended standing because no safe plan was found
  std::string reason;          ///< why it ended (success: "reached the goal surface ...")
  std::string gait;
  double sim_time = 0.0, wall_time = 0.0;
  int steps = 0;               ///< footsteps executed
  int plans = 0;
  long frames = 0, frames_processed = 0;
  double perception_hz = 0.0;  ///< frames processed per simulated second (the camera rate if none is lost)
  double perception_fps = 0.0; ///< 1000 / mean perception time per frame (wall), Hz
  double e_m = 0.0;            ///< max footstep error, m
  double max_height_error = 0.0, min_support = 1.0, max_penetration = 0.0;
  int goal_surface = 0;
  std::vector<StepRecord> step_records;
  std::vector<TrajectoryRow> trajectory;
  std::vector<Polygon3> final_map;
  planning::Plan first_plan;
  Timestamp first_plan_stamp = 0.0;
  pipeline::PipelineStats pipeline_stats;
  /// One per processed frame in stamp order: size frames_processed, unless one input made the
  /// pipeline process several waiting frames (only the newest is visible then).
  std::vector<FrameRecord> frame_records;
  long frame_records_missed = 0;  ///< frames perception ran on that have no record (0 normally)
  /// The physical robot only: what the physics saw, and samples for the report's plots.
  PhysicsStats physics;
  std::vector<PhysicsSample> physics_samples;
  int edge_contact_steps = 0;  ///< steps with a contact other than a sole on a tread's top (physics)
};

/// The robot's initial stance for a start pose (x, y and yaw) in a scene (world frame): the base
/// planning.torso_height above the ground under the start, the soles +-planning.y_b beside it.
struct InitialStance {
  Pose base;
  std::array<Pose, 2> soles;  ///< [left, right]
};
/// @throws InputError when there is no ground under the start.
InitialStance initialStance(const Scene& scene, const Pose& start, const Config& cfg);

/// The pipeline's parameters from the config (camera mount and intrinsics from sim.camera).
pipeline::PipelineParams pipelineParams(const Config& cfg);

/// Runs one climb on `scene` from the base pose `start` (x, y, yaw; on the route's first
/// surface). Deterministic for the config's sim.seed.
ClimbResult runClimb(const Scene& scene, const Pose& start, const Config& cfg, const ClimbOptions& options);

/// Feeds a recorded dataset into `p` in the closed loop's arrival order (at equal times: joints,
/// contacts, LIO by arrival, IMU, depth) up to time `t_until` (inclusive). `on_frame`, when set,
/// is called after every input that made the pipeline process a depth frame (p.lastFrame()).
void replayDataset(const io::Dataset& data, pipeline::Pipeline& p, Timestamp t_until,
                   const std::function<void(pipeline::Pipeline&)>& on_frame = {});

}  // namespace polygmap::sim
