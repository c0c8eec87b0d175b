// polygmap_sim_bridge: the simulator's sensors on the node's topics, so polygmap_node runs end to
// end without a robot. It runs the scripted walk of a scenario (the motion `polygmap sim record`
// records: the robot does NOT execute the node's plans) in MuJoCo with the same sensor models and
// seeds, and publishes in simulated time:
//   /clock (rosgraph_msgs/Clock, when ~publish_clock), depth/image (16UC1 mm) + depth/camera_info,
//   imu, joint_states, foot_contacts (JointState flags, see ros/conversions.hpp), lio/odometry
//   (published at its arrival time, stamped at measurement time), initial_pose (latched: the true
//   base pose at t = 0), /tf_static base_link -> camera / lidar (the nominal mounts), and
//   ground_truth/base (nav_msgs/Odometry, world frame) for comparison in RViz.
// Parameters (~): scenario (stairs_10), config_file (path or list), duration (s, 0 = the whole
// walk), rate (real-time factor; 0 = as fast as rendering allows), min_subscribers (wait until
// every sensor topic has that many subscribers), publish_clock (true), camera_frame, base_frame.
#include <cmath>
#include <cstdio>
#include <deque>
#include <thread>

#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "io/config.hpp"
#include "polygmap/core/error.hpp"
#include "ros/conversions.hpp"
#include "sim/depth_noise.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/humanoid_body.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/scenario.hpp"
#include "sim/scene.hpp"
#include "sim/scripted_walk.hpp"
#include "sim/sensor_models.hpp"

#ifndef POLYGMAP_SOURCE_DIR
#define POLYGMAP_SOURCE_DIR "."
#endif

namespace polygmap::ros1 {
namespace {

struct BridgeSettings {
  std::string scenario = "stairs_10";
  std::vector<std::string> config_files;
  double duration = 0.0, rate = 1.0;
  int min_subscribers = 0;
  bool publish_clock = true;
  std::string camera_frame = "camera_depth_optical_frame", base_frame = "base_link", world_frame = "world";
};

BridgeSettings settings(const ::ros::NodeHandle& pnh) {
  BridgeSettings b;
  pnh.param("scenario", b.scenario, b.scenario);
  XmlRpc::XmlRpcValue v;
  if (pnh.getParam("config_file", v)) {
    if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
      if (!static_cast<std::string>(v).empty()) b.config_files.push_back(v);
    } else if (v.getType() == XmlRpc::XmlRpcValue::TypeArray) {
      for (int i = 0; i < v.size(); ++i) b.config_files.push_back(static_cast<std::string>(v[i]));
    } else {
      throw InputError("~config_file: must be a path or a list of paths");
    }
  }
  pnh.param("duration", b.duration, b.duration);
  pnh.param("rate", b.rate, b.rate);
  pnh.param("min_subscribers", b.min_subscribers, b.min_subscribers);
  pnh.param("publish_clock", b.publish_clock, b.publish_clock);
  pnh.param("camera_frame", b.camera_frame, b.camera_frame);
  pnh.param("base_frame", b.base_frame, b.base_frame);
  if (!(b.duration >= 0.0) || !std::isfinite(b.duration)) throw InputError("~duration: must be a finite number >= 0");
  if (!(b.rate >= 0.0) || !std::isfinite(b.rate)) throw InputError("~rate: must be >= 0 (0: as fast as possible)");
  return b;
}

/// k-th sample of a stream at `rate` Hz: t = k / rate (no accumulated error, as sim record).
struct Ticker {
  double rate;
  long next = 0;
  Timestamp t() const { return static_cast<double>(next) / rate; }
};

int run() {
  ::ros::NodeHandle nh, pnh("~");
  const BridgeSettings b = settings(pnh);
  const sim::Scenario scenario = sim::loadScenario(b.scenario, std::string(POLYGMAP_SOURCE_DIR) + "/scenarios");
  Config cfg = sim::scenarioConfig(scenario, loadConfig({defaultConfigPath()}));
  for (const auto& f : b.config_files) applyConfigFile(cfg, f);
  const sim::Scene scene = sim::buildScene(scenario);
  const sim::SimParams& sp = cfg.sim;
  const sim::ScriptedWalk walk(scene.surfaces, scene.route, Pose::fromXYZYaw(scenario.start_x, scenario.start_y, 0.0, scenario.start_yaw),
                               sp.walk, cfg.robot);
  const double duration = b.duration > 0.0 ? b.duration : walk.duration();

  const sim::HumanoidBody body(cfg.robot);
  sim::MjcfOptions mo;
  mo.robot_bodies = body.mjcf();
  mo.offwidth = std::max(mo.offwidth, sp.camera.intrinsics.width);
  mo.offheight = std::max(mo.offheight, sp.camera.intrinsics.height);
  sim::MujocoWorld world = sim::MujocoWorld::fromXml(sim::toMjcf(scene, mo));
  sim::DepthRenderer renderer;
  const auto seed = static_cast<std::uint64_t>(sp.seed);
  sim::ImuModel imu(sp.imu, seed);
  sim::EncoderModel encoders(sp.encoders, seed);
  sim::LioModel lio(sp.lio, seed);
  sim::DepthNoiseModel depth_noise(sp.depth_noise, seed * 8 + 1);
  const Pose T_base_cam = sim::cameraMountInBase(sp.camera);
  const Pose T_base_lidar = sim::LioModel::lidarInBase(sp.lio);
  const CameraIntrinsics& K = sp.camera.intrinsics;

  // Deep publisher queues: a slow subscriber must not lose samples (the node orders them).
  ::ros::Publisher clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 100);
  ::ros::Publisher depth_pub = nh.advertise<sensor_msgs::Image>("depth/image", 100);
  ::ros::Publisher info_pub = nh.advertise<sensor_msgs::CameraInfo>("depth/camera_info", 100, true);
  ::ros::Publisher imu_pub = nh.advertise<sensor_msgs::Imu>("imu", 20000);
  ::ros::Publisher joints_pub = nh.advertise<sensor_msgs::JointState>("joint_states", 20000);
  ::ros::Publisher contacts_pub = nh.advertise<sensor_msgs::JointState>("foot_contacts", 20000);
  ::ros::Publisher lio_pub = nh.advertise<nav_msgs::Odometry>("lio/odometry", 2000);
  ::ros::Publisher init_pub = nh.advertise<geometry_msgs::PoseStamped>("initial_pose", 1, true);
  ::ros::Publisher gt_pub = nh.advertise<nav_msgs::Odometry>("ground_truth/base", 2000);
  tf2_ros::StaticTransformBroadcaster statics;

  auto setClock = [&](Timestamp t) {
    if (!b.publish_clock) return;
    rosgraph_msgs::Clock c;
    c.clock = toRosTime(t);
    clock_pub.publish(c);
  };
  setClock(0.0);
  {
    std::vector<geometry_msgs::TransformStamped> tfs;
    for (const auto& [T, child] : {std::pair{T_base_cam, b.camera_frame}, std::pair{T_base_lidar, std::string("lidar")}}) {
      geometry_msgs::TransformStamped x;
      x.header.stamp = toRosTime(0.0);
      x.header.frame_id = b.base_frame;
      x.child_frame_id = child;
      x.transform = toTransformMsg(T);
      tfs.push_back(x);
    }
    statics.sendTransform(tfs);
    geometry_msgs::PoseStamped p;
    p.header.stamp = toRosTime(0.0);
    p.header.frame_id = "odom";
    p.pose = toPoseMsg(walk.at(0.0).T_world_base);
    init_pub.publish(p);
    info_pub.publish(toCameraInfoMsg(K, 0.0, b.camera_frame));
  }
  if (b.min_subscribers > 0) {
    ROS_INFO("polygmap_sim_bridge: waiting for %d subscriber(s) on every sensor topic", b.min_subscribers);
    const std::vector<::ros::Publisher*> sensors{&depth_pub, &info_pub, &imu_pub, &joints_pub, &contacts_pub, &lio_pub, &init_pub};
    for (;;) {
      bool all = true;
      for (const auto* p : sensors) all = all && static_cast<int>(p->getNumSubscribers()) >= b.min_subscribers;
      if (all || !::ros::ok()) break;
      ::ros::WallDuration(0.05).sleep();
    }
    ::ros::WallDuration(0.3).sleep();  // let the latched messages and tf_static reach them
  }
  const size_t n_frames = static_cast<size_t>(std::floor(duration * sp.camera.rate_hz + 1e-9)) + 1;
  ROS_INFO("polygmap_sim_bridge: scenario %s, %.2f s, %zu frames %dx%d at %.0f Hz, rate x%.2f", scenario.name.c_str(),
           duration, n_frames, K.width, K.height, sp.camera.rate_hz, b.rate);

  // The high-rate streams up to t_limit, published in time order; LIO measured at its tick and
  // published once its arrival time has passed.
  Ticker imu_tick{sp.imu.rate_hz}, enc_tick{sp.encoders.rate_hz}, lio_tick{sp.lio.rate_hz};
  std::deque<LioSample> lio_pending;
  auto emitUpTo = [&](Timestamp t_limit) {
    for (;;) {
      const double ti = imu_tick.t(), te = enc_tick.t(), tl = lio_tick.t();
      const double ta = lio_pending.empty() ? INFINITY : lio_pending.front().t_arrival;
      const double t = std::min({ti, te, tl, ta});
      if (t > t_limit) break;
      setClock(t);
      if (te == t) {
        const sim::RobotState s = walk.at(te);
        joints_pub.publish(toMsg(encoders.sample(s)));
        contacts_pub.publish(toMsg(sim::contactSample(s)));
        gt_pub.publish(odometryToMsg(s.t, s.T_world_base, s.v_world, b.world_frame, b.base_frame));
        ++enc_tick.next;
      } else if (ta == t) {
        lio_pub.publish(lioToMsg(lio_pending.front(), "lio_world", "lidar"));
        lio_pending.pop_front();
      } else if (ti == t) {
        imu_pub.publish(toMsg(imu.sample(walk.at(ti)), b.base_frame));
        ++imu_tick.next;
      } else {
        lio_pending.push_back(lio.sample(walk.at(tl)));
        ++lio_tick.next;
      }
    }
  };

  const ::ros::WallTime wall0 = ::ros::WallTime::now();
  DepthImage depth;
  cv::Mat1i labels;
  const auto zmin = static_cast<float>(sp.camera.min_range), zmax = static_cast<float>(sp.camera.max_range);
  for (size_t k = 0; k < n_frames && ::ros::ok(); ++k) {
    const Timestamp t_frame = static_cast<double>(k) / sp.camera.rate_hz;
    if (b.rate > 0.0) {
      const ::ros::WallTime due = wall0 + ::ros::WallDuration(t_frame / b.rate);
      if (due > ::ros::WallTime::now()) (due - ::ros::WallTime::now()).sleep();
    }
    emitUpTo(t_frame);
    const sim::RobotState s = walk.at(t_frame);
    body.apply(world, s.T_world_base, s.q);
    world.forward();
    const Pose T_world_cam = s.T_world_base * T_base_cam * depth_noise.jitter();
    renderer.render(world, T_world_cam, K, zmin, zmax, depth, &labels);
    depth_noise.apply(depth, labels, scene.surfaces, zmin, zmax);
    depth.stamp = t_frame;
    depth_pub.publish(depthToMsg(depth, b.camera_frame));
    info_pub.publish(toCameraInfoMsg(K, t_frame, b.camera_frame));
  }
  // One IMU period past the last frame, so the node has a pose at the last frame's stamp.
  emitUpTo(duration + 2.0 / sp.imu.rate_hz);
  const double wall = (::ros::WallTime::now() - wall0).toSec();
  ROS_INFO("polygmap_sim_bridge: published %zu frames in %.1f s wall (%.1f frames/s)", n_frames, wall, n_frames / wall);
  // Let the subscribers drain the publisher queues before disconnecting (messages still queued
  // when the process exits are lost; a loaded machine needs more than a second).
  ::ros::WallDuration(3.0).sleep();
  return 0;
}

}  // namespace
}  // namespace polygmap::ros1

int main(int argc, char** argv) {
  ::ros::init(argc, argv, "polygmap_sim_bridge");
  try {
    return polygmap::ros1::run();
  } catch (const polygmap::InputError& e) {
    std::fprintf(stderr, "polygmap_sim_bridge: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polygmap_sim_bridge: internal error: %s\n", e.what());
    return 1;
  }
}
