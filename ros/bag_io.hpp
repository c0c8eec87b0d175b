#pragma once
/// @file rosbag I/O for `polygmap replay` and `polygmap export`: the node's input topics in a
/// bag, read back as InputEvents in the node's conversions, and a dataset written as such a bag.

#include <optional>
#include <string>
#include <vector>

#include "io/dataset.hpp"
#include "ros/input_merger.hpp"
#include "ros/node_adapter.hpp"

namespace polygmap::ros1 {

/// The node's inputs found in a bag.
struct BagInputs {
  std::vector<InputEvent> events;         ///< every convertible input, in bag order
  std::optional<CameraIntrinsics> intrinsics;  ///< from the first camera_info
  std::string camera_frame;
  std::optional<Pose> T_base_camera;      ///< from /tf_static (base_frame <- camera_frame)
  std::optional<Pose> initial_pose;       ///< the first message on the initial_pose topic
  long invalid = 0;                       ///< messages the conversions refused
  std::vector<std::string> kuavo_plans;   ///< plan/kuavo messages (the live node's plans), if recorded
};

/// Reads the topics of `s` (names with or without a leading '/'). LIO arrival = stamp +
/// s.lio_latency when >= 0, else the bag's record time. Throws InputError (cannot open, no
/// depth frames).
BagInputs readBag(const std::string& path, const NodeSettings& s);

/// Writes a dataset as the sim bridge publishes it: depth (16UC1 mm) + camera_info, IMU,
/// joints, contacts, LIO (recorded at its arrival time), /tf_static (camera and LiDAR mounts),
/// initial_pose (the first base ground-truth pose) — topic names of `s`. Throws InputError.
void exportDatasetBag(const io::Dataset& d, const std::string& bag_path, const NodeSettings& s,
                      const std::string& camera_frame = "camera_depth_optical_frame");

}  // namespace polygmap::ros1
