// End to end, as a KUAVO owner of the previous controller generation (the paper's robot) would
// use it: `polygmap plan --format kuavo-bag --kuavo-msg previous` writes the plan of a stair map
// into a bag, `rosbag play` sends it over a private roscore onto
// /humanoid_mpc_foot_pose_target_trajectories, and
//  - a roscpp subscriber built from the previous definition (ros/kuavo_msgs/previous) accepts the
//    connection: the handshake's MD5 is 69f7e48d9a18b5c4756f9577aeefff25, the literal in that
//    robot's controller (wine3603/Polygmap, commit 5e1444731143f7d5519d78b1c9e3886bc5729d09,
//    installed/lib/libhumanoid_interface.so), and the type name is the robot's;
//  - the footsteps it receives are the plan `polygmap plan` writes as JSON for the same map;
//  - `rostopic echo` with the previous version's generated Python module prints the fields by
//    name (and no swingHeightTrajectory);
// plus the command's bad input (exit 2, one line, no bag).
#include <gtest/gtest.h>

#include <mutex>

#include <nlohmann/json.hpp>
#include <ros/ros.h>

#include "../command_runner.hpp"
#include "../planning/stair_polygons.hpp"
#include "io/plan_json.hpp"
#include "ros/kuavo_msg.hpp"
#include "ros_test_support.hpp"

namespace polygmap {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Dir {
  fs::path path = fs::temp_directory_path() / ("polygmap_kuavo_bag_" + std::to_string(::getpid()));
  Dir() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  std::string operator/(const std::string& s) const { return (path / s).string(); }
};

std::string planArgs(const Dir& d) {
  return "plan --map '" + (d / "map.json") + "' --from '-0.8 0 0.72 0' --gait DS --steps 8";
}

TEST(KuavoBag, PreviousVersionPlaysOntoTheControllersTopic) {
  Dir d;
  test::Stairs s;
  s.steps = 5;
  s.rise = 0.15;
  s.nosing = 0.03;
  writePolygonsJson(test::stairPolygons(s), d / "map.json");
  const auto json = test_util::runPolygmap(planArgs(d) + " --out '" + (d / "plan.json") + "'", d.path);
  ASSERT_EQ(json.code, 0) << json.err;
  const auto bag = test_util::runPolygmap(
      planArgs(d) + " --format kuavo-bag --kuavo-msg previous --kuavo-waypoints --out '" + (d / "plan.bag") + "'", d.path);
  ASSERT_EQ(bag.code, 0) << bag.err;
  EXPECT_NE(bag.out.find("previous message on /humanoid_mpc_foot_pose_target_trajectories"), std::string::npos) << bag.out;

  const int port = rostest::setupRosEnv(d.path.string());
  rostest::Child roscore({"/usr/bin/roscore", "-p", std::to_string(port)}, d / "roscore.log");
  int argc = 0;
  ros::init(argc, nullptr, "polygmap_kuavo_bag_test", ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
  for (auto end = Clock::now() + std::chrono::seconds(30); !ros::master::check() && Clock::now() < end;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(ros::master::check()) << rostest::readText(d / "roscore.log");

  std::mutex mu;
  std::vector<ros1::KuavoPreviousTargets> got;
  std::string md5, type;
  ros::NodeHandle nh;
  using Event = ros::MessageEvent<const ros1::KuavoPreviousTargets>;
  ros::Subscriber sub = nh.subscribe<ros1::KuavoPreviousTargets>(
      "/humanoid_mpc_foot_pose_target_trajectories", 10, boost::function<void(const Event&)>([&](const Event& e) {
        std::lock_guard<std::mutex> l(mu);
        got.push_back(*e.getConstMessage());
        md5 = e.getConnectionHeader().at("md5sum");
        type = e.getConnectionHeader().at("type");
      }));
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const std::string build = rostest::binaryDir();
  ::setenv("PYTHONPATH", (build + "/ros_python_previous").c_str(), 1);
  ::setenv("ROS_PACKAGE_PATH", (build + "/ros_msgs/share").c_str(), 1);
  rostest::Child echo({"/usr/bin/rostopic", "echo", "-n", "1", "/humanoid_mpc_foot_pose_target_trajectories"}, d / "echo.log");
  // Both subscribers are registered before the player advertises; -d 1: a second for them to connect.
  std::this_thread::sleep_for(std::chrono::seconds(2));
  rostest::Child play({"/usr/bin/rosbag", "play", "--wait-for-subscribers", "-d", "1", d / "plan.bag"}, d / "play.log");
  ASSERT_EQ(play.wait(60.0), 0) << rostest::readText(d / "play.log");
  ASSERT_EQ(echo.wait(30.0), 0) << rostest::readText(d / "echo.log");
  for (auto end = Clock::now() + std::chrono::seconds(10); Clock::now() < end;) {
    {
      std::lock_guard<std::mutex> l(mu);
      if (!got.empty()) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  spinner.stop();
  ros::shutdown();
  roscore.stop();

  ASSERT_EQ(got.size(), 1u) << rostest::readText(d / "play.log");
  EXPECT_EQ(md5, "69f7e48d9a18b5c4756f9577aeefff25");
  EXPECT_EQ(type, "kuavo_msgs/footPoseTargetTrajectories");
  // The footsteps are the plan's (its JSON's kuavo object: io/kuavo_targets.hpp's targets).
  const KuavoTargets k = ros1::targetsFromMsg(got[0]);
  const auto j = nlohmann::json::parse(test_util::slurp(d / "plan.json"))["kuavo"];
  ASSERT_GE(k.size(), 8u);
  EXPECT_EQ(k.time, j["timeTrajectory"].get<std::vector<double>>());
  EXPECT_EQ(k.foot_index, j["footIndexTrajectory"].get<std::vector<int>>());
  ASSERT_EQ(j["footPoseTrajectory"].size(), k.size());
  ASSERT_EQ(j["additionalFootPoseTrajectory"].size(), k.size());
  for (size_t i = 0; i < k.size(); ++i) {
    EXPECT_EQ(k.foot_pose[i], j["footPoseTrajectory"][i]["footPose"].get<KuavoPose>());
    EXPECT_EQ(k.torso_pose[i], j["footPoseTrajectory"][i]["torsoPose"].get<KuavoPose>());
    const auto& wp = j["additionalFootPoseTrajectory"][i]["data"];
    ASSERT_EQ(k.swing_waypoints[i].size(), wp.size());
    for (size_t w = 0; w < wp.size(); ++w) EXPECT_EQ(k.swing_waypoints[i][w], wp[w]["footPose"].get<KuavoPose>());
  }
  const std::string echoed = rostest::readText(d / "echo.log");
  for (const char* field : {"timeTrajectory:", "footIndexTrajectory:", "footPoseTrajectory:", "torsoPose:", "additionalFootPoseTrajectory:"}) {
    EXPECT_NE(echoed.find(field), std::string::npos) << field << " not in:\n" << echoed.substr(0, 2000);
  }
  EXPECT_EQ(echoed.find("swingHeightTrajectory"), std::string::npos);
  if (!HasFailure()) fs::remove_all(d.path);
}

TEST(KuavoBag, BadInputIsOneLineAndWritesNoBag) {
  Dir d;
  test::Stairs high;
  high.rise = 0.25;  // too high a step: no plan
  writePolygonsJson(test::stairPolygons(high), d / "map.json");
  const auto none = test_util::runPolygmap(planArgs(d) + " --format kuavo-bag --out '" + (d / "p.bag") + "'", d.path);
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("no plan: step too high"), std::string::npos) << none.err;
  EXPECT_NE(none.err.find("no bag written"), std::string::npos) << none.err;
  EXPECT_FALSE(fs::exists(d / "p.bag"));
  const auto version = test_util::runPolygmap(planArgs(d) + " --format kuavo-bag --kuavo-msg v2 --out '" + (d / "p.bag") + "'", d.path);
  EXPECT_EQ(version.code, 2);
  EXPECT_NE(version.err.find("--kuavo-msg"), std::string::npos) << version.err;
  const auto format = test_util::runPolygmap(planArgs(d) + " --format xml --out '" + (d / "p.bag") + "'", d.path);
  EXPECT_EQ(format.code, 2);
  EXPECT_NE(format.err.find("--format"), std::string::npos) << format.err;
  for (const auto* r : {&none, &version, &format}) {
    EXPECT_EQ(std::count(r->err.begin(), r->err.end(), '\n'), 1) << r->err;
  }
  fs::remove_all(d.path);
}

}  // namespace
}  // namespace polygmap
