#include "ros/node_adapter.hpp"

#include <algorithm>
#include <cstdio>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <std_msgs/String.h>

#include "io/plan_json.hpp"
#include "ros/offline.hpp"
#include "polygmap/core/error.hpp"
#include "sim/closed_loop.hpp"

namespace polygmap::ros1 {
namespace {

/// A ROS parameter value (XmlRpc) as YAML, for the library's loader.
YAML::Node toYaml(XmlRpc::XmlRpcValue& v, const std::string& where) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return YAML::Node(static_cast<bool>(v));
    case XmlRpc::XmlRpcValue::TypeInt: return YAML::Node(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: return YAML::Node(static_cast<double>(v));
    case XmlRpc::XmlRpcValue::TypeString: return YAML::Node(static_cast<std::string>(v));
    case XmlRpc::XmlRpcValue::TypeArray: {
      YAML::Node n(YAML::NodeType::Sequence);
      for (int i = 0; i < v.size(); ++i) n.push_back(toYaml(v[i], where));
      return n;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      YAML::Node n(YAML::NodeType::Map);
      for (auto& kv : v) n[kv.first] = toYaml(kv.second, where + "." + kv.first);
      return n;
    }
    default: throw InputError(where + ": unsupported parameter type");
  }
}

double wallNow() { return ::ros::WallTime::now().toSec(); }

}  // namespace

Config configFromParams(const ::ros::NodeHandle& pnh) {
  std::vector<std::string> files{defaultConfigPath()};
  XmlRpc::XmlRpcValue v;
  if (pnh.getParam("config_file", v)) {
    if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
      if (!static_cast<std::string>(v).empty()) files.push_back(static_cast<std::string>(v));
    } else if (v.getType() == XmlRpc::XmlRpcValue::TypeArray) {
      for (int i = 0; i < v.size(); ++i) {
        if (v[i].getType() != XmlRpc::XmlRpcValue::TypeString) throw InputError("~config_file: entries must be paths");
        files.push_back(static_cast<std::string>(v[i]));
      }
    } else {
      throw InputError("~config_file: must be a path or a list of paths");
    }
  }
  Config cfg = loadConfig(files);
  XmlRpc::XmlRpcValue over;
  if (pnh.getParam("config", over)) {
    if (over.getType() != XmlRpc::XmlRpcValue::TypeStruct) throw InputError("~config: must be a dictionary of config sections");
    applyConfigYaml(cfg, toYaml(over, "~config"), "rosparam " + pnh.getNamespace() + "/config");
  }
  // perception.threads 0 is the program's choice: on the robot one thread, so that perception
  // leaves the other cores to the controller and the drivers unless the config asks for more.
  if (cfg.perception.threads == 0) cfg.perception.threads = 1;
  return cfg;
}

NodeSettings settingsFromParams(const ::ros::NodeHandle& pnh) {
  NodeSettings s;
  pnh.param("depth_topic", s.depth_topic, s.depth_topic);
  pnh.param("camera_info_topic", s.camera_info_topic, s.camera_info_topic);
  pnh.param("imu_topic", s.imu_topic, s.imu_topic);
  pnh.param("joints_topic", s.joints_topic, s.joints_topic);
  pnh.param("contacts_topic", s.contacts_topic, s.contacts_topic);
  pnh.param("lio_topic", s.lio_topic, s.lio_topic);
  pnh.param("initial_pose_topic", s.initial_pose_topic, s.initial_pose_topic);
  pnh.param("odom_frame", s.odom_frame, s.odom_frame);
  pnh.param("base_frame", s.base_frame, s.base_frame);
  pnh.param("gait", s.gait, s.gait);
  pnh.param("max_steps", s.max_steps, s.max_steps);
  pnh.param("lio_latency", s.lio_latency, s.lio_latency);
  pnh.param("wait_for_initial_pose", s.wait_for_initial_pose, s.wait_for_initial_pose);
  pnh.param("use_config_intrinsics", s.use_config_intrinsics, s.use_config_intrinsics);
  pnh.param("camera_tf_timeout", s.camera_tf_timeout, s.camera_tf_timeout);
  pnh.param("silent_after", s.silent_after, s.silent_after);
  pnh.param("max_wait", s.max_wait, s.max_wait);
  pnh.param("diagnostics_period", s.diagnostics_period, s.diagnostics_period);
  pnh.param("kuavo_swing_waypoints", s.kuavo_swing_waypoints, s.kuavo_swing_waypoints);
  pnh.param("kuavo_msg_version", s.kuavo_msg_version, s.kuavo_msg_version);
  pnh.param("kuavo_max_delay", s.kuavo_max_delay, s.kuavo_max_delay);
  if (!s.kuavo_msg_version.empty()) (void)kuavoMsgVersion(s.kuavo_msg_version, "~kuavo_msg_version");
  if (!(s.kuavo_max_delay > 0.0)) throw InputError("~kuavo_max_delay: must be > 0");
  if (s.gait != "DS" && s.gait != "SS") throw InputError("~gait: must be DS or SS, not '" + s.gait + "'");
  if (s.depth_topic.empty() || s.imu_topic.empty()) throw InputError("~depth_topic, ~imu_topic: must not be empty");
  if (!(s.silent_after > 0.0) || !(s.max_wait > 0.0)) throw InputError("~silent_after, ~max_wait: must be > 0");
  if (!(s.diagnostics_period > 0.0)) throw InputError("~diagnostics_period: must be > 0");
  return s;
}

namespace {
DriverParams driverParams(const NodeSettings& s) {
  DriverParams d;
  d.gait = s.gait;
  d.max_steps = s.max_steps;
  d.merger.silent_after = s.silent_after;
  d.merger.max_wait = s.max_wait;
  d.merger.max_buffered = 10000;
  d.expected = {!s.joints_topic.empty(), !s.contacts_topic.empty(), !s.lio_topic.empty(), true, true};
  return d;
}
}  // namespace

NodeAdapter::NodeAdapter(::ros::NodeHandle nh, ::ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), s_(settingsFromParams(pnh)), cfg_(configFromParams(pnh)), driver_(driverParams(s_)),
      tf_listener_(tf_buffer_) {
  // Check the pipeline parameters now, so a bad config stops the node before it subscribes.
  (void)pipeline::Pipeline(sim::pipelineParams(cfg_));
  if (s_.use_config_intrinsics) intrinsics_ = cfg_.sim.camera.intrinsics;

  driver_.on_odometry = [this](const estimation::Odometry& o) { publishOdometry(o); };
  driver_.on_frame = [this](const FrameOutput& f) { publishFrame(f); };

  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 100);
  markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("map/markers", 5);
  polygons_pub_ = nh_.advertise<std_msgs::String>("map/polygons", 50);
  candidates_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("footholds/candidates", 5);
  eroded_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("footholds/eroded", 5);
  path_pub_ = nh_.advertise<nav_msgs::Path>("plan/path", 50);
  steps_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("plan/footsteps", 5);
  kuavo_pub_ = nh_.advertise<std_msgs::String>("plan/kuavo", 50);
  if (!s_.kuavo_msg_version.empty()) {
    const KuavoMsgVersion v = kuavoMsgVersion(s_.kuavo_msg_version, "~kuavo_msg_version");
    controller_pub_.emplace(nh_, kuavoTopic(v), v, 10);
  }
  diag_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 5);

  // Queues deep enough for seconds of 500 Hz streams: inputs are never dropped by ROS while the
  // callback thread runs perception.
  const auto tcp = ::ros::TransportHints().tcpNoDelay();
  subs_.push_back(nh_.subscribe(s_.depth_topic, 60, &NodeAdapter::onDepth, this, tcp));
  subs_.push_back(nh_.subscribe(s_.camera_info_topic, 10, &NodeAdapter::onCameraInfo, this, tcp));
  subs_.push_back(nh_.subscribe(s_.imu_topic, 5000, &NodeAdapter::onImu, this, tcp));
  if (!s_.joints_topic.empty()) subs_.push_back(nh_.subscribe(s_.joints_topic, 5000, &NodeAdapter::onJoints, this, tcp));
  if (!s_.contacts_topic.empty()) subs_.push_back(nh_.subscribe(s_.contacts_topic, 5000, &NodeAdapter::onContacts, this, tcp));
  if (!s_.lio_topic.empty()) subs_.push_back(nh_.subscribe(s_.lio_topic, 500, &NodeAdapter::onLio, this, tcp));
  if (!s_.initial_pose_topic.empty()) {
    subs_.push_back(nh_.subscribe(s_.initial_pose_topic, 2, &NodeAdapter::onInitialPose, this, tcp));
  }
  tick_timer_ = nh_.createWallTimer(::ros::WallDuration(0.02), &NodeAdapter::tick, this);
  diag_timer_ = nh_.createWallTimer(::ros::WallDuration(s_.diagnostics_period), &NodeAdapter::publishDiagnostics, this);
  last_diag_wall_ = wallNow();
  ROS_INFO("polygmap_node: gait %s, frames %s <- %s, waiting for camera_info%s", s_.gait.c_str(), s_.odom_frame.c_str(),
           s_.base_frame.c_str(), s_.wait_for_initial_pose ? " and initial_pose" : "");
}

template <class F>
void NodeAdapter::guarded(const char* what, F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    ++invalid_;
    ROS_WARN_THROTTLE(1.0, "polygmap_node: %s refused: %s", what, e.what());
  }
}

void NodeAdapter::push(InputEvent e) {
  e.wall = wallNow();
  driver_.push(std::move(e));
  tryStart();
  driver_.process(wallNow());
}

void NodeAdapter::onDepth(const sensor_msgs::ImageConstPtr& m) {
  guarded("depth image", [&] {
    DepthImage d = depthFromMsg(*m);
    if (camera_frame_.empty()) camera_frame_ = m->header.frame_id;
    last_depth_wall_ = wallNow();
    push({d.stamp, Stream::Depth, std::move(d)});
  });
}

void NodeAdapter::onCameraInfo(const sensor_msgs::CameraInfoConstPtr& m) {
  guarded("camera_info", [&] {
    const CameraIntrinsics K = fromMsg(*m);
    if (!camera_info_wall_) camera_info_wall_ = wallNow();
    if (!s_.use_config_intrinsics && !intrinsics_) intrinsics_ = K;
    if (camera_frame_.empty()) camera_frame_ = m->header.frame_id;
    tryStart();
  });
}

void NodeAdapter::onImu(const sensor_msgs::ImuConstPtr& m) {
  guarded("imu", [&] {
    ImuSample s = fromMsg(*m);
    push({s.t, Stream::Imu, s});
  });
}

void NodeAdapter::onJoints(const sensor_msgs::JointStateConstPtr& m) {
  guarded("joint_states", [&] {
    JointSample s = jointsFromMsg(*m);
    push({s.t, Stream::Joints, s});
  });
}

void NodeAdapter::onContacts(const sensor_msgs::JointStateConstPtr& m) {
  guarded("foot_contacts", [&] {
    ContactSample s = contactsFromMsg(*m);
    push({s.t, Stream::Contacts, s});
  });
}

void NodeAdapter::onLio(const nav_msgs::OdometryConstPtr& m) {
  guarded("lio odometry", [&] {
    const double stamp = m->header.stamp.toSec();
    const double arrival = s_.lio_latency >= 0.0 ? stamp + s_.lio_latency : std::max(stamp, ::ros::Time::now().toSec());
    LioSample s = lioFromMsg(*m, arrival);
    push({s.t_arrival, Stream::Lio, s});
  });
}

void NodeAdapter::onInitialPose(const geometry_msgs::PoseStampedConstPtr& m) {
  guarded("initial_pose", [&] {
    const Pose p = fromMsg(m->pose);
    if (!p.isFinite()) throw InputError("initial_pose: not finite");
    if (driver_.started()) {
      ROS_WARN("polygmap_node: initial_pose after the start is ignored");
      return;
    }
    initial_pose_ = p;
    tryStart();
  });
}

void NodeAdapter::tryStart() {
  if (driver_.started() || !intrinsics_ || (s_.wait_for_initial_pose && !initial_pose_)) return;
  pipeline::PipelineParams pp = sim::pipelineParams(cfg_);
  pp.intrinsics = *intrinsics_;
  // The camera extrinsic from tf (base_frame <- optical frame of the images); the config's
  // mount (sim.camera) when tf has none within camera_tf_timeout.
  bool have_tf = false;
  if (!camera_frame_.empty()) {
    try {
      const geometry_msgs::TransformStamped T = tf_buffer_.lookupTransform(s_.base_frame, camera_frame_, ::ros::Time(0));
      pp.T_base_camera = fromMsg(T.transform);
      have_tf = true;
    } catch (const tf2::TransformException&) {
    }
  }
  if (!have_tf) {
    const double since = camera_info_wall_ ? wallNow() - *camera_info_wall_ : 0.0;
    if (since < s_.camera_tf_timeout) return;
    tf_missing_ = true;
    ROS_WARN("polygmap_node: no tf %s <- %s after %.1f s: using the config's camera mount (sim.camera)",
             s_.base_frame.c_str(), camera_frame_.c_str(), since);
  }
  driver_.start(pp, initial_pose_);  // parameters were checked at construction
  ROS_INFO("polygmap_node: started (%dx%d depth, camera extrinsic from %s)", pp.intrinsics.width, pp.intrinsics.height,
           have_tf ? "tf" : "the config");
}

void NodeAdapter::tick(const ::ros::WallTimerEvent&) {
  tryStart();
  driver_.process(wallNow());
}

void NodeAdapter::publishOdometry(const estimation::Odometry& o) {
  const nav_msgs::Odometry m = odometryToMsg(o.t, o.odom_fused, o.v_fused, s_.odom_frame, s_.base_frame);
  odom_pub_.publish(m);
  geometry_msgs::TransformStamped T;
  T.header = m.header;
  T.child_frame_id = s_.base_frame;
  T.transform = toTransformMsg(o.odom_fused);
  tf_broadcaster_.sendTransform(T);
}

void NodeAdapter::publishFrame(const FrameOutput& f) {
  const std::string& fr = s_.odom_frame;
  markers_pub_.publish(polygonMarkers(f.polygons, f.stamp, fr));
  std_msgs::String poly;
  nlohmann::json j = polygonsToJson(f.polygons);
  j["stamp"] = f.stamp;
  j["frame_id"] = fr;
  poly.data = j.dump();
  polygons_pub_.publish(poly);
  candidates_pub_.publish(candidateCloud(f.footholds, f.stamp, fr));
  if (eroded_pub_.getNumSubscribers() > 0) eroded_pub_.publish(erodedCloud(f.footholds, f.stamp, fr));
  path_pub_.publish(planPath(f.plan, f.plan_stamp, fr));
  steps_pub_.publish(footstepMarkers(f.plan, cfg_.robot.foot, f.stamp, fr));
  std_msgs::String kuavo;
  kuavo.data = kuavoPlanMessage(f, s_.kuavo_swing_waypoints, fr);
  kuavo_pub_.publish(kuavo);
  publishToController(f);
  ++frames_published_;
  if (f.plan.ok) ++plans_ok_;
  last_plan_reason_ = f.plan.message();
  if (last_depth_wall_) latency_sum_ += wallNow() - *last_depth_wall_, ++latency_n_;
}

void NodeAdapter::publishToController(const FrameOutput& f) {
  // Only a plan the planner accepted, and only while it is fresh: a failed or stale plan leaves
  // the controller with what it has (its reason is on plan/kuavo and in the diagnostics).
  if (!controller_pub_ || !f.plan.ok || f.plan.steps.empty()) return;
  const double now = ::ros::Time::now().toSec();
  const std::optional<double> delay = kuavoPublishDelay(f.plan_stamp, now, s_.kuavo_max_delay);
  if (!delay) {
    ++kuavo_withheld_;
    ROS_WARN_THROTTLE(1.0, "polygmap_node: plan of %.3f not sent to %s: %.3f s from its start to now (> ~kuavo_max_delay %.2f s; "
                           "clocks of the sensor stamps and of this node differ?)",
                      f.plan_stamp, controller_pub_->publisher().getTopic().c_str(), now - f.plan_stamp, s_.kuavo_max_delay);
    return;
  }
  controller_pub_->publish(kuavoTargets(f.plan, s_.kuavo_swing_waypoints), *delay);
  kuavo_last_delay_ = *delay;
  ++kuavo_sent_;
}

void NodeAdapter::publishDiagnostics(const ::ros::WallTimerEvent&) {
  using diagnostic_msgs::DiagnosticStatus;
  diagnostic_msgs::DiagnosticArray a;
  a.header.stamp = ::ros::Time::now();
  const double now = wallNow(), dt = std::max(1e-6, now - last_diag_wall_);
  const InputMerger::Stats& ms = driver_.merger().stats();
  auto kv = [](DiagnosticStatus& st, const std::string& k, const std::string& v) {
    diagnostic_msgs::KeyValue x;
    x.key = k, x.value = v;
    st.values.push_back(x);
  };
  DiagnosticStatus in;
  in.name = "polygmap: inputs";
  in.hardware_id = "polygmap_node";
  in.level = DiagnosticStatus::OK;
  std::string silent;
  for (int s = 0; s < kNumStreams; ++s) {
    const std::string n = toString(static_cast<Stream>(s));
    kv(in, n + " received", std::to_string(ms.per_stream[s]));
    kv(in, n + " rate (Hz, wall)", std::to_string((ms.per_stream[s] - last_counts_[s]) / dt));
    if (ms.silent[s]) silent += (silent.empty() ? "" : ", ") + n;
    last_counts_[s] = ms.per_stream[s];
  }
  kv(in, "late (older than already fed)", std::to_string(ms.late));
  kv(in, "released by timeout", std::to_string(ms.forced));
  kv(in, "buffered", std::to_string(driver_.merger().buffered()));
  kv(in, "invalid messages", std::to_string(invalid_));
  kv(in, "dropped before start", std::to_string(driver_.droppedBeforeStart()));
  kv(in, "camera tf missing", tf_missing_ ? "yes (config mount used)" : "no");
  if (const pipeline::Pipeline* p = driver_.pipeline()) {
    const pipeline::PipelineStats& st = p->stats();
    kv(in, "refused out of order", std::to_string(st.refused_out_of_order));
    kv(in, "refused invalid", std::to_string(st.refused_invalid));
    kv(in, "frames without pose", std::to_string(st.frames_no_pose));
    kv(in, "frames failed", std::to_string(st.frames_failed));
  }
  if (!silent.empty() || tf_missing_ || !driver_.started()) in.level = DiagnosticStatus::WARN;
  in.message = !driver_.started() ? "waiting for camera_info / tf / initial_pose"
               : silent.empty()   ? "ok"
                                  : "silent: " + silent;
  DiagnosticStatus out;
  out.name = "polygmap: outputs";
  out.hardware_id = "polygmap_node";
  out.level = DiagnosticStatus::OK;
  kv(out, "frames published", std::to_string(frames_published_));
  kv(out, "frame rate (Hz, wall)", std::to_string((frames_published_ - last_frames_) / dt));
  kv(out, "plans ok", std::to_string(plans_ok_));
  kv(out, "last plan", last_plan_reason_);
  if (controller_pub_) {
    kv(out, "controller topic", controller_pub_->publisher().getTopic() + " (" + toString(controller_pub_->version()) + ")");
    kv(out, "plans sent to the controller", std::to_string(kuavo_sent_));
    kv(out, "plans withheld (stale)", std::to_string(kuavo_withheld_));
    kv(out, "last plan delay to publication (ms)", std::to_string(1e3 * kuavo_last_delay_));
  }
  kv(out, "perception threads", std::to_string(cfg_.perception.threads));
  if (const pipeline::Pipeline* p = driver_.pipeline(); p && p->stats().frames_processed > 0) {
    kv(out, "perception mean (ms)", std::to_string(p->stats().perception_ms_total / p->stats().frames_processed));
    // The last frame's cycle by stage (wall, ms), and the last plan's.
    const pipeline::FrameReport& f = p->lastFrame();
    const mapping::MapTimings& m = f.map.timings;
    char b[320];
    std::snprintf(b, sizeof b, "estimation %.3f, self-filter %.3f, perception %.3f, map %.3f (vote %.3f, outline %.3f, rest %.3f)",
                  f.estimation_ms, f.self_filter_ms, f.perception_ms, f.map_ms, m.vote, m.outline,
                  std::max(0.0, f.map_ms - m.vote - m.outline));
    kv(out, "last frame (ms, wall)", b);
    std::snprintf(b, sizeof b, "footholds %.3f, planning %.3f", p->lastPlanTimings().footholds, p->lastPlanTimings().planning);
    kv(out, "last plan (ms, wall)", b);
  }
  if (latency_n_ > 0) kv(out, "frame receipt to outputs mean (ms, wall)", std::to_string(1e3 * latency_sum_ / latency_n_));
  out.message = frames_published_ > 0 ? "publishing" : "no frame processed yet";
  last_frames_ = frames_published_;
  last_diag_wall_ = now;
  a.status = {in, out};
  diag_pub_.publish(a);
}

}  // namespace polygmap::ros1
