#pragma once
/// @file The simulated closed-loop climb: the kinematic humanoid executes the plans of the
/// `Pipeline` (which sees the world only through the simulated depth camera, IMU, encoders,
/// contacts and LIO), with a landing-error model, and every step is judged against the scene's
/// ground truth.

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
#include "sim/scene.hpp"
#include "sim/scripted_walk.hpp"

namespace polygmap::sim {


/// The executed (true) motion of the kinematic robot, world frame: base moves (quintic
/// smoothstep between poses, so velocity and acceleration are continuous for the IMU), swings
/// (the plan's swing profile between the true start and the true landing) and rests. Joint
/// angles by closed-form IK; rates and accelerations by central differences (h = 1 ms).
class RobotMotion {
 public:
  RobotMotion(const HumanoidDimensions& dims, const Pose& base0, const std::array<Pose, 2>& soles0);

  /// Moves the base from its pose at t0 to `to` (roll and pitch dropped) over [t0, t1].
  void addBaseMove(Timestamp t0, Timestamp t1, const Pose& to);
  /// A swing of `side` over [t0, t0 + duration of sol.profile] from req.start to req.end.
  void addSwing(Side side, Timestamp t0, const planning::SwingRequest& req, const planning::SwingSolution& sol);

  Pose base(Timestamp t) const;
  Pose sole(Side side, Timestamp t) const;
  bool swinging(Side side, Timestamp t) const;
  /// Full state; `reachable` (optional) false when IK failed for a leg (q holds the last solution).
  RobotState at(Timestamp t, bool* reachable = nullptr) const;

 private:
  struct BaseMove { Timestamp t0, t1; Pose from, to; };
  struct Swing { Timestamp t0, t1; planning::SwingRequest req; planning::SwingSolution sol; };
  bool legAngles(Timestamp t, LegJointVector& q) const;

  HumanoidKinematics kin_;
  Pose base0_;
  std::array<Pose, 2> soles0_;
  std::vector<BaseMove> base_;
  std::array<std::vector<Swing>, 2> swings_;
};

/// One executed footstep and its judgement (world = the scene's true frame; "odom" = the frame
/// the plan was made in, the fused odometry's).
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
  std::string failure;         ///< empty = the step passed
};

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
  std::function<void(const ClimbProgress&)> progress;
  /// When set: every sensor input up to the first plan is written as a dataset here (for the
  /// offline replay test), and `first_plan` of the result holds that plan.
  std::string record_dir;
};

/// The run's outcome and metrics.
struct ClimbResult {
  bool success = false;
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
};

/// The pipeline's parameters from the config (camera mount and intrinsics from sim.camera).
pipeline::PipelineParams pipelineParams(const Config& cfg);

/// Runs one climb on `scene` from the base pose `start` (x, y, yaw; on the route's first
/// surface). Deterministic for the config's sim.seed.
ClimbResult runClimb(const Scene& scene, const Pose& start, const Config& cfg, const ClimbOptions& options);

/// Feeds a recorded dataset into `p` in the closed loop's arrival order (at equal times: joints,
/// contacts, LIO by arrival, IMU, depth) up to time `t_until` (inclusive).
void replayDataset(const io::Dataset& data, pipeline::Pipeline& p, Timestamp t_until);

}  // namespace polygmap::sim
