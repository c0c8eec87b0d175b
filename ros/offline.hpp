#pragma once
/// @file The bag commands behind `polygmap replay` and `polygmap export`, with a ROS-free
/// interface: apps/cmd_ros.cpp (C++20, like the rest of the command line) includes only this;
/// the implementation (C++17, ROS headers) lives in polygmap_ros.

#include <optional>
#include <string>

#include "io/config.hpp"
#include "ros/pipeline_driver.hpp"

namespace polygmap::ros1 {

/// Options of replayBag (defaults = the node's topic names and behaviour).
struct ReplayOptions {
  std::string gait = "DS";
  int max_steps = -1;
  double lio_latency = -1.0;  ///< as the node's ~lio_latency (< 0: the bag's record time)
  double until = -1.0;        ///< >= 0: the last frame at or before this stamp is reported
};

/// What a replay produced.
struct ReplayResult {
  long frames = 0, plans_ok = 0, invalid_messages = 0;
  bool extrinsic_from_tf = false, initial_pose_from_bag = false;
  std::optional<FrameOutput> last;  ///< the last processed frame's outputs (within `until`)
  std::vector<std::string> live_plans;  ///< plan/kuavo messages recorded in the bag, if any
};

/// Runs the node's pipeline (PipelineDriver, merger order) over a bag of the node's input
/// topics, with `cfg` (intrinsics from camera_info, extrinsic from /tf_static when recorded).
/// Throws InputError (unreadable bag, no depth).
ReplayResult replayBag(const std::string& bag, const Config& cfg, const ReplayOptions& o);

/// The node's plan/kuavo JSON text for a frame's plan (planToKuavoJson plus stamp, plan_stamp,
/// ok, reason, frame_id): what the node publishes and `polygmap replay --out` writes.
std::string kuavoPlanMessage(const FrameOutput& f, bool swing_waypoints, const std::string& frame_id);

/// Writes `plan` as one KUAVO footstep message (ros/kuavo_msg.hpp) of `version` ("current",
/// "previous" or "6d") on the controller's topic into a new bag at `path`, so that `rosbag play`
/// sends it to the robot: record time 1 ns (published as playback starts), times from the plan's
/// start (= from publication), poses in the plan's frame. Throws InputError (bad version, a plan
/// that is not ok or has no steps, cannot write). Returns the topic.
std::string writeKuavoPlanBag(const planning::Plan& plan, const std::string& path, const std::string& version,
                              bool swing_waypoints);

/// Writes the dataset folder `dataset_dir` as a bag on the node's topics (see exportDatasetBag).
/// Returns the number of depth frames written. Throws InputError.
size_t exportBag(const std::string& dataset_dir, const std::string& bag_path);

}  // namespace polygmap::ros1
