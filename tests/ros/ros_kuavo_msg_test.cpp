// KUAVO's footstep messages as generated from ros/kuavo_msgs (ros/kuavo_msg.hpp): their MD5 sums
// against the literals the robot's own controllers carry, the wire bytes against the definition,
// the previous version as the current one without its last field, the conversions both ways,
// the publication delay rule, the bag `polygmap plan --format kuavo-bag` writes, and bad input.
//
// Published MD5 literals (each the string in the controller library that subscribes to the
// topic, installed/lib/libhumanoid_interface.so, next to the type name):
//  - kuavo_msgs/footPoseTargetTrajectories, current: 1ead1f233650869a3c090250fbdd7b77 in
//    LejuRobotics/kuavo-ros-opensource, commit 0330875fa4f499f3f9003362017d671ea0d9c0fb (main);
//  - the previous version (no swingHeightTrajectory): 69f7e48d9a18b5c4756f9577aeefff25 in
//    wine3603/Polygmap (the paper's robot tree), commit 5e1444731143f7d5519d78b1c9e3886bc5729d09;
//  - kuavo_msgs/footPose6DTargetTrajectories: 0d3083075c75f61a03150e42af0846c2 in
//    LejuRobotics/kuavo-ros-opensource, commit 81bf978c9fd7bb00063c9db07eefd82e255aa4d6 (dev);
//  - kuavo_msgs/footPose: b0acb7ad1ed1ee5a0a630b91b650f49a in the generated Lisp/JavaScript
//    modules of xn811/kuavo-ros-opensource-1.3.3, commit e225bda9d9e5926447bc175613329fe96ca60ed4
//    (install/share/common-lisp/ros/kuavo_msgs/msg/footPose.lisp).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "polygmap/core/error.hpp"
#include "ros/kuavo_msg.hpp"
#include "ros/offline.hpp"
#include "../planning/stair_polygons.hpp"

namespace polygmap {
namespace {

using namespace ros1;
namespace mt = ::ros::message_traits;

template <class M>
std::vector<uint8_t> bytes(const M& m) {
  std::vector<uint8_t> b(::ros::serialization::serializationLength(m));
  ::ros::serialization::OStream s(b.data(), static_cast<uint32_t>(b.size()));
  ::ros::serialization::serialize(s, m);
  return b;
}

// Little-endian wire pieces, as ROS 1 lays them out.
void u32(std::vector<uint8_t>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void f64(std::vector<uint8_t>& b, double v) {
  uint64_t u;
  std::memcpy(&u, &v, 8);
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<uint8_t>(u >> (8 * i)));
}

planning::Plan stairPlan() {
  planning::PlanningParams pp;
  pp.gait = "DS";
  planning::TorsoPose t;
  t.position = {-0.17, 0.0, 0.72};
  return planning::FootstepPlanner(pp, HumanoidDimensions()).plan(test::stairPolygons(test::Stairs()), t);
}

void expectEqualTargets(const KuavoTargets& a, const KuavoTargets& b, bool with_swing_height) {
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.foot_index, b.foot_index);
  EXPECT_EQ(a.foot_pose, b.foot_pose);
  EXPECT_EQ(a.torso_pose, b.torso_pose);
  EXPECT_EQ(a.swing_waypoints, b.swing_waypoints);
  if (with_swing_height) {
    EXPECT_EQ(a.swing_height, b.swing_height);
  }
}

TEST(KuavoMsg, Md5SumsAreTheRobotsPublishedOnes) {
  EXPECT_STREQ(mt::md5sum<kuavo_msgs::footPoseTargetTrajectories>(), "1ead1f233650869a3c090250fbdd7b77");
  EXPECT_STREQ(mt::md5sum<KuavoPreviousTargets>(), "69f7e48d9a18b5c4756f9577aeefff25");
  EXPECT_STREQ(mt::md5sum<kuavo_msgs::footPose6DTargetTrajectories>(), "0d3083075c75f61a03150e42af0846c2");
  EXPECT_STREQ(mt::md5sum<kuavo_msgs::footPose>(), "b0acb7ad1ed1ee5a0a630b91b650f49a");
  // The previous version carries the robot's type name and package on the wire.
  EXPECT_STREQ(mt::datatype<KuavoPreviousTargets>(), "kuavo_msgs/footPoseTargetTrajectories");
  EXPECT_STREQ(mt::datatype<kuavo_msgs::footPoseTargetTrajectories>(), "kuavo_msgs/footPoseTargetTrajectories");
  EXPECT_STREQ(mt::datatype<kuavo_msgs::footPose6DTargetTrajectories>(), "kuavo_msgs/footPose6DTargetTrajectories");
  const std::string def = mt::definition<KuavoPreviousTargets>();
  EXPECT_NE(def.find("MSG: kuavo_msgs/footPose\n"), std::string::npos) << def;
  EXPECT_NE(def.find("MSG: kuavo_msgs/footPoses\n"), std::string::npos) << def;
  EXPECT_EQ(def.find("kuavo_msgs_previous"), std::string::npos) << def;
  EXPECT_EQ(def.find("float64[]    swingHeightTrajectory"), std::string::npos) << def;  // the field, not the comment
}

TEST(KuavoMsg, WireBytesFollowTheDefinition) {
  // One double-support entry and one swing entry with two waypoints, written out field by field.
  KuavoTargets k;
  k.time = {0.6, 0.8};
  k.foot_index = {1, 2};
  k.foot_pose = {{0.28, -0.1, 0.13, 0.05}, {0.28, -0.1, 0.13, 0.05}};
  k.torso_pose = {{0.1, 0.0, 0.85, 0.0}, {0.2, 0.0, 0.85, 0.01}};
  k.swing_waypoints = {{{0.0, -0.1, 0.0, 0.0}, {0.28, -0.1, 0.13, 0.05}}, {}};
  k.swing_height = {0.07, 0.0};
  const double delay = 0.25;
  std::vector<uint8_t> want;
  u32(want, 2);
  for (double t : k.time) f64(want, t - delay);
  u32(want, 2);
  for (int i : k.foot_index) u32(want, static_cast<uint32_t>(i));
  u32(want, 2);
  for (size_t i = 0; i < 2; ++i) {
    for (double v : k.foot_pose[i]) f64(want, v);
    for (double v : k.torso_pose[i]) f64(want, v);
  }
  u32(want, 2);
  for (const auto& w : k.swing_waypoints) {
    u32(want, static_cast<uint32_t>(w.size()));
    for (const KuavoPose& q : w) {
      for (double v : q) f64(want, v);
      for (int j = 0; j < 4; ++j) f64(want, 0.0);  // a waypoint's torsoPose is not used
    }
  }
  const std::vector<uint8_t> previous = bytes(toPreviousMsg(k, delay));
  EXPECT_EQ(previous, want);
  // The generated previous type gives the same bytes as its wrapper.
  EXPECT_EQ(bytes(toPreviousMsg(k, delay).msg), want);
  // The current version: the previous one's bytes, then swingHeightTrajectory.
  u32(want, 2);
  for (double h : k.swing_height) f64(want, h);
  EXPECT_EQ(bytes(toCurrentMsg(k, delay)), want);
}

TEST(KuavoMsg, ConversionsCarryThePlanBothWays) {
  const planning::Plan p = stairPlan();
  ASSERT_TRUE(p.ok) << p.message();
  for (bool waypoints : {false, true}) {
    const KuavoTargets k = kuavoTargets(p, waypoints);
    ASSERT_GT(k.size(), 4u);
    expectEqualTargets(targetsFromMsg(toCurrentMsg(k)), k, true);
    expectEqualTargets(targetsFromMsg(toPreviousMsg(k)), k, false);
    expectEqualTargets(targetsFromMsg(toSixDMsg(k)), k, true);
    EXPECT_TRUE(targetsFromMsg(toPreviousMsg(k)).swing_height.empty());
    // One waypoint list per target, empty where there are none.
    EXPECT_EQ(toCurrentMsg(k).additionalFootPoseTrajectory.size(), k.size());
  }
  // Times are shifted by the delay; the 6-D poses are level.
  const KuavoTargets k = kuavoTargets(p, false);
  const auto m = toCurrentMsg(k, 0.04);
  for (size_t i = 0; i < k.size(); ++i) EXPECT_DOUBLE_EQ(m.timeTrajectory[i], k.time[i] - 0.04);
  const auto m6 = toSixDMsg(k, 0.0);
  EXPECT_EQ(m6.insertTime, 0.0);
  for (const auto& q : m6.footPoseTrajectory) {
    EXPECT_EQ(q.footPose6D[4], 0.0);
    EXPECT_EQ(q.footPose6D[5], 0.0);
    EXPECT_EQ(q.torsoPose6D[4], 0.0);
  }
  // A message whose arrays disagree is refused.
  auto bad = toCurrentMsg(k);
  bad.footIndexTrajectory.pop_back();
  EXPECT_THROW(targetsFromMsg(bad), InputError);
  auto bad6 = toSixDMsg(k);
  bad6.swingHeightTrajectory.push_back(0.1);
  EXPECT_THROW(targetsFromMsg(bad6), InputError);
}

TEST(KuavoMsg, PublicationDelayAndVersionNames) {
  EXPECT_NEAR(*kuavoPublishDelay(10.0, 10.03, 0.5), 0.03, 1e-12);
  EXPECT_DOUBLE_EQ(*kuavoPublishDelay(10.0, 9.99, 0.5), 0.0);  // the clock slightly behind the stamps
  EXPECT_FALSE(kuavoPublishDelay(10.0, 10.6, 0.5));           // stale
  EXPECT_FALSE(kuavoPublishDelay(10.0, 1.7e9, 0.5));          // sensor stamps and wall clock
  EXPECT_FALSE(kuavoPublishDelay(std::nan(""), 10.0, 0.5));
  EXPECT_EQ(kuavoMsgVersion("current", "x"), KuavoMsgVersion::Current);
  EXPECT_EQ(kuavoMsgVersion("previous", "x"), KuavoMsgVersion::Previous);
  EXPECT_EQ(kuavoMsgVersion("6d", "x"), KuavoMsgVersion::SixD);
  try {
    kuavoMsgVersion("v2", "~kuavo_msg_version");
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "~kuavo_msg_version: must be current, previous or 6d, not 'v2'");
  }
  EXPECT_STREQ(kuavoTopic(KuavoMsgVersion::Current), "/humanoid_mpc_foot_pose_target_trajectories");
  EXPECT_STREQ(kuavoTopic(KuavoMsgVersion::Previous), "/humanoid_mpc_foot_pose_target_trajectories");
  EXPECT_STREQ(kuavoTopic(KuavoMsgVersion::SixD), "/humanoid_mpc_foot_pose_6d_target_trajectories");
}

TEST(KuavoMsg, PlanBagHoldsTheMessageOnTheControllersTopic) {
  const planning::Plan p = stairPlan();
  ASSERT_TRUE(p.ok);
  const std::string path = ::testing::TempDir() + "/kuavo_plan_" + std::to_string(::getpid()) + ".bag";
  struct Case {
    const char* version;
    const char* md5;
  };
  for (const Case& c : {Case{"current", "1ead1f233650869a3c090250fbdd7b77"}, Case{"previous", "69f7e48d9a18b5c4756f9577aeefff25"},
                        Case{"6d", "0d3083075c75f61a03150e42af0846c2"}}) {
    SCOPED_TRACE(c.version);
    const std::string topic = writeKuavoPlanBag(p, path, c.version, true);
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    rosbag::View view(bag);
    ASSERT_EQ(view.size(), 1u);
    const rosbag::MessageInstance m = *view.begin();  // a copy: the iterator owns what it points to
    EXPECT_EQ(m.getTopic(), topic);
    EXPECT_EQ(m.getMD5Sum(), c.md5);
    const KuavoTargets want = kuavoTargets(p, true);
    if (std::string(c.version) == "current") {
      EXPECT_EQ(m.getDataType(), "kuavo_msgs/footPoseTargetTrajectories");
      const auto msg = m.instantiate<kuavo_msgs::footPoseTargetTrajectories>();
      ASSERT_TRUE(msg);
      expectEqualTargets(targetsFromMsg(*msg), want, true);
    } else if (std::string(c.version) == "previous") {
      EXPECT_EQ(m.getDataType(), "kuavo_msgs/footPoseTargetTrajectories");
      EXPECT_EQ(m.getMessageDefinition(), mt::definition<KuavoPreviousTargets>());
      const auto msg = m.instantiate<KuavoPreviousTargets>();
      ASSERT_TRUE(msg);
      expectEqualTargets(targetsFromMsg(*msg), want, false);
    } else {
      EXPECT_EQ(m.getDataType(), "kuavo_msgs/footPose6DTargetTrajectories");
      const auto msg = m.instantiate<kuavo_msgs::footPose6DTargetTrajectories>();
      ASSERT_TRUE(msg);
      expectEqualTargets(targetsFromMsg(*msg), want, true);
    }
  }
  std::filesystem::remove(path);
  // A plan that failed is not written.
  planning::Plan failed = p;
  failed.ok = false;
  failed.reason = "step too narrow";
  EXPECT_THROW(writeKuavoPlanBag(failed, path, "current", false), InputError);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_THROW(writeKuavoPlanBag(p, path, "v9", false), InputError);
  EXPECT_THROW(writeKuavoPlanBag(p, "/nonexistent/dir/plan.bag", "current", false), InputError);
}

}  // namespace
}  // namespace polygmap
