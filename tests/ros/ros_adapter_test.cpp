// The ROS adapter's parts without a robot: message conversions round-trip, the input merger's
// order does not depend on the interleaving of the topics, and polygmap_node stops with the
// config loader's one-line error (exit 2) on an invalid parameter (also the controller message's
// version and delay).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include <ros/ros.h>
#include <sensor_msgs/image_encodings.h>

#include "polygmap/core/error.hpp"
#include "ros/conversions.hpp"
#include "ros/input_merger.hpp"
#include "ros_test_support.hpp"

namespace polygmap::ros1 {
namespace {

TEST(RosConversions, SensorMessagesRoundTrip) {
  ImuSample imu;
  imu.t = 12.002, imu.accel = {0.1, -0.2, 9.81}, imu.gyro = {0.01, 0.02, -0.03};
  const ImuSample imu2 = fromMsg(toMsg(imu, "base_link"));
  EXPECT_NEAR(imu2.t, imu.t, 1e-9);
  EXPECT_EQ(imu2.accel, imu.accel);
  EXPECT_EQ(imu2.gyro, imu.gyro);
  EXPECT_FALSE(imu2.has_orientation);  // REP-145: covariance[0] = -1

  JointSample j;
  j.t = 3.5;
  for (int k = 0; k < kNumLegJoints; ++k) j.q[k] = 0.1 * k, j.dq[k] = -0.01 * k;
  sensor_msgs::JointState jm = toMsg(j);
  std::reverse(jm.name.begin(), jm.name.end());  // joints are found by name, not position
  std::reverse(jm.position.begin(), jm.position.end());
  std::reverse(jm.velocity.begin(), jm.velocity.end());
  const JointSample j2 = jointsFromMsg(jm);
  EXPECT_EQ(j2.q, j.q);
  EXPECT_EQ(j2.dq, j.dq);
  jm.name[0] = "elbow";
  EXPECT_THROW(jointsFromMsg(jm), InputError);

  ContactSample c;
  c.t = 1.0, c.in_contact = {true, false};
  EXPECT_EQ(contactsFromMsg(toMsg(c)).in_contact, c.in_contact);

  LioSample l;
  l.t = 2.0, l.t_arrival = 2.05, l.T_world_lidar = Pose::fromXYZYaw(1, 2, 3, 0.4);
  const LioSample l2 = lioFromMsg(lioToMsg(l, "w", "lidar"), 2.05);
  EXPECT_NEAR((l2.T_world_lidar.translation - l.T_world_lidar.translation).norm(), 0.0, 1e-12);
  EXPECT_NEAR(l2.T_world_lidar.rotation.angularDistance(l.T_world_lidar.rotation), 0.0, 1e-12);

  CameraIntrinsics K;
  K.fx = 400, K.fy = 401, K.cx = 300.5, K.cy = 200.5;
  const CameraIntrinsics K2 = fromMsg(toCameraInfoMsg(K, 1.0, "cam"));
  EXPECT_EQ(K2.fx, K.fx);
  EXPECT_EQ(K2.cy, K.cy);
  sensor_msgs::CameraInfo bad = toCameraInfoMsg(K, 1.0, "cam");
  bad.K[0] = 0.0;
  EXPECT_THROW(fromMsg(bad), InputError);
}

TEST(RosConversions, DepthMillimetresAndMetres) {
  DepthImage d;
  d.stamp = 5.0;
  d.depth = cv::Mat1f(4, 6, 0.0f);
  d.depth(1, 2) = 1.234f;
  d.depth(3, 5) = 3.9996f;
  const DepthImage back = depthFromMsg(depthToMsg(d, "cam"));  // 16UC1 mm
  EXPECT_FLOAT_EQ(back.depth(1, 2), 1.234f);
  EXPECT_FLOAT_EQ(back.depth(3, 5), 4.0f);  // rounded to the millimetre
  EXPECT_EQ(back.depth(0, 0), 0.0f);
  EXPECT_NEAR(back.stamp, 5.0, 1e-9);

  sensor_msgs::Image m;
  m.encoding = sensor_msgs::image_encodings::TYPE_32FC1;
  m.width = 2, m.height = 1, m.step = 8;
  m.data.resize(8);
  const float v[2] = {0.5f, 2.25f};
  std::memcpy(m.data.data(), v, 8);
  EXPECT_FLOAT_EQ(depthFromMsg(m).depth(0, 1), 2.25f);
  m.data.resize(4);  // truncated
  EXPECT_THROW(depthFromMsg(m), InputError);
  m.encoding = "rgb8";
  EXPECT_THROW(depthFromMsg(m), InputError);
}

/// 1 s of streams at the sim's rates, in per-stream order.
std::vector<std::vector<InputEvent>> streams() {
  std::vector<std::vector<InputEvent>> s(kNumStreams);
  for (int k = 0; k <= 500; ++k) {
    const double t = k / 500.0;
    JointSample j;
    j.t = t;
    s[0].push_back({t, Stream::Joints, j});
    ContactSample c;
    c.t = t;
    s[1].push_back({t, Stream::Contacts, c});
    ImuSample i;
    i.t = t;
    s[3].push_back({t, Stream::Imu, i});
  }
  for (int k = 0; k <= 20; ++k) {
    LioSample l;
    l.t = k / 20.0, l.t_arrival = l.t + 0.05;
    s[2].push_back({l.t_arrival, Stream::Lio, l});
  }
  for (int k = 0; k <= 30; ++k) {
    DepthImage d;
    d.stamp = k / 30.0;
    s[4].push_back({d.stamp, Stream::Depth, d});
  }
  return s;
}

TEST(RosInputMerger, OrderIsIndependentOfTopicInterleaving) {
  std::vector<std::pair<double, int>> reference;
  for (int trial = 0; trial < 5; ++trial) {
    auto s = streams();
    InputMerger m(InputMerger::Params{0.5, 1e9, 1000000}, {true, true, true, true, true});
    std::mt19937 rng(trial);
    std::vector<size_t> next(kNumStreams, 0);
    std::vector<std::pair<double, int>> order;
    // Random interleaving across streams, FIFO within each (as ROS delivers topics), with
    // streams running up to 0.3 s ahead of each other.
    for (;;) {
      double lag = 1e9;  // the key of the stream furthest behind
      for (int k = 0; k < kNumStreams; ++k) {
        if (next[k] < s[k].size()) lag = std::min(lag, s[k][next[k]].key);
      }
      std::vector<int> open;
      for (int k = 0; k < kNumStreams; ++k) {
        if (next[k] < s[k].size() && s[k][next[k]].key <= lag + 0.3) open.push_back(k);
      }
      if (open.empty()) break;
      const int k = open[rng() % open.size()];
      m.push(s[k][next[k]++]);
      for (const InputEvent& e : m.release(0.0)) order.emplace_back(e.key, static_cast<int>(e.stream));
    }
    for (const InputEvent& e : m.release(0.0, true)) order.emplace_back(e.key, static_cast<int>(e.stream));
    EXPECT_EQ(m.stats().late, 0);
    EXPECT_EQ(m.stats().forced, 0);
    ASSERT_TRUE(std::is_sorted(order.begin(), order.end())) << "trial " << trial;
    if (trial == 0) reference = order;
    EXPECT_EQ(order, reference);
  }
}

TEST(RosInputMerger, SilentStreamStopsBlockingAndLateInputsAreCounted) {
  InputMerger m(InputMerger::Params{0.5, 1e9, 1000000}, {true, true, true, true, true});
  // Only the IMU publishes: the others were never seen; they block until 0.5 s of IMU stamps.
  long released = 0;
  for (int k = 0; k <= 300; ++k) {
    ImuSample i;
    i.t = k / 500.0;
    m.push({i.t, Stream::Imu, i});
    released += static_cast<long>(m.release(0.0).size());
    if (i.t < 0.5 - 1e-9) {
      EXPECT_EQ(released, 0) << "t " << i.t;
    }
  }
  EXPECT_GT(released, 0);
  EXPECT_TRUE(m.stats().silent[static_cast<int>(Stream::Depth)]);
  DepthImage d;
  d.stamp = 0.1;  // older than what was released
  m.push({d.stamp, Stream::Depth, d});
  EXPECT_EQ(m.stats().late, 1);
  // max_wait: a held input goes after that many wall seconds.
  InputMerger w(InputMerger::Params{0.5, 0.2, 1000000}, {true, true, true, true, true});
  ImuSample i;
  i.t = 1.0;
  InputEvent e{1.0, Stream::Imu, i};
  e.wall = 100.0;
  w.push(e);
  InputEvent j{1.0, Stream::Joints, JointSample{}};
  j.wall = 100.0;
  w.push(j);  // joints seen too: both wait for the other expected streams (depth, ...)
  EXPECT_TRUE(w.release(100.1).empty());
  EXPECT_EQ(w.release(100.3).size(), 2u);
  EXPECT_EQ(w.stats().forced, 2);
}

TEST(RosNode, InvalidConfigStopsTheNodeWithTheLoadersError) {
  const std::string dir = std::filesystem::temp_directory_path() / ("polygmap_ros_cfg_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const int port = rostest::setupRosEnv(dir);
  rostest::Child roscore({"/usr/bin/roscore", "-p", std::to_string(port)}, dir + "/roscore.log");
  {
    std::ofstream f(dir + "/bad.yaml");
    f << "planning:\n  max_steps: -7\n";
  }
  const std::string node = rostest::binaryDir() + "/polygmap_node";
  // roscore takes a few seconds: the node waits for the master, then reads its parameters.
  rostest::Child bad({node, "_config_file:=" + dir + "/bad.yaml"}, dir + "/bad.log");
  EXPECT_EQ(bad.wait(60.0), 2) << rostest::readText(dir + "/bad.log");
  const std::string log = rostest::readText(dir + "/bad.log");
  EXPECT_NE(log.find("polygmap_node: error: "), std::string::npos) << log;
  EXPECT_NE(log.find("max_steps"), std::string::npos) << log;
  rostest::Child gait({node, "_gait:=XX"}, dir + "/gait.log");
  EXPECT_EQ(gait.wait(60.0), 2) << rostest::readText(dir + "/gait.log");
  EXPECT_NE(rostest::readText(dir + "/gait.log").find("~gait: must be DS or SS"), std::string::npos);
  // Own node names: private parameters stay on the master after a node exits.
  rostest::Child version({node, "__name:=polygmap_version", "_kuavo_msg_version:=v2"}, dir + "/version.log");
  EXPECT_EQ(version.wait(60.0), 2) << rostest::readText(dir + "/version.log");
  EXPECT_NE(rostest::readText(dir + "/version.log").find("~kuavo_msg_version: must be current, previous or 6d, not 'v2'"),
            std::string::npos)
      << rostest::readText(dir + "/version.log");
  rostest::Child delay({node, "__name:=polygmap_delay", "_kuavo_max_delay:=0"}, dir + "/delay.log");
  EXPECT_EQ(delay.wait(60.0), 2) << rostest::readText(dir + "/delay.log");
  EXPECT_NE(rostest::readText(dir + "/delay.log").find("~kuavo_max_delay: must be > 0"), std::string::npos)
      << rostest::readText(dir + "/delay.log");
  roscore.stop();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace polygmap::ros1
