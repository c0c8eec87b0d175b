// The ROS 1 integration test: a private roscore on a free port, polygmap_sim_bridge (3 s of the
// stairs_10 scripted walk) and polygmap_node; this process subscribes to every sensor topic (and
// records them in a bag) and to the node's outputs. It checks that
//  - polygons and plans arrive for every frame, at >= 20 Hz measured on the message stamps
//    (simulated time: wall-clock rates depend on the machine's load and are only printed);
//  - each frame's published map polygons and plan equal what the library computes on the same
//    inputs (the recorded messages through the same conversions, PipelineDriver offline);
//  - `polygmap replay` on the recorded bag gives the node's last plan;
//  - every ok plan reaches a subscriber built from KUAVO's message definitions (ros/kuavo_msgs)
//    on the controller's topic /humanoid_mpc_foot_pose_target_trajectories: roscpp's handshake
//    carries MD5 1ead1f233650869a3c090250fbdd7b77, the literal in the controller that reads the
//    topic (LejuRobotics/kuavo-ros-opensource, commit 0330875fa4f499f3f9003362017d671ea0d9c0fb,
//    installed/lib/libhumanoid_interface.so), and its footsteps are the library's plan (times
//    from publication: the plan's times less one delay per message); `rostopic echo` prints it
//    by field name;
// and stops everything it started (process groups, also on failure).
#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <nlohmann/json.hpp>

#include "io/config.hpp"
#include "io/plan_json.hpp"
#include "ros/bag_io.hpp"
#include "ros/kuavo_msg.hpp"
#include "ros/offline.hpp"
#include "sim/closed_loop.hpp"
#include "ros_test_support.hpp"

namespace polygmap {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kDuration = 3.0;    // simulated seconds of the walk
constexpr double kCameraHz = 30.0;   // sim.camera.rate_hz default
constexpr double kLioLatency = 0.05; // sim.lio.latency default: the node's ~lio_latency

struct Recorder {
  std::mutex mu;
  rosbag::Bag bag;
  std::vector<json> polygons, plans;
  std::vector<double> poly_wall, plan_wall;
  long paths = 0, markers = 0, candidates = 0, odom = 0, depth = 0;
  std::map<std::string, std::string> diag;
  std::vector<kuavo_msgs::footPoseTargetTrajectories> controller;  ///< what the robot's controller would receive
  std::string controller_md5, controller_type;                     ///< from the connection header

  template <class M>
  void record(const std::string& topic, const M& m, const ros::Time& t) {
    std::lock_guard<std::mutex> l(mu);
    bag.write(topic, t.isZero() ? ros::Time(1e-9) : t, m);
  }
};

double wallNow() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

TEST(RosIntegration, SimBridgeAndNodeMatchTheLibraryAtCameraRateAndTheBagReplays) {
  const std::string dir = std::filesystem::temp_directory_path() / ("polygmap_ros_it_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const int port = rostest::setupRosEnv(dir);
  rostest::Child roscore({"/usr/bin/roscore", "-p", std::to_string(port)}, dir + "/roscore.log");

  int argc = 0;
  ros::init(argc, nullptr, "polygmap_integration_test", ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
  const auto t_master = Clock::now() + std::chrono::seconds(30);
  while (!ros::master::check() && Clock::now() < t_master) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(ros::master::check()) << "roscore did not come up on port " << port << ":\n" << rostest::readText(dir + "/roscore.log");
  ros::param::set("/use_sim_time", true);

  Recorder rec;
  const std::string bag_path = dir + "/run.bag";
  rec.bag.open(bag_path, rosbag::bagmode::Write);
  ros::NodeHandle nh;
  std::vector<ros::Subscriber> subs;
  auto input = [&](const std::string& topic, uint32_t q, auto* tag) {
    using M = std::remove_pointer_t<decltype(tag)>;
    subs.push_back(nh.subscribe<M>(topic, q, boost::function<void(const boost::shared_ptr<const M>&)>(
                                                 [&rec, topic](const boost::shared_ptr<const M>& m) {
                                                   if constexpr (std::is_same_v<M, sensor_msgs::Image>) ++rec.depth;
                                                   rec.record("/" + topic, *m, m->header.stamp);
                                                 })));
  };
  input("depth/image", 1000, static_cast<sensor_msgs::Image*>(nullptr));
  input("depth/camera_info", 1000, static_cast<sensor_msgs::CameraInfo*>(nullptr));
  input("imu", 20000, static_cast<sensor_msgs::Imu*>(nullptr));
  input("joint_states", 20000, static_cast<sensor_msgs::JointState*>(nullptr));
  input("foot_contacts", 20000, static_cast<sensor_msgs::JointState*>(nullptr));
  input("lio/odometry", 2000, static_cast<nav_msgs::Odometry*>(nullptr));
  input("initial_pose", 10, static_cast<geometry_msgs::PoseStamped*>(nullptr));
  subs.push_back(nh.subscribe<tf2_msgs::TFMessage>("/tf_static", 10, boost::function<void(const tf2_msgs::TFMessageConstPtr&)>(
                                                                      [&](const tf2_msgs::TFMessageConstPtr& m) { rec.record("/tf_static", *m, ros::Time(1e-9)); })));
  const size_t first_output = subs.size();  // the node's outputs from here on
  auto jsonTopic = [&](const std::string& topic, std::vector<json>& out, std::vector<double>& wall) {
    subs.push_back(nh.subscribe<std_msgs::String>(topic, 1000, boost::function<void(const std_msgs::StringConstPtr&)>(
                                                                   [&, topic](const std_msgs::StringConstPtr& m) {
                                                                     std::lock_guard<std::mutex> l(rec.mu);
                                                                     out.push_back(json::parse(m->data));
                                                                     wall.push_back(wallNow());
                                                                     rec.bag.write("/" + topic, ros::Time(out.back()["stamp"].get<double>() + 1e-9), *m);
                                                                   })));
  };
  jsonTopic("map/polygons", rec.polygons, rec.poly_wall);
  jsonTopic("plan/kuavo", rec.plans, rec.plan_wall);
  auto counter = [&](const std::string& topic, long& n, auto* tag) {
    using M = std::remove_pointer_t<decltype(tag)>;
    subs.push_back(nh.subscribe<M>(topic, 1000, boost::function<void(const boost::shared_ptr<const M>&)>(
                                                    [&rec, &n](const boost::shared_ptr<const M>&) {
                                                      std::lock_guard<std::mutex> l(rec.mu);
                                                      ++n;
                                                    })));
  };
  using KuavoEvent = ros::MessageEvent<const kuavo_msgs::footPoseTargetTrajectories>;
  subs.push_back(nh.subscribe<kuavo_msgs::footPoseTargetTrajectories>(
      "/humanoid_mpc_foot_pose_target_trajectories", 1000, boost::function<void(const KuavoEvent&)>([&](const KuavoEvent& e) {
        std::lock_guard<std::mutex> l(rec.mu);
        rec.controller.push_back(*e.getConstMessage());
        rec.controller_md5 = e.getConnectionHeader().at("md5sum");
        rec.controller_type = e.getConnectionHeader().at("type");
      })));
  counter("plan/path", rec.paths, static_cast<nav_msgs::Path*>(nullptr));
  counter("map/markers", rec.markers, static_cast<visualization_msgs::MarkerArray*>(nullptr));
  counter("footholds/candidates", rec.candidates, static_cast<sensor_msgs::PointCloud2*>(nullptr));
  counter("odom", rec.odom, static_cast<nav_msgs::Odometry*>(nullptr));
  subs.push_back(nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 10, boost::function<void(const diagnostic_msgs::DiagnosticArrayConstPtr&)>([&](const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
        std::lock_guard<std::mutex> l(rec.mu);
        for (const auto& st : m->status)
          for (const auto& kv : st.values) rec.diag[kv.key] = kv.value;
      })));
  ros::AsyncSpinner spinner(1);
  spinner.start();

  const std::string bin = rostest::binaryDir();
  // max_wait 10 s: on a loaded machine the merger must never release by wall-clock timeout (that
  // would reorder inputs); the stamp-based rules alone order them. kuavo_max_delay 1000 s: a
  // starved node lags the bridge's clock by seconds, and every ok plan is to be compared here.
  rostest::Child node({bin + "/polygmap_node", "_lio_latency:=" + std::to_string(kLioLatency), "_wait_for_initial_pose:=true",
                       "_max_wait:=10.0", "_camera_tf_timeout:=20.0", "_diagnostics_period:=0.5", "_kuavo_max_delay:=1000"},
                      dir + "/node.log");
  // rostopic, as a KUAVO owner would look at the controller's topic: the generated Python module
  // and the package's manifest (rospack must find kuavo_msgs).
  ::setenv("PYTHONPATH", (bin + "/ros_python").c_str(), 1);
  ::setenv("ROS_PACKAGE_PATH", (bin + "/ros_msgs/share").c_str(), 1);
  rostest::Child echo({"/usr/bin/rostopic", "echo", "-n", "1", "/humanoid_mpc_foot_pose_target_trajectories"}, dir + "/echo.log");
  // Every output of the node connected to this test before any frame flows: ROS drops what is
  // published to a subscriber whose connection is still being set up, and on a loaded machine
  // took long enough to lose the first 13 of 91 plan/path messages (seen in CI).
  for (auto end = Clock::now() + std::chrono::seconds(30); Clock::now() < end;) {
    if (std::all_of(subs.begin() + static_cast<long>(first_output), subs.end(),
                    [](const ros::Subscriber& sub) { return sub.getNumPublishers() > 0; })) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const double wall0 = wallNow();
  rostest::Child bridge({bin + "/polygmap_sim_bridge", "_duration:=" + std::to_string(kDuration), "_rate:=1.0",
                         "_min_subscribers:=2"},
                        dir + "/bridge.log");
  const int bridge_rc = bridge.wait(120.0);
  ASSERT_EQ(bridge_rc, 0) << rostest::readText(dir + "/bridge.log");
  const size_t n_frames = static_cast<size_t>(std::floor(kDuration * kCameraHz + 1e-9)) + 1;
  // Wait for the node to publish every frame (it may lag the bridge on a loaded machine).
  for (auto end = Clock::now() + std::chrono::seconds(60); Clock::now() < end;) {
    {
      std::lock_guard<std::mutex> l(rec.mu);
      if (rec.polygons.size() >= n_frames && rec.plans.size() >= n_frames) break;
    }
    ASSERT_TRUE(node.running()) << "polygmap_node exited:\n" << rostest::readText(dir + "/node.log");
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // a diagnostics message after the last frame
  const int echo_rc = echo.wait(30.0);
  spinner.stop();
  const double wall_total = wallNow() - wall0;
  node.stop();
  {
    std::lock_guard<std::mutex> l(rec.mu);
    rec.bag.close();
  }
  ASSERT_EQ(rec.depth, static_cast<long>(n_frames));

  // --- rates: every frame gives polygons and a plan; >= 20 Hz over the message stamps --------
  ASSERT_EQ(rec.polygons.size(), n_frames) << rostest::readText(dir + "/node.log");
  ASSERT_EQ(rec.plans.size(), n_frames);
  EXPECT_EQ(rec.paths, static_cast<long>(n_frames));
  EXPECT_EQ(rec.markers, static_cast<long>(n_frames));
  EXPECT_EQ(rec.candidates, static_cast<long>(n_frames));
  EXPECT_GT(rec.odom, static_cast<long>(kDuration * 400));
  auto stampRate = [](const std::vector<json>& v) {
    for (size_t i = 1; i < v.size(); ++i) EXPECT_GT(v[i]["stamp"].get<double>(), v[i - 1]["stamp"].get<double>());
    return (v.size() - 1) / (v.back()["stamp"].get<double>() - v.front()["stamp"].get<double>());
  };
  const double poly_hz = stampRate(rec.polygons), plan_hz = stampRate(rec.plans);
  EXPECT_GE(poly_hz, 20.0);
  EXPECT_GE(plan_hz, 20.0);
  const double poly_wall_hz = (rec.poly_wall.size() - 1) / (rec.poly_wall.back() - rec.poly_wall.front());
  std::printf("[ rates    ] polygons %.1f Hz, plans %.1f Hz (message stamps); %.1f Hz wall; %zu frames; run %.1f s wall\n",
              poly_hz, plan_hz, poly_wall_hz, n_frames, wall_total);
  EXPECT_EQ(rec.diag["camera tf missing"], "no");
  EXPECT_EQ(rec.diag["released by timeout"], "0");
  EXPECT_EQ(rec.diag["late (older than already fed)"], "0");
  EXPECT_EQ(rec.diag["invalid messages"], "0");
  // perception.threads 0 (the default) is one thread on the robot: the other cores stay free.
  EXPECT_EQ(rec.diag["perception threads"], "1");
  std::printf("[ node     ] perception mean %s ms, frame receipt to outputs %s ms (wall)\n",
              rec.diag["perception mean (ms)"].c_str(), rec.diag["frame receipt to outputs mean (ms, wall)"].c_str());

  // --- equality with the library on the same inputs ------------------------------------------
  const Config cfg = loadConfig({defaultConfigPath()});
  std::vector<ros1::FrameOutput> ref;
  {
    ros1::NodeSettings settings;
    settings.lio_latency = kLioLatency;
    ros1::BagInputs in = ros1::readBag(bag_path, settings);
    ASSERT_TRUE(in.intrinsics);
    ASSERT_TRUE(in.T_base_camera);
    ASSERT_TRUE(in.initial_pose);
    EXPECT_EQ(in.invalid, 0);
    pipeline::PipelineParams pp = sim::pipelineParams(cfg);
    pp.intrinsics = *in.intrinsics;
    pp.T_base_camera = *in.T_base_camera;
    ros1::runOffline(std::move(in.events), pp, in.initial_pose, ros1::DriverParams(),
                     [&](const ros1::FrameOutput& f) { ref.push_back(f); });
  }
  ASSERT_EQ(ref.size(), n_frames);
  for (size_t i = 0; i < n_frames; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    ASSERT_EQ(ref[i].stamp, rec.polygons[i]["stamp"].get<double>());
    EXPECT_EQ(polygonsToJson(ref[i].polygons)["polygons"], rec.polygons[i]["polygons"]);
    EXPECT_EQ(json::parse(ros1::kuavoPlanMessage(ref[i], false, "odom")), rec.plans[i]);
  }
  long ok = 0;
  size_t max_polygons = 0;
  for (const json& p : rec.plans) ok += p["ok"].get<bool>() ? 1 : 0;
  for (const json& p : rec.polygons) max_polygons = std::max(max_polygons, p["polygons"].size());
  std::printf("[ outputs  ] %ld of %zu plans ok, up to %zu map polygons; last plan: %s\n", ok, n_frames, max_polygons,
              rec.plans.back()["ok"].get<bool>() ? "ok" : rec.plans.back()["reason"].get<std::string>().c_str());
  EXPECT_GT(max_polygons, 0u) << "the map stayed empty";

  // --- the controller's message: every ok plan, MD5 as the robot's, footsteps as the library's ---
  EXPECT_EQ(rec.controller_md5, "1ead1f233650869a3c090250fbdd7b77");
  EXPECT_EQ(rec.controller_type, "kuavo_msgs/footPoseTargetTrajectories");
  std::vector<const ros1::FrameOutput*> sent;
  for (const auto& f : ref)
    if (f.plan.ok && !f.plan.steps.empty()) sent.push_back(&f);
  ASSERT_GT(sent.size(), 0u) << "no ok plan to send";
  ASSERT_EQ(rec.controller.size(), sent.size());
  double max_delay = 0.0;
  for (size_t i = 0; i < sent.size(); ++i) {
    SCOPED_TRACE("controller message " + std::to_string(i) + " (frame " + std::to_string(sent[i]->stamp) + ")");
    const KuavoTargets want = kuavoTargets(sent[i]->plan, false);
    const KuavoTargets got = ros1::targetsFromMsg(rec.controller[i]);
    EXPECT_EQ(got.foot_index, want.foot_index);
    EXPECT_EQ(got.foot_pose, want.foot_pose);
    EXPECT_EQ(got.torso_pose, want.torso_pose);
    EXPECT_EQ(got.swing_height, want.swing_height);
    EXPECT_EQ(got.swing_waypoints, want.swing_waypoints);  // one empty list per target (~kuavo_swing_waypoints false)
    ASSERT_EQ(got.time.size(), want.time.size());
    const double delay = want.time[0] - got.time[0];  // plan start to publication, sim s
    EXPECT_GE(delay, 0.0);
    for (size_t e = 0; e < got.time.size(); ++e) EXPECT_NEAR(want.time[e] - got.time[e], delay, 1e-9);
    max_delay = std::max(max_delay, delay);
  }
  std::printf("[ kuavo    ] %zu ok plans sent to the controller's topic, MD5 %s; plan start to publication <= %.3f s (sim)\n",
              rec.controller.size(), rec.controller_md5.c_str(), max_delay);
  EXPECT_EQ(rec.diag["plans sent to the controller"], std::to_string(sent.size()));
  EXPECT_EQ(rec.diag["plans withheld (stale)"], "0");
  ASSERT_EQ(echo_rc, 0) << rostest::readText(dir + "/echo.log");
  const std::string echoed = rostest::readText(dir + "/echo.log");
  for (const char* field : {"timeTrajectory:", "footIndexTrajectory:", "footPoseTrajectory:", "footPose:", "torsoPose:",
                            "additionalFootPoseTrajectory:", "swingHeightTrajectory:"}) {
    EXPECT_NE(echoed.find(field), std::string::npos) << field << " not in rostopic's output:\n" << echoed;
  }

  // --- `polygmap replay` on the recorded bag gives the node's last plan -----------------------
  const std::string out = dir + "/replayed.json";
  rostest::Child replay({POLYGMAP_BINARY, "replay", bag_path, "--lio-latency", std::to_string(kLioLatency), "--out", out},
                        dir + "/replay.log");
  ASSERT_EQ(replay.wait(120.0), 0) << rostest::readText(dir + "/replay.log");
  EXPECT_EQ(json::parse(rostest::readText(out)), rec.plans.back()) << rostest::readText(dir + "/replay.log");

  ros::shutdown();
  roscore.stop();
  if (!HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace polygmap
