#include "ros/pipeline_driver.hpp"

#include <limits>

namespace polygmap::ros1 {

PipelineDriver::PipelineDriver(const DriverParams& params) : params_(params), merger_(params.merger, params.expected) {}

void PipelineDriver::start(const pipeline::PipelineParams& params, const std::optional<Pose>& initial_pose) {
  pipeline_ = std::make_unique<pipeline::Pipeline>(params);
  if (initial_pose) pipeline_->setInitialPose(*initial_pose);
}

void PipelineDriver::process(double wall_now, bool flush) {
  if (!pipeline_) {
    // Hold everything until start(), but never without bound.
    const size_t cap = params_.merger.max_buffered;
    if (merger_.buffered() > cap) dropped_before_start_ += static_cast<long>(merger_.release(wall_now, true).size());
    return;
  }
  for (const InputEvent& e : merger_.release(wall_now, flush)) feed(e);
}

void PipelineDriver::feed(const InputEvent& e) {
  pipeline::Pipeline& p = *pipeline_;
  switch (e.stream) {
    case Stream::Joints: p.onJoints(std::get<JointSample>(e.data)); break;
    case Stream::Contacts: p.onContacts(std::get<ContactSample>(e.data)); break;
    case Stream::Lio: p.onLio(std::get<LioSample>(e.data)); break;
    case Stream::Imu:
      if (const auto o = p.onImu(std::get<ImuSample>(e.data)); o && on_odometry) on_odometry(*o);
      break;
    case Stream::Depth: p.onDepth(std::get<DepthImage>(e.data)); break;
  }
  // A frame is processed inside onDepth (its pose known) or inside a later onImu.
  if (p.stats().frames_processed == last_processed_) return;
  last_processed_ = p.stats().frames_processed;
  FrameOutput out;
  out.stamp = p.lastFrame().stamp;
  out.polygons = p.mapInOdometry();
  out.footholds = p.footholds();
  out.plan = p.plan(params_.gait, params_.max_steps);
  out.plan_stamp = p.planStamp();
  ++frames_out_;
  if (on_frame) on_frame(out);
}

void runOffline(std::vector<InputEvent> events, const pipeline::PipelineParams& params,
                const std::optional<Pose>& initial_pose, const DriverParams& dp,
                const std::function<void(const FrameOutput&)>& on_frame) {
  DriverParams d = dp;
  d.merger.max_buffered = std::numeric_limits<size_t>::max();
  d.merger.max_wait = std::numeric_limits<double>::infinity();
  PipelineDriver driver(d);
  driver.on_frame = on_frame;
  driver.start(params, initial_pose);
  for (InputEvent& e : events) {
    e.wall = 0.0;
    driver.push(std::move(e));
    driver.process(0.0);
  }
  driver.process(0.0, true);
}

}  // namespace polygmap::ros1
