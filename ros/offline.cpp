#include "ros/offline.hpp"

#include "io/plan_json.hpp"
#include "polygmap/core/error.hpp"
#include "ros/bag_io.hpp"
#include "ros/kuavo_msg.hpp"

#include <rosbag/bag.h>
#include "sim/closed_loop.hpp"

namespace polygmap::ros1 {

ReplayResult replayBag(const std::string& bag, const Config& cfg, const ReplayOptions& o) {
  if (o.gait != "DS" && o.gait != "SS") throw InputError("--gait: must be DS or SS, not '" + o.gait + "'");
  NodeSettings s;
  s.lio_latency = o.lio_latency;
  BagInputs in = readBag(bag, s);
  pipeline::PipelineParams pp = sim::pipelineParams(cfg);
  if (in.intrinsics) pp.intrinsics = *in.intrinsics;
  if (in.T_base_camera) pp.T_base_camera = *in.T_base_camera;
  DriverParams dp;
  dp.gait = o.gait;
  dp.max_steps = o.max_steps;
  // The merger waits for the streams the bag holds (as the node waits for its topics).
  dp.expected.fill(false);
  for (const auto& e : in.events) dp.expected[static_cast<int>(e.stream)] = true;
  ReplayResult r;
  r.invalid_messages = in.invalid;
  r.extrinsic_from_tf = in.T_base_camera.has_value();
  r.initial_pose_from_bag = in.initial_pose.has_value();
  r.live_plans = std::move(in.kuavo_plans);
  runOffline(std::move(in.events), pp, in.initial_pose, dp, [&](const FrameOutput& f) {
    if (o.until >= 0.0 && f.stamp > o.until) return;
    ++r.frames;
    if (f.plan.ok) ++r.plans_ok;
    r.last = f;
  });
  return r;
}

std::string kuavoPlanMessage(const FrameOutput& f, bool swing_waypoints, const std::string& frame_id) {
  nlohmann::json k = planToKuavoJson(f.plan, swing_waypoints);
  k["stamp"] = f.stamp;            // the frame the plan follows
  k["plan_stamp"] = f.plan_stamp;  // the odometry time its times are relative to
  k["ok"] = f.plan.ok;
  k["reason"] = f.plan.reason;
  k["frame_id"] = frame_id;
  return k.dump();
}

std::string writeKuavoPlanBag(const planning::Plan& plan, const std::string& path, const std::string& version,
                              bool swing_waypoints) {
  const KuavoMsgVersion v = kuavoMsgVersion(version, "--kuavo-msg");
  if (!plan.ok) throw InputError(plan.message() + " (no bag written to " + path + ")");
  if (plan.steps.empty()) throw InputError("the plan has no steps (no bag written to " + path + ")");
  const std::string topic = kuavoTopic(v);
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Write);
    writeKuavoTargets(bag, topic, ::ros::Time(0, 1), kuavoTargets(plan, swing_waypoints), v);
    bag.close();
  } catch (const rosbag::BagException& e) {
    throw InputError(path + ": cannot write the bag (" + e.what() + ")");
  }
  return topic;
}

size_t exportBag(const std::string& dataset_dir, const std::string& bag_path) {
  const io::Dataset d = io::readDataset(dataset_dir);
  exportDatasetBag(d, bag_path, NodeSettings());
  return d.frames.size();
}

}  // namespace polygmap::ros1
