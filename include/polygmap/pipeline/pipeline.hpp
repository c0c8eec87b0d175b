#pragma once
/// @file The real-time loop that wires the stages (ARCHITECTURE.md, "Pipeline"): state
/// estimation -> perception -> polygon map -> footholds -> footstep planning. The same object
/// serves the simulator, the ROS node and offline replay; adapters only translate messages.

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "polygmap/core/camera.hpp"
#include "polygmap/core/depth_image.hpp"
#include "polygmap/core/humanoid.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/core/sensor_data.hpp"
#include "polygmap/estimation/state_estimator.hpp"
#include "polygmap/foothold/foothold_generator.hpp"
#include "polygmap/mapping/polygon_map.hpp"
#include "polygmap/perception/plane_extractor.hpp"
#include "polygmap/perception/self_filter.hpp"
#include "polygmap/pipeline/map_planner.hpp"
#include "polygmap/planning/footstep_planner.hpp"

namespace polygmap::pipeline {

/// Everything the pipeline needs: each stage's parameters, the robot and the camera mount.
struct PipelineParams {
  estimation::EstimationParams estimation;
  perception::PerceptionParams perception;
  mapping::MapParams mapping;
  foothold::FootholdParams foothold;
  planning::PlanningParams planning;
  HumanoidDimensions robot;
  CameraIntrinsics intrinsics;  ///< the depth camera's intrinsics (frames must match)
  Pose T_base_camera;           ///< ᴮT_camera_optical: camera optical frame in base_link
  float min_range = 0.25f, max_range = 4.0f;  ///< valid depth range, m (see-through test)
  double pose_buffer = 2.0;     ///< fused poses kept for interpolation at frame stamps, s
  double max_frame_wait = 0.5;  ///< a frame waiting longer than this for a later pose is dropped, s
  bool map_tread_heights = true;  ///< feed the map's tread heights to the estimator at touchdown
  /// The stance support rectangle (see stanceSupport) reaches at most this far past the toes, m.
  double stance_reach = 0.5;
  /// ... and this far beside the soles' outer edges, m. The first stations on a turning flight's
  /// floor move the torso sideways towards the first tread; with 5 cm the outer sole of the
  /// first step off the start came out 4 mm beside the rectangle and no plan was found (suite
  /// n200 seed 1 cases 23, 67, 78, 155: spirals of 9-13 deg, the robot 0.8 m from the first riser).
  double stance_side_margin = 0.10;
};

/// Counters of what the pipeline accepted, refused and did.
struct PipelineStats {
  long imu = 0, joints = 0, contacts = 0, lio = 0;  ///< samples the estimator accepted
  long refused_out_of_order = 0;  ///< a sample or frame not after the previous one of its stream
  long refused_invalid = 0;       ///< rejected by the estimator as invalid (NaN, ...)
  long frames_received = 0, frames_processed = 0;
  long frames_no_pose = 0;        ///< frames older than the pose buffer, or waiting too long
  long frames_failed = 0;         ///< perception refused the frame (reason in the frame report)
  double perception_ms_total = 0.0;  ///< sum of PerceptionResult::timings.total
  long plans = 0, plans_failed = 0;
};

/// What happened to the last processed depth frame.
struct FrameReport {
  Timestamp stamp = 0.0;
  Pose T_world_base;  ///< fused base pose interpolated at the frame's stamp
  Pose T_world_cam;   ///< = T_world_base * T_base_camera, what perception used
  int polygons = 0;
  int self_pixels = 0;  ///< pixels the self-filter removed (the robot's own legs and feet)
  std::string reason;  ///< perception's reason when the frame was not processed
  // Wall times of the frame's cycle, ms (the map update's parts: map.timings; footholds and
  // planning, which run on demand: Pipeline::lastPlanTimings).
  double estimation_ms = 0.0;   ///< the estimator's work on the samples since the previous frame
  double self_filter_ms = 0.0;  ///< the robot's legs cut out of the frame
  double perception_ms = 0.0;   ///< perception (PerceptionResult::timings.total)
  double map_ms = 0.0;          ///< the map update with this frame
  mapping::MapUpdateStats map;
};

/// Adds the stance supports to the planner's polygons: a support that overlaps a polygon at its
/// level (within level_tolerance) joins it — the polygon becomes their union, on its own plane —
/// else it is added as it is. Joined, the floor under the feet and the strip of floor the camera
/// saw between the toes and the first riser are one walkway; apart, the strip (0.13-0.19 m deep)
/// was a surface of its own the planner had to fit a foot on (suite case 11 SS, seed 100014:
/// "surface too short for the foot (0.189 m < 0.280 m)").
void joinStanceSupports(std::vector<Polygon3>& polygons, const std::vector<Polygon3>& supports, double level_tolerance);

/// The stage chain with one instance of each stage, fed timestamped inputs in arrival order.
///
/// Poses: every IMU sample gives a fused odometry ᵂT_base (odom_fused) stored in a buffer of
/// `pose_buffer` seconds. A depth frame is processed with the fused pose interpolated at the
/// frame's own stamp (linear position, slerp rotation between the two bracketing samples),
/// never with the latest pose: a frame newer than the latest pose waits until an IMU sample
/// at or after its stamp arrives. The camera pose is ᵂT_base(t) ᴮT_camera.
/// Inputs not strictly after the previous one of the same stream are refused and counted.
/// The map's tread heights are given to the estimator (TreadHeightProvider) when enabled, in
/// the map's own frame: they pull the odometry's height towards the map's.
/// Before perception, the robot's legs (posed from the joint sample interpolated at the frame's
/// stamp) are cut out of the frame (perception.self_filter); the map's visibility vote sees the
/// same cut frame.
class Pipeline {
 public:
  /// Throws InputError for invalid parameters (perception intrinsics, ...).
  explicit Pipeline(const PipelineParams& params);

  /// ᵂT_base at the start, before the first IMU sample (else the first LIO sample aligns the
  /// world frame; see StateEstimator).
  void setInitialPose(const Pose& T_world_base);

  /// One IMU sample; returns the odometry it produced (and processes waiting frames).
  std::optional<estimation::Odometry> onImu(const ImuSample& s);
  bool onJoints(const JointSample& s);
  bool onContacts(const ContactSample& s);
  bool onLio(const LioSample& s);
  /// A depth frame (metres, `frame.stamp` = capture time). Returns false when refused (out of
  /// order, too old for the pose buffer); true when processed or queued for a later pose.
  bool onDepth(const DepthImage& frame);

  /// The latest odometry (nullopt before the first).
  const std::optional<estimation::Odometry>& odometry() const { return odom_; }
  /// Fused base pose at time t interpolated from the buffer; nullopt outside it.
  std::optional<Pose> fusedPoseAt(Timestamp t) const;
  /// World sole poses from the latest fused base pose and joint sample (nullopt before both).
  std::optional<std::array<Pose, 2>> solePoses() const;

  /// The map in its own frame (mapInOdometry() gives it in the current odometry frame).
  const mapping::PolygonMap& map() const { return map_; }
  /// The confirmed map polygons in the current odometry frame (the map's own, moved by
  /// PolygonMap::odometryXYOffset and odometryHeightOffset): what footholds(), plan() and the
  /// stance supports use with the odometry's poses.
  std::vector<Polygon3> mapInOdometry() const;
  /// Foothold candidates from the map for the latest fused pose and soles (p*, p**).
  foothold::FootholdResult footholds() const;
  /// Plans from the latest fused torso pose on the confirmed map polygons (mapInOdometry) in `gait` ("DS"/"SS"),
  /// with the foothold candidates when they exist; at most `max_steps` footsteps (< 0: planning.max_steps). Times are relative to `planStamp()`.
  planning::Plan plan(const std::string& gait, int max_steps = -1);
  /// When a foot stands where the map has no surface (the camera cannot see under the robot,
  /// e.g. at the start): a level rectangle under both soles, extended forward to the first map
  /// surface (at most stance_reach); nullopt when the map covers both feet. plan() adds it.
  std::optional<Polygon3> stanceSupport() const;
  /// All stance supports: one level rectangle per uncovered stance height (two soles at one
  /// level share one; a staggered stance with the uncovered foot a tread lower gets its own, at
  /// its own height, never a mean of the two). Each covers the torso's centre line and, when it
  /// continues onto a map surface at the same level (within planning.level_tolerance), takes that
  /// surface's height. stanceSupport() returns the first. plan() adds them all
  /// (joinStanceSupports).
  std::vector<Polygon3> stanceSupports() const;
  /// Time of the odometry the last plan started from.
  Timestamp planStamp() const { return plan_stamp_; }
  /// Wall time of the last plan(): footholds, and the rest (the map moved into the odometry
  /// frame, stance supports, torso path, footstep plan), ms.
  const PlanTimings& lastPlanTimings() const { return plan_timings_; }

  /// Counters of the pipeline and of its estimator; what happened to the last processed frame.
  const PipelineStats& stats() const { return stats_; }
  const estimation::EstimatorStats& estimatorStats() const { return estimator_.stats(); }
  const FrameReport& lastFrame() const { return last_frame_; }
  /// Perception's full result for the last frame given to it (stage timings, regions).
  const perception::PerceptionResult& lastPerception() const { return perception_; }
  const PipelineParams& params() const { return params_; }

 private:
  void processFrame(const DepthImage& frame, const Pose& T_world_base);
  void processWaitingFrames();
  std::optional<double> treadHeight(const Eigen::Vector3d& p) const;
  // footholds() on polygons already in hand (plan() has the map in the odometry frame).
  foothold::FootholdResult footholdsOn(const std::vector<Polygon3>& polygons) const;
  // Joint angles at time t, linear between the bracketing samples (the nearest end outside).
  std::optional<LegJointVector> jointsAt(Timestamp t) const;

  PipelineParams params_;
  HumanoidKinematics kinematics_;
  estimation::StateEstimator estimator_;
  perception::PlaneExtractor extractor_;
  mapping::PolygonMap map_;
  MapPlanner planner_;

  std::optional<estimation::Odometry> odom_;
  std::deque<StampedPose> poses_;
  std::deque<DepthImage> waiting_;
  std::optional<JointSample> joints_;
  std::deque<JointSample> joint_buffer_;  // for the legs' pose at a frame's stamp
  perception::SelfFilter self_filter_;
  DepthImage cut_;  // the frame with the robot's body removed (reused)
  Timestamp t_imu_ = -1e300, t_joints_ = -1e300, t_contacts_ = -1e300, t_lio_ = -1e300, t_frame_ = -1e300;
  Timestamp plan_stamp_ = 0.0;
  PlanTimings plan_timings_;
  double estimation_ms_ = 0.0;  // the estimator's wall time since the last processed frame
  perception::PerceptionResult perception_;
  FrameReport last_frame_;
  PipelineStats stats_;
};

}  // namespace polygmap::pipeline
