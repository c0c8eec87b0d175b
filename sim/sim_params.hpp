#pragma once
/// @file Parameters of the simulated world's sensors and the scripted walk (config section "sim").
/// Header-only plain structs, no MuJoCo: the config loader includes them.

#include <string>

#include <Eigen/Core>

#include "polygmap/core/camera.hpp"
#include "polygmap/core/param_registry.hpp"
#include "polygmap/core/pose.hpp"

namespace polygmap::sim {

/// The downward-looking depth camera on the torso (the paper's RealSense L515).
struct DepthCameraParams {
  CameraIntrinsics intrinsics;  ///< default L515-like 640x480, fx = fy = 460
  double rate_hz = 30.0;        ///< frame rate, Hz
  double min_range = 0.25;      ///< nearest valid depth, m (L515: 0.25)
  double max_range = 4.0;       ///< farthest valid depth, m
  /// Optical-frame origin in base_link, m.
  Eigen::Vector3d position_in_base{0.10, 0.0, 0.42};
  double pitch_down_deg = 50.0;  ///< optical axis below base_link's x axis, deg
};

/// ᴮT_camera_optical for the mount: the optical frame (x right, y down, z forward) at
/// `position_in_base`, its optical axis along base x pitched down by pitch_down_deg.
inline Pose cameraMountInBase(const DepthCameraParams& c) {
  Eigen::Matrix3d R0;  // columns: optical x, y, z in base_link with no pitch
  R0 << 0, 0, 1,       //
      -1, 0, 0,        //
      0, -1, 0;
  const double p = c.pitch_down_deg * M_PI / 180.0;  // + about base y turns x toward -z (down)
  const Eigen::Matrix3d Ry = Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return Pose(Eigen::Matrix3d(Ry * R0), c.position_in_base);
}

/// Terms of the depth sensor model, applied on top of the rendered (exact) depth.
struct DepthNoiseParams {
  bool enabled = true;              ///< master switch; false = exact rendered depth
  double sigma_a = 0.001;           ///< noise sigma = a + b z^2: constant part a, m
  double sigma_b = 0.0012;          ///< noise sigma = a + b z^2: quadratic part b, 1/m
  double quantization = 0.001;      ///< depth quantisation step, m (0 = off)
  double flying_pixel_prob = 0.5;   ///< chance a pixel at a depth discontinuity takes a mixed depth
  double discontinuity = 0.04;      ///< neighbour depth jump that counts as a discontinuity, m
  double dark_dropout_prob = 0.6;   ///< chance a pixel on a dark (absorptive) surface returns 0
  double glossy_dropout_prob = 0.15;///< chance a pixel on a glossy surface returns 0
  double jitter_rot_deg = 0.15;     ///< body-vibration jitter of the camera pose: sigma per axis, deg
  double jitter_trans = 0.002;      ///< body-vibration jitter of the camera pose: sigma per axis, m
};

/// IMU on the base: accelerometer and gyro with white noise and bias random walk.
struct ImuParams {
  double rate_hz = 500.0;
  double accel_noise = 0.02;      ///< accelerometer white noise sigma per sample, m/s^2
  double gyro_noise = 0.002;      ///< gyro white noise sigma per sample, rad/s
  double accel_bias_walk = 1e-4;  ///< accelerometer bias random walk, m/s^2 per sqrt(s)
  double gyro_bias_walk = 1e-5;   ///< gyro bias random walk, rad/s per sqrt(s)
};

/// Joint encoders and the leg-odometry error sources they carry (see `EncoderModel`). The
/// defaults are meant for a KUAVO-class electric humanoid (motor-side encoders behind a
/// reducer, rubber soles on hard stair treads), not fitted to any estimator test.
struct EncoderParams {
  double rate_hz = 500.0;
  double noise = 1e-4;  ///< angle noise sigma, rad
  /// Per-joint constant calibration (zero-position) offset sigma, rad: drawn once per run (per
  /// seed) and added to every reading. Forward kinematics are then wrong by a
  /// configuration-dependent amount, so the base displacement integrated over each stance is
  /// biased and the error accumulates step after step. 0.005 rad (~0.3 deg): joint zeros set by
  /// hand or with a jig are good to a few tenths of a degree (why legged robots run kinematic
  /// calibration at all). 0 = off.
  double calibration_sigma = 0.005;
  /// Reducer backlash (lost motion), full play width, rad: the encoder sits on the motor side, and
  /// its reading differs from the output angle by up to ±backlash/2, the side taken up by the
  /// direction the joint last moved (play operator, continuous). 0.002 rad (~7 arcmin): a precision planetary reducer's lost motion
  /// (harmonic drives: ~1 arcmin = 0.0003 rad). 0 = off.
  double backlash = 0.002;
  /// Foot slip at touchdown: while the load builds up (the first touchdown_slip_time s of each
  /// stance) the sole skids horizontally by a per-touchdown displacement drawn in the sole's
  /// heading frame, mean touchdown_slip_forward along the toes (the landing foot's residual
  /// forward momentum) and sigma touchdown_slip_sigma per horizontal axis, then sticks for the
  /// rest of the stance. The encoders read the joints of that slipped configuration (the base
  /// moves as the ground truth says). Millimetre slips per step are what rubber soles on
  /// hard treads show; 0 and 0 = off.
  double touchdown_slip_forward = 0.001;  ///< mean slip along the sole's x, m
  double touchdown_slip_sigma = 0.002;    ///< slip sigma per horizontal axis, m
  double touchdown_slip_time = 0.05;      ///< duration of the slide after touchdown, s
  /// Joint compliance under the stance load, Nm/rad (0 = rigid): the reducer and structure
  /// deflect by τ/k, which the motor-side encoder does not see; τ = −Jᵀ F for the foot's share
  /// of the weight F = (0, 0, w · robot_mass · g). This is why kinematic odometry is sensitive to
  /// the vertical ground reaction force: each new stance adds the loaded leg's sag. 2e4 Nm/rad:
  /// a size-25 harmonic drive is 3-6e4, a planetary actuator 1-3e4, before link and bearing
  /// compliance.
  double joint_stiffness = 2e4;
  double robot_mass = 45.0;          ///< mass carried by the legs, kg (KUAVO 4Pro: ~45 kg)
  /// After a touchdown in double support, the landing foot's share w of the weight rises from 0
  /// to 1 (smoothstep) over this time, the other foot carrying the rest; one foot in contact
  /// carries it all; standing on both at the start: half each. s
  double load_transfer_time = 0.3;
};

/// LiDAR-inertial odometry (Point-LIO-like): the LiDAR's pose with high-frequency oscillation
/// (larger along y, as the paper observed), slow drift and latency.
/// Plausibility of the defaults (FAST-LIO / Point-LIO class on a walking humanoid): the drift
/// random walk gives an expected final error of sqrt((2² + 2² + 1²) mm²/s · T) ≈ 1.7 cm after the
/// T ≈ 35 s stair walks (~3.8 m of base travel, ~0.45 %; the LIO benchmarks on handheld and
/// aerial data report end-to-end drifts of 0.1-0.5 % of the distance, a humanoid's impacts make
/// it worse, not better), 2-3 times below the leg odometry's (1-1.5 % of the distance with
/// the encoder model's error sources); the white oscillation, 4/12/4 mm per 20 Hz sample, is the
/// centimetre-level high-frequency y oscillation of the paper's Fig. 4.
struct LioParams {
  double rate_hz = 20.0;                                ///< output rate, Hz (10-50)
  double latency = 0.05;                                ///< delay from measurement to arrival, s
  Eigen::Vector3d oscillation{0.004, 0.012, 0.004};     ///< high-frequency oscillation sigma per axis, m
  double oscillation_rot_deg = 0.2;                     ///< orientation noise sigma per axis, deg
  Eigen::Vector3d drift_rate{0.002, 0.002, 0.001};      ///< drift random walk per axis, m per sqrt(s)
  Eigen::Vector3d lidar_in_base{0.05, 0.0, 0.55};       ///< LiDAR mount position in base_link, m
  double lidar_pitch_deg = 0.0;                         ///< LiDAR mount pitch in base_link, deg
};

/// The scripted walk that drives the kinematic robot over the stairs from the ground truth.
struct WalkParams {
  double step_duration = 0.8;      ///< single-support (swing) time per step, s
  double double_support = 0.4;     ///< double-support time between steps, s
  double swing_clearance = 0.06;   ///< swing foot apex above the higher of start and end, m
  double base_height = 0.64;       ///< base height above the stance soles, m (legs reach <= 0.77 standing straight; ~0.68 max on 0.13 m stairs)
  double max_flat_step = 0.30;     ///< longest step on flat ground, m
  double tread_margin = 0.03;      ///< foot kept this far behind the next riser on a tread, m
  std::string gait = "DS";         ///< DS: both feet on each tread; SS: one foot per tread
};

/// The "sim" config section.
struct SimParams {
  DepthCameraParams camera;
  DepthNoiseParams depth_noise;
  ImuParams imu;
  EncoderParams encoders;
  LioParams lio;
  WalkParams walk;
  int seed = 1;  ///< random seed of every noise source
};

inline void registerParams(const ParamRegistry::Scope& s, SimParams& p) {
  s.add("seed", &p.seed, 0, 2147483647, "random seed of every simulated noise source");
  {
    const auto c = s.scope("camera");
    c.add("width", &p.camera.intrinsics.width, 16, 4096, "image width, px");
    c.add("height", &p.camera.intrinsics.height, 16, 4096, "image height, px");
    c.add("fx", &p.camera.intrinsics.fx, 1.0, 1e5, "focal length x, px (L515-like: 460)");
    c.add("fy", &p.camera.intrinsics.fy, 1.0, 1e5, "focal length y, px (L515-like: 460)");
    c.add("cx", &p.camera.intrinsics.cx, 0.0, 4096.0, "principal point x, px");
    c.add("cy", &p.camera.intrinsics.cy, 0.0, 4096.0, "principal point y, px");
    c.add("rate_hz", &p.camera.rate_hz, 1.0, 120.0, "depth frame rate, Hz");
    c.add("min_range", &p.camera.min_range, 0.01, 10.0, "nearest valid depth, m");
    c.add("max_range", &p.camera.max_range, 0.1, 20.0, "farthest valid depth, m");
    c.add("position_in_base", &p.camera.position_in_base, -2.0, 2.0, "optical-frame origin in base_link [x, y, z], m");
    c.add("pitch_down_deg", &p.camera.pitch_down_deg, 0.0, 90.0, "optical axis below base_link's x axis, deg");
    c.check([&p] {
      if (p.camera.min_range >= p.camera.max_range) return std::string("sim.camera.min_range must be < sim.camera.max_range");
      const std::string why = p.camera.intrinsics.validate();
      return why.empty() ? why : "sim.camera: " + why;
    });
  }
  {
    const auto n = s.scope("depth_noise");
    n.add("enabled", &p.depth_noise.enabled, "apply the sensor model (false: exact rendered depth)");
    n.add("sigma_a", &p.depth_noise.sigma_a, 0.0, 0.1, "noise sigma = a + b z^2: a, m");
    n.add("sigma_b", &p.depth_noise.sigma_b, 0.0, 0.1, "noise sigma = a + b z^2: b, 1/m");
    n.add("quantization", &p.depth_noise.quantization, 0.0, 0.05, "depth quantisation step, m (0 = off)");
    n.add("flying_pixel_prob", &p.depth_noise.flying_pixel_prob, 0.0, 1.0, "chance of a mixed depth at a discontinuity");
    n.add("discontinuity", &p.depth_noise.discontinuity, 0.001, 1.0, "depth jump that counts as a discontinuity, m");
    n.add("dark_dropout_prob", &p.depth_noise.dark_dropout_prob, 0.0, 1.0, "dropout chance on dark treads");
    n.add("glossy_dropout_prob", &p.depth_noise.glossy_dropout_prob, 0.0, 1.0, "dropout chance on glossy treads");
    n.add("jitter_rot_deg", &p.depth_noise.jitter_rot_deg, 0.0, 5.0, "camera pose jitter sigma per axis, deg");
    n.add("jitter_trans", &p.depth_noise.jitter_trans, 0.0, 0.05, "camera pose jitter sigma per axis, m");
  }
  {
    const auto i = s.scope("imu");
    i.add("rate_hz", &p.imu.rate_hz, 10.0, 2000.0, "IMU rate, Hz");
    i.add("accel_noise", &p.imu.accel_noise, 0.0, 5.0, "accelerometer white noise sigma per sample, m/s^2");
    i.add("gyro_noise", &p.imu.gyro_noise, 0.0, 1.0, "gyro white noise sigma per sample, rad/s");
    i.add("accel_bias_walk", &p.imu.accel_bias_walk, 0.0, 0.1, "accelerometer bias random walk, m/s^2/sqrt(s)");
    i.add("gyro_bias_walk", &p.imu.gyro_bias_walk, 0.0, 0.01, "gyro bias random walk, rad/s/sqrt(s)");
  }
  {
    const auto e = s.scope("encoders");
    e.add("rate_hz", &p.encoders.rate_hz, 10.0, 2000.0, "joint encoder rate, Hz");
    e.add("noise", &p.encoders.noise, 0.0, 0.05, "joint angle noise sigma, rad");
    e.add("calibration_sigma", &p.encoders.calibration_sigma, 0.0, 0.1,
          "per-joint constant calibration offset sigma, drawn once per seed, rad (0 = off)");
    e.add("backlash", &p.encoders.backlash, 0.0, 0.05, "reducer backlash, full play width, rad (0 = off)");
    e.add("touchdown_slip_forward", &p.encoders.touchdown_slip_forward, -0.05, 0.05,
          "mean foot slip at touchdown along the sole's x, m");
    e.add("touchdown_slip_sigma", &p.encoders.touchdown_slip_sigma, 0.0, 0.05,
          "foot slip at touchdown sigma per horizontal axis, m (0 with forward 0 = off)");
    e.add("touchdown_slip_time", &p.encoders.touchdown_slip_time, 0.001, 0.5, "duration of the slide after touchdown, s");
    e.add("joint_stiffness", &p.encoders.joint_stiffness, 0.0, 1e7, "joint compliance under the stance load, Nm/rad (0 = rigid)");
    e.add("robot_mass", &p.encoders.robot_mass, 1.0, 500.0, "mass carried by the legs (stance load), kg");
    e.add("load_transfer_time", &p.encoders.load_transfer_time, 0.001, 5.0,
          "weight transfer to the landing foot in double support, s");
  }
  {
    const auto l = s.scope("lio");
    l.add("rate_hz", &p.lio.rate_hz, 1.0, 100.0, "LIO output rate, Hz (Point-LIO: 10-50)");
    l.add("latency", &p.lio.latency, 0.0, 1.0, "LIO delay from measurement to arrival, s");
    l.add("oscillation", &p.lio.oscillation, 0.0, 0.2, "high-frequency oscillation sigma [x, y, z], m");
    l.add("oscillation_rot_deg", &p.lio.oscillation_rot_deg, 0.0, 5.0, "orientation noise sigma per axis, deg");
    l.add("drift_rate", &p.lio.drift_rate, 0.0, 0.1, "drift random walk [x, y, z], m/sqrt(s)");
    l.add("lidar_in_base", &p.lio.lidar_in_base, -2.0, 2.0, "LiDAR position in base_link [x, y, z], m");
    l.add("lidar_pitch_deg", &p.lio.lidar_pitch_deg, -90.0, 90.0, "LiDAR mount pitch in base_link, deg");
  }
  {
    const auto w = s.scope("walk");
    w.add("step_duration", &p.walk.step_duration, 0.2, 5.0, "swing time per step, s");
    w.add("double_support", &p.walk.double_support, 0.0, 5.0, "double-support time between steps, s");
    w.add("swing_clearance", &p.walk.swing_clearance, 0.01, 0.3, "swing apex above the higher sole, m");
    w.add("base_height", &p.walk.base_height, 0.4, 1.0, "base height above the stance soles, m");
    w.add("max_flat_step", &p.walk.max_flat_step, 0.05, 0.6, "longest step on flat ground, m");
    w.add("tread_margin", &p.walk.tread_margin, 0.0, 0.1, "foot kept this far from the tread's front edge, m");
    w.add("gait", &p.walk.gait, {"DS", "SS"}, "DS: both feet on each tread; SS: one foot per tread");
  }
}

}  // namespace polygmap::sim
