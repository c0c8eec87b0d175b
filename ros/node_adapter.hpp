#pragma once
/// @file polygmap_node: the ROS 1 adapter around pipeline::Pipeline (via PipelineDriver). It only
/// converts messages, orders them (InputMerger), publishes the pipeline's outputs and reports
/// diagnostics; every estimate, polygon and footstep comes from the library.
///
/// Parameters (private namespace ~): see README "Running on a robot" and NodeSettings below.
/// The library config: `~config_file` (a path or a list of paths, applied after
/// config/default.yaml, in order) then `~config` (a nested dictionary with the YAML's keys, e.g.
/// `{planning: {max_steps: 6}}`), all through the library's loader: an invalid value throws the
/// loader's one-line InputError and the node exits with code 2.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "io/config.hpp"
#include "ros/conversions.hpp"
#include "ros/kuavo_msg.hpp"
#include "ros/pipeline_driver.hpp"

namespace polygmap::ros1 {

/// Topic names, frames and adapter settings (ROS parameters of the same names under ~).
struct NodeSettings {
  std::string depth_topic = "depth/image", camera_info_topic = "depth/camera_info", imu_topic = "imu",
              joints_topic = "joint_states", contacts_topic = "foot_contacts", lio_topic = "lio/odometry",
              initial_pose_topic = "initial_pose";  ///< "" disables a stream (the robot lacks it)
  std::string odom_frame = "odom", base_frame = "base_link";
  std::string gait = "DS";
  int max_steps = -1;
  /// LIO arrival = stamp + lio_latency when >= 0 (a known, fixed latency: deterministic), else
  /// the receipt time.
  double lio_latency = -1.0;
  bool wait_for_initial_pose = false;  ///< hold inputs until initial_pose arrives
  bool use_config_intrinsics = false;  ///< sim.camera.intrinsics instead of camera_info
  double camera_tf_timeout = 2.0;      ///< wall s to wait for tf base_frame <- camera frame
  double silent_after = 0.5, max_wait = 0.5;  ///< InputMerger::Params
  double diagnostics_period = 1.0;     ///< wall s
  bool kuavo_swing_waypoints = false;  ///< include the per-dt swing waypoints in plan/kuavo and the controller's message
  /// The controller's message version ("current", "previous", "6d"; ros/kuavo_msg.hpp), published
  /// on kuavoTopic(version) (remappable); "" publishes none.
  std::string kuavo_msg_version = "current";
  double kuavo_max_delay = 0.5;  ///< s: an ok plan older than this at publication is not sent to the controller
};

/// Reads the library config from the node's parameters (see the file comment). Throws InputError.
Config configFromParams(const ::ros::NodeHandle& pnh);
/// Reads NodeSettings from ~ (defaults above). Throws InputError for a bad gait.
NodeSettings settingsFromParams(const ::ros::NodeHandle& pnh);

/// The node. Construct after ros::init; then ros::spin().
class NodeAdapter {
 public:
  NodeAdapter(::ros::NodeHandle nh, ::ros::NodeHandle pnh);

 private:
  void onDepth(const sensor_msgs::ImageConstPtr& m);
  void onCameraInfo(const sensor_msgs::CameraInfoConstPtr& m);
  void onImu(const sensor_msgs::ImuConstPtr& m);
  void onJoints(const sensor_msgs::JointStateConstPtr& m);
  void onContacts(const sensor_msgs::JointStateConstPtr& m);
  void onLio(const nav_msgs::OdometryConstPtr& m);
  void onInitialPose(const geometry_msgs::PoseStampedConstPtr& m);
  void push(InputEvent e);
  void tick(const ::ros::WallTimerEvent&);
  void tryStart();
  void publishOdometry(const estimation::Odometry& o);
  void publishFrame(const FrameOutput& f);
  void publishToController(const FrameOutput& f);
  void publishDiagnostics(const ::ros::WallTimerEvent&);
  /// Runs a conversion; a throw is counted and logged (throttled), never propagated.
  template <class F>
  void guarded(const char* what, F&& f);

  ::ros::NodeHandle nh_, pnh_;
  NodeSettings s_;
  Config cfg_;
  PipelineDriver driver_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  std::vector<::ros::Subscriber> subs_;
  ::ros::Publisher odom_pub_, markers_pub_, polygons_pub_, candidates_pub_, eroded_pub_, path_pub_, steps_pub_,
      kuavo_pub_, diag_pub_;
  ::ros::WallTimer tick_timer_, diag_timer_;
  std::optional<KuavoTargetsPublisher> controller_pub_;  ///< the plan as the robot's message (none when disabled)

  std::optional<CameraIntrinsics> intrinsics_;
  std::string camera_frame_;
  std::optional<Pose> initial_pose_;
  std::optional<double> camera_info_wall_;
  bool tf_missing_ = false;
  long invalid_ = 0, frames_published_ = 0, plans_ok_ = 0;
  long kuavo_sent_ = 0, kuavo_withheld_ = 0;  ///< ok plans sent to the controller / withheld as stale
  double kuavo_last_delay_ = 0.0;             ///< s from the last sent plan's start to its publication
  // For the rates in diagnostics: counts at the previous diagnostics tick.
  std::array<long, kNumStreams> last_counts_{};
  long last_frames_ = 0;
  double last_diag_wall_ = 0.0;
  double latency_sum_ = 0.0;  ///< wall s from a frame's receipt to its outputs, summed
  long latency_n_ = 0;
  std::optional<double> last_depth_wall_;
  std::string last_plan_reason_;
};

}  // namespace polygmap::ros1
