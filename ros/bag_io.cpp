#include "ros/bag_io.hpp"

#include <algorithm>

#include <geometry_msgs/PoseStamped.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include "polygmap/core/error.hpp"

namespace polygmap::ros1 {
namespace {

std::string bare(const std::string& t) { return !t.empty() && t[0] == '/' ? t.substr(1) : t; }

/// A bag record time: rosbag refuses times below ros::TIME_MIN (1 ns), so t = 0 becomes 1 ns.
::ros::Time recordTime(Timestamp t) { return toRosTime(std::max(t, 1e-9)); }

}  // namespace

BagInputs readBag(const std::string& path, const NodeSettings& s) {
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw InputError(path + ": cannot open as a rosbag (" + e.what() + ")");
  }
  BagInputs in;
  std::vector<geometry_msgs::TransformStamped> statics;
  rosbag::View view(bag);
  for (const rosbag::MessageInstance& m : view) {
    const std::string topic = bare(m.getTopic());
    try {
      if (topic == bare(s.depth_topic)) {
        if (auto p = m.instantiate<sensor_msgs::Image>()) {
          DepthImage d = depthFromMsg(*p);
          if (in.camera_frame.empty()) in.camera_frame = p->header.frame_id;
          in.events.push_back({d.stamp, Stream::Depth, std::move(d)});
        }
      } else if (topic == bare(s.camera_info_topic)) {
        if (auto p = m.instantiate<sensor_msgs::CameraInfo>(); p && !in.intrinsics) {
          in.intrinsics = fromMsg(*p);
          if (in.camera_frame.empty()) in.camera_frame = p->header.frame_id;
        }
      } else if (topic == bare(s.imu_topic)) {
        if (auto p = m.instantiate<sensor_msgs::Imu>()) {
          const ImuSample x = fromMsg(*p);
          in.events.push_back({x.t, Stream::Imu, x});
        }
      } else if (!s.joints_topic.empty() && topic == bare(s.joints_topic)) {
        if (auto p = m.instantiate<sensor_msgs::JointState>()) {
          const JointSample x = jointsFromMsg(*p);
          in.events.push_back({x.t, Stream::Joints, x});
        }
      } else if (!s.contacts_topic.empty() && topic == bare(s.contacts_topic)) {
        if (auto p = m.instantiate<sensor_msgs::JointState>()) {
          const ContactSample x = contactsFromMsg(*p);
          in.events.push_back({x.t, Stream::Contacts, x});
        }
      } else if (!s.lio_topic.empty() && topic == bare(s.lio_topic)) {
        if (auto p = m.instantiate<nav_msgs::Odometry>()) {
          const double stamp = p->header.stamp.toSec();
          const double arrival = s.lio_latency >= 0.0 ? stamp + s.lio_latency : std::max(stamp, m.getTime().toSec());
          const LioSample x = lioFromMsg(*p, arrival);
          in.events.push_back({x.t_arrival, Stream::Lio, x});
        }
      } else if (!s.initial_pose_topic.empty() && topic == bare(s.initial_pose_topic)) {
        if (auto p = m.instantiate<geometry_msgs::PoseStamped>(); p && !in.initial_pose) in.initial_pose = fromMsg(p->pose);
      } else if (topic == "tf_static") {
        if (auto p = m.instantiate<tf2_msgs::TFMessage>()) statics.insert(statics.end(), p->transforms.begin(), p->transforms.end());
      } else if (topic == "plan/kuavo") {
        if (auto p = m.instantiate<std_msgs::String>()) in.kuavo_plans.push_back(p->data);
      }
    } catch (const InputError&) {
      ++in.invalid;
    }
  }
  for (const auto& T : statics) {
    if (bare(T.header.frame_id) == bare(s.base_frame) && bare(T.child_frame_id) == bare(in.camera_frame)) {
      in.T_base_camera = fromMsg(T.transform);
    }
  }
  if (std::none_of(in.events.begin(), in.events.end(), [](const InputEvent& e) { return e.stream == Stream::Depth; })) {
    throw InputError(path + ": no depth image on topic '" + s.depth_topic + "'");
  }
  return in;
}

static void writeBag(const io::Dataset& d, const std::string& bag_path, const NodeSettings& s, const std::string& camera_frame);

void exportDatasetBag(const io::Dataset& d, const std::string& bag_path, const NodeSettings& s,
                      const std::string& camera_frame) {
  try {
    writeBag(d, bag_path, s, camera_frame);
  } catch (const rosbag::BagException& e) {
    throw InputError(bag_path + ": " + e.what());
  }
}

static void writeBag(const io::Dataset& d, const std::string& bag_path, const NodeSettings& s, const std::string& camera_frame) {
  if (d.frames.empty()) throw InputError(d.dir + ": the dataset has no depth frames");
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Write);
  } catch (const rosbag::BagException& e) {
    throw InputError(bag_path + ": cannot write (" + e.what() + ")");
  }
  const Timestamp t0 = d.frames.front().t;
  const ::ros::Time start = recordTime(t0);
  {
    tf2_msgs::TFMessage tf;
    auto mount = [&](const Pose& T, const std::string& child) {
      geometry_msgs::TransformStamped x;
      x.header.stamp = start;
      x.header.frame_id = s.base_frame;
      x.child_frame_id = child;
      x.transform = toTransformMsg(T);
      tf.transforms.push_back(x);
    };
    if (d.camera.T_base_camera) mount(*d.camera.T_base_camera, camera_frame);
    if (d.camera.T_base_lidar) mount(*d.camera.T_base_lidar, "lidar");
    if (!tf.transforms.empty()) bag.write("/tf_static", start, tf);
  }
  bag.write("/" + bare(s.camera_info_topic), start, toCameraInfoMsg(d.camera.intrinsics, start.toSec(), camera_frame));
  if (!d.base_groundtruth.empty() && !s.initial_pose_topic.empty()) {
    geometry_msgs::PoseStamped p;
    p.header.stamp = toRosTime(d.base_groundtruth.front().t);
    p.header.frame_id = s.odom_frame;
    p.pose = toPoseMsg(d.base_groundtruth.front().pose);
    bag.write("/" + bare(s.initial_pose_topic), start, p);
  }
  // Record times = when the robot would have delivered each message (LIO: its arrival).
  for (const auto& x : d.imu) bag.write("/" + bare(s.imu_topic), recordTime(x.t), toMsg(x, s.base_frame));
  if (!s.joints_topic.empty()) for (const auto& x : d.joints) bag.write("/" + bare(s.joints_topic), recordTime(x.t), toMsg(x));
  if (!s.contacts_topic.empty()) for (const auto& x : d.contacts) bag.write("/" + bare(s.contacts_topic), recordTime(x.t), toMsg(x));
  if (!s.lio_topic.empty()) {
    for (const auto& x : d.lio) bag.write("/" + bare(s.lio_topic), recordTime(x.t_arrival), lioToMsg(x, "lio_world", "lidar"));
  }
  for (size_t i = 0; i < d.frames.size(); ++i) {
    const DepthImage depth = d.depth(i);
    // Re-quantise to millimetres (exact for a 1000-per-metre dataset, whose PNGs already are).
    sensor_msgs::Image img = depthRawToMsg(depth.toRaw16(0.001), d.frames[i].t, camera_frame);
    bag.write("/" + bare(s.depth_topic), recordTime(d.frames[i].t), img);
    bag.write("/" + bare(s.camera_info_topic), recordTime(d.frames[i].t),
              toCameraInfoMsg(d.camera.intrinsics, d.frames[i].t, camera_frame));
  }
  bag.close();
}

}  // namespace polygmap::ros1
