#include "ros/conversions.hpp"

#include <cmath>
#include <cstring>

#include <sensor_msgs/image_encodings.h>

#include "polygmap/core/error.hpp"

namespace polygmap::ros1 {

double toSec(const ::ros::Time& t) { return t.toSec(); }

::ros::Time toRosTime(Timestamp t) {
  if (!std::isfinite(t) || t < 0.0) throw InputError("ros: timestamp " + std::to_string(t) + " is not representable");
  return ::ros::Time(t);
}

Pose fromMsg(const geometry_msgs::Pose& p) {
  return Pose(Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z),
              Eigen::Vector3d(p.position.x, p.position.y, p.position.z));
}

Pose fromMsg(const geometry_msgs::Transform& t) {
  return Pose(Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z),
              Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z));
}

geometry_msgs::Pose toPoseMsg(const Pose& p) {
  geometry_msgs::Pose m;
  m.position.x = p.translation.x(), m.position.y = p.translation.y(), m.position.z = p.translation.z();
  m.orientation.w = p.rotation.w(), m.orientation.x = p.rotation.x(), m.orientation.y = p.rotation.y(),
  m.orientation.z = p.rotation.z();
  return m;
}

geometry_msgs::Transform toTransformMsg(const Pose& p) {
  geometry_msgs::Transform m;
  m.translation.x = p.translation.x(), m.translation.y = p.translation.y(), m.translation.z = p.translation.z();
  m.rotation.w = p.rotation.w(), m.rotation.x = p.rotation.x(), m.rotation.y = p.rotation.y(), m.rotation.z = p.rotation.z();
  return m;
}

CameraIntrinsics fromMsg(const sensor_msgs::CameraInfo& info) {
  CameraIntrinsics K;
  K.width = static_cast<int>(info.width);
  K.height = static_cast<int>(info.height);
  K.fx = info.K[0], K.fy = info.K[4], K.cx = info.K[2], K.cy = info.K[5];
  const std::string why = K.validate();
  if (!why.empty()) throw InputError("camera_info: " + why);
  return K;
}

sensor_msgs::CameraInfo toCameraInfoMsg(const CameraIntrinsics& K, Timestamp t, const std::string& frame_id) {
  sensor_msgs::CameraInfo m;
  m.header.stamp = toRosTime(t);
  m.header.frame_id = frame_id;
  m.width = static_cast<uint32_t>(K.width), m.height = static_cast<uint32_t>(K.height);
  m.distortion_model = "plumb_bob";
  m.D.assign(5, 0.0);
  m.K = {K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0};
  m.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  m.P = {K.fx, 0.0, K.cx, 0.0, 0.0, K.fy, K.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  return m;
}

DepthImage depthFromMsg(const sensor_msgs::Image& img) {
  namespace enc = sensor_msgs::image_encodings;
  const bool mm = img.encoding == enc::TYPE_16UC1 || img.encoding == enc::MONO16;
  const bool m = img.encoding == enc::TYPE_32FC1;
  if (!mm && !m) throw InputError("depth image: encoding '" + img.encoding + "' is not 16UC1 (mm) or 32FC1 (m)");
  if (img.width == 0 || img.height == 0) throw InputError("depth image: empty");
  const size_t px = mm ? 2 : 4;
  if (img.step < img.width * px || img.data.size() < static_cast<size_t>(img.step) * img.height) {
    throw InputError("depth image: data size " + std::to_string(img.data.size()) + " does not match " +
                     std::to_string(img.width) + "x" + std::to_string(img.height) + " step " + std::to_string(img.step));
  }
  if (img.is_bigendian) throw InputError("depth image: big-endian data is not supported");
  const int type = mm ? CV_16UC1 : CV_32FC1;
  // A view on the message's bytes; the conversion below copies.
  const cv::Mat view(static_cast<int>(img.height), static_cast<int>(img.width), type,
                     const_cast<uint8_t*>(img.data.data()), img.step);
  DepthImage d;
  if (mm) {
    d = DepthImage::fromRaw16(view, 0.001, img.header.stamp.toSec());
  } else {
    d.depth = view.clone();
    d.stamp = img.header.stamp.toSec();
  }
  return d;
}

sensor_msgs::Image depthRawToMsg(const cv::Mat& raw16, Timestamp t, const std::string& frame_id) {
  if (raw16.type() != CV_16UC1) throw InputError("depth image: expected a uint16 image");
  sensor_msgs::Image m;
  m.header.stamp = toRosTime(t);
  m.header.frame_id = frame_id;
  m.width = static_cast<uint32_t>(raw16.cols), m.height = static_cast<uint32_t>(raw16.rows);
  m.encoding = sensor_msgs::image_encodings::TYPE_16UC1;
  m.is_bigendian = 0;
  m.step = m.width * 2;
  m.data.resize(static_cast<size_t>(m.step) * m.height);
  for (int r = 0; r < raw16.rows; ++r) std::memcpy(m.data.data() + r * m.step, raw16.ptr(r), m.step);
  return m;
}

sensor_msgs::Image depthToMsg(const DepthImage& depth, const std::string& frame_id) {
  return depthRawToMsg(depth.toRaw16(0.001), depth.stamp, frame_id);
}

ImuSample fromMsg(const sensor_msgs::Imu& m) {
  ImuSample s;
  s.t = m.header.stamp.toSec();
  s.accel = {m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z};
  s.gyro = {m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z};
  s.has_orientation = m.orientation_covariance[0] >= 0.0;
  if (s.has_orientation) s.orientation = Eigen::Quaterniond(m.orientation.w, m.orientation.x, m.orientation.y, m.orientation.z);
  return s;
}

sensor_msgs::Imu toMsg(const ImuSample& s, const std::string& frame_id) {
  sensor_msgs::Imu m;
  m.header.stamp = toRosTime(s.t);
  m.header.frame_id = frame_id;
  m.linear_acceleration.x = s.accel.x(), m.linear_acceleration.y = s.accel.y(), m.linear_acceleration.z = s.accel.z();
  m.angular_velocity.x = s.gyro.x(), m.angular_velocity.y = s.gyro.y(), m.angular_velocity.z = s.gyro.z();
  if (s.has_orientation) {
    m.orientation.w = s.orientation.w(), m.orientation.x = s.orientation.x(), m.orientation.y = s.orientation.y(),
    m.orientation.z = s.orientation.z();
  } else {
    m.orientation_covariance[0] = -1.0;  // REP-145: no orientation estimate
  }
  return m;
}

JointSample jointsFromMsg(const sensor_msgs::JointState& m) {
  if (m.position.size() != m.name.size()) throw InputError("joint_states: " + std::to_string(m.name.size()) +
                                                           " names but " + std::to_string(m.position.size()) + " positions");
  if (!m.velocity.empty() && m.velocity.size() != m.name.size()) throw InputError("joint_states: velocity size differs from name size");
  JointSample s;
  s.t = m.header.stamp.toSec();
  for (int j = 0; j < kNumLegJoints; ++j) {
    size_t k = 0;
    while (k < m.name.size() && m.name[k] != kLegJointNames[j]) ++k;
    if (k == m.name.size()) throw InputError(std::string("joint_states: leg joint '") + kLegJointNames[j] + "' missing");
    s.q[j] = m.position[k];
    s.dq[j] = m.velocity.empty() ? 0.0 : m.velocity[k];
  }
  return s;
}

sensor_msgs::JointState toMsg(const JointSample& s) {
  sensor_msgs::JointState m;
  m.header.stamp = toRosTime(s.t);
  for (int j = 0; j < kNumLegJoints; ++j) {
    m.name.push_back(kLegJointNames[j]);
    m.position.push_back(s.q[j]);
    m.velocity.push_back(s.dq[j]);
  }
  return m;
}

ContactSample contactsFromMsg(const sensor_msgs::JointState& m) {
  if (m.position.size() != m.name.size()) throw InputError("foot_contacts: name and position sizes differ");
  ContactSample s;
  s.t = m.header.stamp.toSec();
  for (int side = 0; side < 2; ++side) {
    size_t k = 0;
    while (k < m.name.size() && m.name[k] != kContactNames[side]) ++k;
    if (k == m.name.size()) throw InputError(std::string("foot_contacts: entry '") + kContactNames[side] + "' missing");
    if (!std::isfinite(m.position[k])) throw InputError("foot_contacts: flag is not finite");
    s.in_contact[side] = m.position[k] > 0.5;
  }
  return s;
}

sensor_msgs::JointState toMsg(const ContactSample& s) {
  sensor_msgs::JointState m;
  m.header.stamp = toRosTime(s.t);
  for (int side = 0; side < 2; ++side) {
    m.name.push_back(kContactNames[side]);
    m.position.push_back(s.in_contact[side] ? 1.0 : 0.0);
  }
  return m;
}

LioSample lioFromMsg(const nav_msgs::Odometry& m, Timestamp t_arrival) {
  LioSample s;
  s.t = m.header.stamp.toSec();
  s.t_arrival = t_arrival;
  s.T_world_lidar = fromMsg(m.pose.pose);
  return s;
}

nav_msgs::Odometry lioToMsg(const LioSample& s, const std::string& world_frame, const std::string& lidar_frame) {
  nav_msgs::Odometry m;
  m.header.stamp = toRosTime(s.t);
  m.header.frame_id = world_frame;
  m.child_frame_id = lidar_frame;
  m.pose.pose = toPoseMsg(s.T_world_lidar);
  return m;
}

nav_msgs::Odometry odometryToMsg(Timestamp t, const Pose& T_odom_base, const Eigen::Vector3d& v_world,
                                 const std::string& odom_frame, const std::string& base_frame) {
  nav_msgs::Odometry m;
  m.header.stamp = toRosTime(t);
  m.header.frame_id = odom_frame;
  m.child_frame_id = base_frame;
  m.pose.pose = toPoseMsg(T_odom_base);
  const Eigen::Vector3d v = T_odom_base.rotation.inverse() * v_world;  // REP-105: twist in child frame
  m.twist.twist.linear.x = v.x(), m.twist.twist.linear.y = v.y(), m.twist.twist.linear.z = v.z();
  return m;
}

namespace {

geometry_msgs::Point point(const Eigen::Vector3d& p) {
  geometry_msgs::Point q;
  q.x = p.x(), q.y = p.y(), q.z = p.z();
  return q;
}

visualization_msgs::Marker deleteAll(const std::string& frame) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.action = visualization_msgs::Marker::DELETEALL;
  return m;
}

std_msgs::ColorRGBA colour(float r, float g, float b, float a) {
  std_msgs::ColorRGBA c;
  c.r = r, c.g = g, c.b = b, c.a = a;
  return c;
}

/// An unorganised cloud with float32 fields `names`, `rows` points, filled by the caller.
sensor_msgs::PointCloud2 cloud(const std::vector<std::string>& names, size_t rows, Timestamp t, const std::string& frame) {
  sensor_msgs::PointCloud2 c;
  c.header.stamp = toRosTime(t);
  c.header.frame_id = frame;
  c.height = 1;
  c.width = static_cast<uint32_t>(rows);
  c.is_bigendian = false;
  c.is_dense = true;
  uint32_t offset = 0;
  for (const std::string& n : names) {
    sensor_msgs::PointField f;
    f.name = n;
    f.offset = offset;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    c.fields.push_back(f);
    offset += 4;
  }
  c.point_step = offset;
  c.row_step = offset * c.width;
  c.data.assign(static_cast<size_t>(c.row_step), 0);
  return c;
}

void putPoint(sensor_msgs::PointCloud2& c, size_t i, std::initializer_list<double> values) {
  auto* p = reinterpret_cast<float*>(c.data.data() + i * c.point_step);
  for (double v : values) *p++ = static_cast<float>(v);
}

}  // namespace

visualization_msgs::MarkerArray polygonMarkers(const std::vector<Polygon3>& polygons, Timestamp t, const std::string& frame) {
  visualization_msgs::MarkerArray a;
  a.markers.push_back(deleteAll(frame));
  int id = 0;
  for (const Polygon3& p : polygons) {
    if (p.vertices.size() < 3) continue;
    visualization_msgs::Marker outline;
    outline.header.frame_id = frame;
    outline.header.stamp = toRosTime(t);
    outline.ns = "outline";
    outline.id = id;
    outline.type = visualization_msgs::Marker::LINE_STRIP;
    outline.pose.orientation.w = 1.0;
    outline.scale.x = 0.01;
    outline.color = colour(1.0f, 0.5f, 0.0f, 1.0f);
    for (const auto& v : p.vertices) outline.points.push_back(point(v));
    outline.points.push_back(point(p.vertices.front()));
    visualization_msgs::Marker fill = outline;
    fill.ns = "fill";
    fill.type = visualization_msgs::Marker::TRIANGLE_LIST;
    fill.scale.x = fill.scale.y = fill.scale.z = 1.0;
    fill.color = colour(1.0f, 0.8f, 0.2f, 0.4f);
    fill.points.clear();
    // Fan from vertex 0 (map outlines may be non-convex: the fill is a visual aid only).
    for (size_t k = 1; k + 1 < p.vertices.size(); ++k) {
      fill.points.push_back(point(p.vertices[0]));
      fill.points.push_back(point(p.vertices[k]));
      fill.points.push_back(point(p.vertices[k + 1]));
    }
    a.markers.push_back(outline);
    a.markers.push_back(fill);
    ++id;
  }
  return a;
}

sensor_msgs::PointCloud2 candidateCloud(const foothold::FootholdResult& f, Timestamp t, const std::string& frame) {
  std::vector<const foothold::FootholdCandidate*> c;
  if (f.primary) c.push_back(&*f.primary);
  if (f.secondary) c.push_back(&*f.secondary);
  sensor_msgs::PointCloud2 out = cloud({"x", "y", "z", "rank", "layer"}, c.size(), t, frame);
  for (size_t i = 0; i < c.size(); ++i) {
    putPoint(out, i, {c[i]->position.x(), c[i]->position.y(), c[i]->position.z(), static_cast<double>(i),
                      static_cast<double>(c[i]->layer)});
  }
  return out;
}

sensor_msgs::PointCloud2 erodedCloud(const foothold::FootholdResult& f, Timestamp t, const std::string& frame) {
  struct Cell { Eigen::Vector3d p; int layer; };
  std::vector<Cell> cells;
  for (size_t k = 0; k < f.layers.size(); ++k) {
    const cv::Mat1b& e = f.layers[k].eroded;
    for (int r = 0; r < e.rows; ++r) {
      for (int col = 0; col < e.cols; ++col) {
        if (!e(r, col)) continue;
        const Eigen::Vector2d xy = f.cellCentre(r, col);
        Eigen::Vector3d w = f.T_world_base_yaw * Eigen::Vector3d(xy.x(), xy.y(), 0.0);
        const float h = f.height.empty() ? NAN : f.height(r, col);
        w.z() = std::isfinite(h) ? h : 0.5 * (f.layers[k].z_min + f.layers[k].z_max);
        cells.push_back({w, static_cast<int>(k)});
      }
    }
  }
  sensor_msgs::PointCloud2 out = cloud({"x", "y", "z", "layer"}, cells.size(), t, frame);
  for (size_t i = 0; i < cells.size(); ++i) putPoint(out, i, {cells[i].p.x(), cells[i].p.y(), cells[i].p.z(), double(cells[i].layer)});
  return out;
}

nav_msgs::Path planPath(const planning::Plan& plan, Timestamp t0, const std::string& frame) {
  nav_msgs::Path path;
  path.header.stamp = toRosTime(t0);
  path.header.frame_id = frame;
  for (const planning::TrajectorySample& s : plan.trajectory) {
    geometry_msgs::PoseStamped p;
    p.header.frame_id = frame;
    p.header.stamp = toRosTime(t0 + s.t);
    p.pose = toPoseMsg(Pose::fromXYZYaw(s.torso.position.x(), s.torso.position.y(), s.torso.position.z(), s.torso.yaw));
    path.poses.push_back(p);
  }
  return path;
}

visualization_msgs::MarkerArray footstepMarkers(const planning::Plan& plan, const FootGeometry& foot, Timestamp t,
                                                const std::string& frame) {
  visualization_msgs::MarkerArray a;
  a.markers.push_back(deleteAll(frame));
  for (const planning::PlannedStep& s : plan.steps) {
    visualization_msgs::Marker m;
    m.header.frame_id = frame;
    m.header.stamp = toRosTime(t);
    m.ns = "footsteps";
    m.id = s.index;
    m.type = visualization_msgs::Marker::CUBE;
    // The sole rectangle's centre lies (ankle_to_toe - length / 2) ahead of the sole origin.
    const Pose sole = Pose::fromXYZYaw(s.footstep.position.x(), s.footstep.position.y(), s.footstep.position.z(), s.footstep.yaw);
    const Eigen::Vector3d c = sole * Eigen::Vector3d(foot.ankle_to_toe - 0.5 * foot.length, 0.0, 0.005);
    m.pose = toPoseMsg(Pose(sole.rotation, c));
    m.scale.x = foot.length, m.scale.y = foot.width, m.scale.z = 0.01;
    m.color = s.footstep.side == Side::Left ? colour(0.1f, 0.8f, 0.1f, 0.8f) : colour(0.1f, 0.3f, 0.9f, 0.8f);
    a.markers.push_back(m);
  }
  return a;
}

}  // namespace polygmap::ros1
