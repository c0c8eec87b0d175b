#pragma once
/// @file Timestamped sensor samples: what the robot's sensors deliver and datasets store.

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/pose.hpp"
#include "polygmap/core/time.hpp"

namespace polygmap {

/// Leg joints of the humanoid model, 6 per leg, left leg first. Per leg the chain from the
/// pelvis is hip yaw (z), hip roll (x), hip pitch (y), knee pitch (y), ankle pitch (y), ankle
/// roll (x); all zero = leg straight down, sole level, toes along base x.
constexpr int kJointsPerLeg = 6;
constexpr int kNumLegJoints = 2 * kJointsPerLeg;
/// The 12 leg joints' angles (rad) or rates (rad/s), in `kLegJointNames` order.
using LegJointVector = Eigen::Matrix<double, kNumLegJoints, 1>;
inline const char* const kLegJointNames[kNumLegJoints] = {
    "l_hip_yaw", "l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch", "l_ankle_roll",
    "r_hip_yaw", "r_hip_roll", "r_hip_pitch", "r_knee", "r_ankle_pitch", "r_ankle_roll"};

/// IMU sample in the IMU frame (= base_link here): specific force (accelerometer, m/s^2, includes
/// the reaction to gravity: +9.81 z at rest) and angular rate (gyro, rad/s). Some IMUs also give
/// an orientation estimate; `has_orientation` says whether `orientation` holds one (world <- imu).
struct ImuSample {
  Timestamp t = 0.0;
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  bool has_orientation = false;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// Joint encoder sample: angles (rad) and rates (rad/s) in `kLegJointNames` order.
struct JointSample {
  Timestamp t = 0.0;
  LegJointVector q = LegJointVector::Zero();
  LegJointVector dq = LegJointVector::Zero();
};

/// Foot contact flags (true = the foot carries load).
struct ContactSample {
  Timestamp t = 0.0;
  std::array<bool, 2> in_contact{true, true};  ///< [left, right]
};

/// A timestamped pose, e.g. LIO output ᵂT_lidar or ground truth.
struct StampedPose {
  Timestamp t = 0.0;
  Pose pose;
};

/// A LIO output: the LiDAR's pose in the LIO world frame at measurement time `t`; it becomes
/// available at `t_arrival` >= t (LIO is late).
struct LioSample {
  Timestamp t = 0.0;
  Timestamp t_arrival = 0.0;
  Pose T_world_lidar;
};

/// The pose at time t from a time-sorted trajectory: linear/slerp interpolation between the two
/// bracketing samples; nullopt when t lies more than `max_gap` outside the trajectory or the
/// bracketing samples are more than 2 max_gap apart (a hole in the recording).
std::optional<Pose> poseAtTime(const std::vector<StampedPose>& trajectory, Timestamp t, double max_gap = 0.1);

}  // namespace polygmap
