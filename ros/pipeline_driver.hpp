#pragma once
/// @file What the ROS node, `polygmap replay` and the ROS tests share: the Pipeline fed in the
/// InputMerger's order, and the per-frame outputs the node publishes (map polygons, foothold
/// candidates, the footstep plan). ROS-free; no algorithm of its own — every number comes from
/// pipeline::Pipeline.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "polygmap/pipeline/pipeline.hpp"
#include "ros/input_merger.hpp"

namespace polygmap::ros1 {

/// How the driver runs the pipeline.
struct DriverParams {
  std::string gait = "DS";  ///< gait planned after every processed frame ("DS" / "SS")
  int max_steps = -1;       ///< footsteps per plan (< 0: planning.max_steps)
  InputMerger::Params merger;
  std::array<bool, kNumStreams> expected{true, true, true, true, true};  ///< streams the robot has
};

/// The outputs after one processed depth frame.
struct FrameOutput {
  Timestamp stamp = 0.0;              ///< the frame's capture time
  std::vector<Polygon3> polygons;     ///< the map's confirmed polygons in the odometry frame (Pipeline::mapInOdometry)
  foothold::FootholdResult footholds;
  planning::Plan plan;                ///< Pipeline::plan(gait, max_steps) right after the frame
  Timestamp plan_stamp = 0.0;         ///< Pipeline::planStamp(): odometry time the plan starts at
};

/// The Pipeline behind an InputMerger. Inputs are held until start() (the node needs the camera
/// intrinsics and, optionally, an initial pose first); then every released input is fed to the
/// pipeline and, whenever a depth frame has been processed (directly or when a later IMU sample
/// gave its pose), the map is queried and a plan made, and `on_frame` is called.
class PipelineDriver {
 public:
  explicit PipelineDriver(const DriverParams& params);

  /// Creates the pipeline (throws InputError for invalid parameters).
  void start(const pipeline::PipelineParams& params, const std::optional<Pose>& initial_pose);
  bool started() const { return pipeline_ != nullptr; }

  void push(InputEvent e) { merger_.push(std::move(e)); }
  /// Feeds what the merger releases at `wall_now` (all with `flush`). Before start() nothing is
  /// fed; inputs beyond the merger's max_buffered are dropped and counted.
  void process(double wall_now, bool flush = false);

  std::function<void(const estimation::Odometry&)> on_odometry;
  std::function<void(const FrameOutput&)> on_frame;

  const pipeline::Pipeline* pipeline() const { return pipeline_.get(); }
  const InputMerger& merger() const { return merger_; }
  long droppedBeforeStart() const { return dropped_before_start_; }
  long framesOut() const { return frames_out_; }
  /// Inputs the conversion refused (bad encoding, missing joint, ...), counted by the caller.
  long invalid_messages = 0;

 private:
  void feed(const InputEvent& e);

  DriverParams params_;
  InputMerger merger_;
  std::unique_ptr<pipeline::Pipeline> pipeline_;
  long dropped_before_start_ = 0, frames_out_ = 0, last_processed_ = 0;
};

/// Runs events through a fresh driver in merger order (flush at the end); calls `on_frame`.
/// For replay and tests: the same sequence the live node runs.
void runOffline(std::vector<InputEvent> events, const pipeline::PipelineParams& params,
                const std::optional<Pose>& initial_pose, const DriverParams& dp,
                const std::function<void(const FrameOutput&)>& on_frame);

}  // namespace polygmap::ros1
