#pragma once
/// @file Parameters of the state estimator (config section "estimation"): the 30-state linear
/// Kalman filter over base and foot contacts, the IMU orientation estimator, the LIO
/// complementary fusion and the leg kinematics source. Header-only plain structs (the config
/// loader includes them without linking the estimation library).

#include <string>

#include <Eigen/Core>

#include "polygmap/core/param_registry.hpp"

namespace polygmap::estimation {

/// Noise model of the linear Kalman filter (paper: "Multi-Sensor Fusion based State
/// Estimation"). Process noise is a continuous-time density: the covariance added per step is
/// sigma^2 * dt. Measurement noise is per sample.
struct KalmanParams {
  double base_position_noise = 0.01;   ///< base position process noise, m/sqrt(s)
  double base_velocity_noise = 0.1;    ///< base velocity process noise (IMU acceleration error), m/s/sqrt(s)
  double contact_noise = 0.005;        ///< stance contact position process noise (slip), m/sqrt(s)
  double contact_position_noise = 0.003;  ///< contact position relative to base (kinematics), m
  double contact_velocity_noise = 0.05;   ///< contact velocity relative to base (kinematics), m/s
  double contact_height_noise = 0.005;    ///< contact height (tread under the foot), m
  double swing_inflation = 1e4;  ///< variance multiplier for swing contacts (process, velocity, height)
  double initial_position_sigma = 0.01;  ///< initial base and contact position sigma, m
  double initial_velocity_sigma = 0.1;   ///< initial base velocity sigma, m/s
};

/// Orientation from the IMU: gyro integration with accelerometer tilt correction (Mahony-style),
/// or the IMU's own orientation output when it has one.
struct OrientationParams {
  bool use_imu_orientation = true;  ///< use the IMU's orientation output when a sample carries one
  double tilt_gain = 0.3;           ///< proportional gain of the accelerometer tilt correction, 1/s
  double bias_gain = 0.01;          ///< integral gain (gyro bias estimate), 1/s^2
  double accel_gate = 1.5;          ///< skip tilt correction when | |f| - g | exceeds this, m/s^2
  double gravity = 9.81;            ///< gravity magnitude, m/s^2
  /// The fused channel keeps the accelerometer tilt correction once LIO poses arrive. Off by
  /// default: the accelerometer reads the base's own acceleration too, and while walking that
  /// biases the pitch (the map's treads 1 m ahead 6-10 mm high in an SS climb; nosing SS:
  /// planned-vs-true tread height up to 15.3 mm with it, 3.5 mm without). The LIO's attitude,
  /// blended by the complementary filter (tau), corrects the gyro's drift instead. The
  /// filter-only channel (odom_base), which has no other tilt reference, always keeps it.
  bool tilt_with_lio = false;
};

/// LIO complementary fusion on SE(3): alpha = tau / (tau + dt) (paper's equations).
struct FusionParams {
  bool enabled = true;            ///< false: odom_fused = odom_base (LIO ignored)
  double tau = 0.5;               ///< complementary time constant tau (position x, y and attitude), s
  /// The height's own time constant, s: the fused height follows the legs' contact heights (the
  /// map's tread heights at touchdown) and only slowly the LIO's, whose vertical random walk
  /// would otherwise pass straight into it.
  double tau_z = 3.0;
  double max_dt = 0.1;            ///< dt used in alpha is clamped to this (after LIO silence), s
  double gate_position = 0.15;    ///< innovation |p_L - p_kf| above this is gated out, m
  double gate_rotation_deg = 10.0;///< innovation angle above this is gated out, deg
  double gate_hold = 2.0;         ///< a jump that persists this long is followed (rate-limited), s
  double max_step = 0.003;        ///< largest position correction per LIO sample, m
  double max_step_rotation_deg = 0.2;  ///< largest attitude correction per LIO sample, deg
  double history = 1.0;           ///< filter states buffered for late LIO samples, s
  Eigen::Vector3d lidar_in_base{0.05, 0.0, 0.55};  ///< LiDAR origin in base_link (B T_lidar), m
  Eigen::Vector3d lidar_rpy_deg{0.0, 0.0, 0.0};    ///< LiDAR mount roll, pitch, yaw in base_link, deg
};

/// Where the leg kinematics come from.
struct KinematicsParams {
  std::string source = "analytic";  ///< analytic: the project's humanoid chain; urdf: a URDF via KDL
  std::string urdf = "urdf/humanoid.urdf";  ///< URDF file (relative to the source tree unless absolute)
  std::string base_frame = "base_link";     ///< URDF link of the base (IMU) frame
  /// The 8 contact frames (URDF links), comma separated, in contact order: left toe-left,
  /// toe-right, heel-left, heel-right, then the right foot.
  std::string contact_frames =
      "l_toe_left,l_toe_right,l_heel_left,l_heel_right,r_toe_left,r_toe_right,r_heel_left,r_heel_right";
  /// The 12 URDF joint names in kLegJointNames order, comma separated.
  std::string joint_names =
      "l_hip_yaw,l_hip_roll,l_hip_pitch,l_knee,l_ankle_pitch,l_ankle_roll,"
      "r_hip_yaw,r_hip_roll,r_hip_pitch,r_knee,r_ankle_pitch,r_ankle_roll";
};

/// The "estimation" config section.
struct EstimationParams {
  KalmanParams kf;
  OrientationParams orientation;
  FusionParams fusion;
  KinematicsParams kinematics;
  double max_imu_gap = 0.05;  ///< IMU steps longer than this are integrated as this long, s
  /// A tread height from the map farther than this from the contact's touchdown height is not
  /// trusted (a corner over a tread edge, a map error): the touchdown height is used, m.
  double tread_height_gate = 0.04;
};

/// Binds the "estimation" section's keys (ranges and docs as in config/default.yaml) to `p`.
inline void registerParams(const ParamRegistry::Scope& s, EstimationParams& p) {
  s.add("max_imu_gap", &p.max_imu_gap, 1e-4, 1.0, "IMU steps longer than this are integrated as this long, s");
  s.add("tread_height_gate", &p.tread_height_gate, 0.0, 1.0, "map tread heights farther than this from the touchdown height are ignored, m");
  {
    const auto k = s.scope("kf");
    k.add("base_position_noise", &p.kf.base_position_noise, 0.0, 1.0, "base position process noise, m/sqrt(s)");
    k.add("base_velocity_noise", &p.kf.base_velocity_noise, 1e-6, 10.0, "base velocity process noise, m/s/sqrt(s)");
    k.add("contact_noise", &p.kf.contact_noise, 1e-6, 1.0, "stance contact position process noise (slip), m/sqrt(s)");
    k.add("contact_position_noise", &p.kf.contact_position_noise, 1e-6, 1.0, "contact position measurement noise, m");
    k.add("contact_velocity_noise", &p.kf.contact_velocity_noise, 1e-6, 10.0, "contact velocity measurement noise, m/s");
    k.add("contact_height_noise", &p.kf.contact_height_noise, 1e-6, 1.0, "contact height measurement noise, m");
    k.add("swing_inflation", &p.kf.swing_inflation, 1.0, 1e8, "variance multiplier for swing contacts");
    k.add("initial_position_sigma", &p.kf.initial_position_sigma, 1e-6, 10.0, "initial position sigma, m");
    k.add("initial_velocity_sigma", &p.kf.initial_velocity_sigma, 1e-6, 10.0, "initial velocity sigma, m/s");
  }
  {
    const auto o = s.scope("orientation");
    o.add("use_imu_orientation", &p.orientation.use_imu_orientation, "use the IMU's orientation output when present");
    o.add("tilt_gain", &p.orientation.tilt_gain, 0.0, 100.0, "accelerometer tilt correction gain, 1/s");
    o.add("bias_gain", &p.orientation.bias_gain, 0.0, 10.0, "gyro bias integral gain, 1/s^2");
    o.add("accel_gate", &p.orientation.accel_gate, 0.0, 20.0, "skip tilt correction when | |f| - g | exceeds this, m/s^2");
    o.add("gravity", &p.orientation.gravity, 9.0, 10.5, "gravity magnitude, m/s^2");
    o.add("tilt_with_lio", &p.orientation.tilt_with_lio,
          "the fused channel keeps the accelerometer tilt correction once LIO poses arrive (walking accelerations bias it)");
  }
  {
    const auto f = s.scope("fusion");
    f.add("enabled", &p.fusion.enabled, "fuse LIO (false: odom_fused = odom_base)");
    f.add("tau", &p.fusion.tau, 1e-3, 100.0, "complementary time constant tau of x, y and attitude (alpha = tau / (tau + dt)), s");
    f.add("tau_z", &p.fusion.tau_z, 1e-3, 1000.0, "complementary time constant of the height: legs and map heights, slowly corrected by LIO, s");
    f.add("max_dt", &p.fusion.max_dt, 1e-3, 10.0, "dt in alpha clamped to this after LIO silence, s");
    f.add("gate_position", &p.fusion.gate_position, 1e-3, 100.0, "LIO innovation above this is gated out, m");
    f.add("gate_rotation_deg", &p.fusion.gate_rotation_deg, 0.01, 180.0, "LIO attitude innovation gate, deg");
    f.add("gate_hold", &p.fusion.gate_hold, 0.0, 100.0, "a gated jump persisting this long is followed rate-limited, s");
    f.add("max_step", &p.fusion.max_step, 1e-5, 1.0, "largest position correction per LIO sample, m");
    f.add("max_step_rotation_deg", &p.fusion.max_step_rotation_deg, 1e-4, 10.0, "largest attitude correction per LIO sample, deg");
    f.add("history", &p.fusion.history, 0.05, 10.0, "filter states buffered for late LIO samples, s");
    f.add("lidar_in_base", &p.fusion.lidar_in_base, -2.0, 2.0, "LiDAR origin in base_link [x, y, z], m");
    f.add("lidar_rpy_deg", &p.fusion.lidar_rpy_deg, -180.0, 180.0, "LiDAR mount [roll, pitch, yaw] in base_link, deg");
  }
  {
    const auto k = s.scope("kinematics");
    k.add("source", &p.kinematics.source, {"analytic", "urdf"}, "analytic: the project's humanoid; urdf: a URDF via KDL");
    k.add("urdf", &p.kinematics.urdf, {}, "URDF file (relative to the source tree unless absolute)");
    k.add("base_frame", &p.kinematics.base_frame, {}, "URDF link of the base (IMU) frame");
    k.add("contact_frames", &p.kinematics.contact_frames, {},
          "8 URDF contact links, comma separated: left toe-l, toe-r, heel-l, heel-r, then right");
    k.add("joint_names", &p.kinematics.joint_names, {}, "12 URDF joint names in kLegJointNames order, comma separated");
  }
}

}  // namespace polygmap::estimation
