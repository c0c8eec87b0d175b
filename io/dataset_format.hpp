#pragma once
/// @file Internal: file names and column layouts shared by the dataset reader and writer.

#include <string>
#include <vector>

#include "polygmap/core/sensor_data.hpp"

namespace polygmap::io::format {

inline constexpr const char* kCameraYaml = "camera.yaml";
inline constexpr const char* kDepthTxt = "depth.txt";
inline constexpr const char* kGroundtruth = "groundtruth.txt";
inline constexpr const char* kBaseGroundtruth = "base_groundtruth.txt";
inline constexpr const char* kTreadsJson = "treads.json";
inline constexpr const char* kImuCsv = "imu.csv";
inline constexpr const char* kJointsCsv = "joints.csv";
inline constexpr const char* kContactsCsv = "contacts.csv";
inline constexpr const char* kLioCsv = "lio.csv";
inline constexpr const char* kDepthDir = "depth";
inline constexpr const char* kLabelDir = "labels";

inline const std::vector<std::string>& imuColumns() {
  static const std::vector<std::string> c{"t", "ax", "ay", "az", "gx", "gy", "gz"};
  return c;
}
inline const std::vector<std::string>& imuOrientationColumns() {
  static const std::vector<std::string> c{"qx", "qy", "qz", "qw"};
  return c;
}
/// "t", then q_<joint> for every joint of kLegJointNames, then dq_<joint>.
inline const std::vector<std::string>& jointColumns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> v{"t"};
    for (const char* n : kLegJointNames) v.push_back(std::string("q_") + n);
    for (const char* n : kLegJointNames) v.push_back(std::string("dq_") + n);
    return v;
  }();
  return c;
}
inline const std::vector<std::string>& contactColumns() {
  static const std::vector<std::string> c{"t", "left", "right"};
  return c;
}
inline const std::vector<std::string>& lioColumns() {
  static const std::vector<std::string> c{"t", "t_arrival", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  return c;
}

/// Documented ranges of the values read (dataset.hpp): a value beyond them is refused as corrupt
/// (with the file, line and column), so no absurd number flows into an estimate or a map.
inline constexpr double kMaxTimestamp = 1e10;    ///< s (Unix time runs to 2286)
inline constexpr double kMaxCoordinate = 1e4;    ///< m: |x|, |y|, |z| of any position
inline constexpr double kMaxAccel = 1000.0;      ///< m/s^2, |a| per axis (~100 g)
inline constexpr double kMaxGyro = 100.0;        ///< rad/s, per axis
inline constexpr double kMaxJointAngle = 10.0;   ///< rad, |q|
inline constexpr double kMaxJointRate = 1000.0;  ///< rad/s, |dq|
inline constexpr double kMinFocal = 1.0;         ///< px
inline constexpr double kMaxFocal = 1e5;         ///< px
inline constexpr double kMinDepthScale = 1.0;    ///< raw units per metre (1: metres)
inline constexpr double kMaxDepthScale = 1e6;    ///< raw units per metre (1e6: micrometres)
inline constexpr double kMaxRange = 1000.0;      ///< m, camera.yaml min_range / max_range
inline constexpr int kMinImageSide = 16;         ///< px, camera.yaml width / height

/// Tolerance on a stored quaternion's norm (TUM files print 4 decimals).
inline constexpr double kQuaternionNormTolerance = 1e-3;

}  // namespace polygmap::io::format
