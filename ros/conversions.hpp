#pragma once
/// @file ROS 1 message <-> polygmap core types. Standard messages only (no custom .msg), so the
/// node runs against any ROS 1 installation without building a message package.
///
/// Topic contents (see README "Running on a robot"):
///  - depth: sensor_msgs/Image 16UC1 (mm, 0 = no data) or 32FC1 (m, 0/NaN = no data), stamp =
///    capture time; intrinsics from sensor_msgs/CameraInfo (K; rectified, no distortion used).
///  - IMU: sensor_msgs/Imu in base_link (accel = specific force, m/s^2; gyro rad/s); the
///    orientation is used when orientation_covariance[0] >= 0 (REP-145: -1 = not provided).
///  - joints: sensor_msgs/JointState with the 12 leg joints by name (kLegJointNames), position
///    rad, velocity rad/s (missing velocity = 0); extra joints are ignored.
///  - foot contacts: sensor_msgs/JointState used as a stamped flag list: name = ["left",
///    "right"], position = [1 | 0] (1 = the foot carries load; > 0.5 counts as contact).
///  - LIO: nav_msgs/Odometry, pose = the LiDAR's pose in the LIO world frame at header.stamp.

#include <optional>
#include <string>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include "polygmap/core/camera.hpp"
#include "polygmap/core/depth_image.hpp"
#include "polygmap/core/foot.hpp"
#include "polygmap/core/polygon.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/core/sensor_data.hpp"
#include "polygmap/foothold/foothold_generator.hpp"
#include "polygmap/planning/footstep_planner.hpp"

namespace polygmap::ros1 {

/// Names of the two entries of the foot-contact JointState.
inline const char* const kContactNames[2] = {"left", "right"};

double toSec(const ::ros::Time& t);
::ros::Time toRosTime(Timestamp t);

Pose fromMsg(const geometry_msgs::Pose& p);
Pose fromMsg(const geometry_msgs::Transform& t);
geometry_msgs::Pose toPoseMsg(const Pose& p);
geometry_msgs::Transform toTransformMsg(const Pose& p);

/// Intrinsics from K and the image size. Throws InputError when they are unusable.
CameraIntrinsics fromMsg(const sensor_msgs::CameraInfo& info);
sensor_msgs::CameraInfo toCameraInfoMsg(const CameraIntrinsics& K, Timestamp t, const std::string& frame_id);

/// Depth in metres from 16UC1 (mm) or 32FC1 (m). Throws InputError (encoding, size, step).
DepthImage depthFromMsg(const sensor_msgs::Image& img);
/// 16UC1 millimetres (the RealSense / L515 format, what the bridge and `export` publish).
sensor_msgs::Image depthToMsg(const DepthImage& depth, const std::string& frame_id);
/// 16UC1 from an already-quantised uint16 image (dataset PNGs), without a float round trip.
sensor_msgs::Image depthRawToMsg(const cv::Mat& raw16, Timestamp t, const std::string& frame_id);

ImuSample fromMsg(const sensor_msgs::Imu& m);
sensor_msgs::Imu toMsg(const ImuSample& s, const std::string& frame_id);

/// Throws InputError when a leg joint is missing or the arrays are inconsistent.
JointSample jointsFromMsg(const sensor_msgs::JointState& m);
sensor_msgs::JointState toMsg(const JointSample& s);

/// Throws InputError unless both "left" and "right" are present.
ContactSample contactsFromMsg(const sensor_msgs::JointState& m);
sensor_msgs::JointState toMsg(const ContactSample& s);

/// t = header.stamp; t_arrival given by the caller (receipt time or stamp + known latency).
LioSample lioFromMsg(const nav_msgs::Odometry& m, Timestamp t_arrival);
nav_msgs::Odometry lioToMsg(const LioSample& s, const std::string& world_frame, const std::string& lidar_frame);

/// Fused odometry (pose ᵒT_base, twist in base_link).
nav_msgs::Odometry odometryToMsg(Timestamp t, const Pose& T_odom_base, const Eigen::Vector3d& v_world,
                                 const std::string& odom_frame, const std::string& base_frame);

/// The polygon map: per polygon a closed LINE_STRIP outline (ns "outline") and a TRIANGLE_LIST
/// fan fill (ns "fill"); the first marker is a DELETEALL so polygons that disappeared go away.
visualization_msgs::MarkerArray polygonMarkers(const std::vector<Polygon3>& polygons, Timestamp t,
                                               const std::string& frame);

/// Foothold candidates p*, p** as a PointCloud2 with fields x, y, z (float32), rank (0 = p*, 1 =
/// p**) and layer (float32). Empty cloud (width 0) when there is none.
sensor_msgs::PointCloud2 candidateCloud(const foothold::FootholdResult& f, Timestamp t, const std::string& frame);
/// Eroded cells of every layer (cell centres at the layer's height) as x, y, z, layer.
sensor_msgs::PointCloud2 erodedCloud(const foothold::FootholdResult& f, Timestamp t, const std::string& frame);

/// The plan's torso trajectory (every sample; stamps = plan start + t_i).
nav_msgs::Path planPath(const planning::Plan& plan, Timestamp t0, const std::string& frame);
/// One CUBE per planned footstep: the sole rectangle (foot length x width, 1 cm thick) at the
/// landing pose; left green, right blue. Starts with a DELETEALL.
visualization_msgs::MarkerArray footstepMarkers(const planning::Plan& plan, const FootGeometry& foot, Timestamp t,
                                                const std::string& frame);

}  // namespace polygmap::ros1
