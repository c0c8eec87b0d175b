#pragma once
/// @file Noise models of the robot's proprioceptive sensors and the LIO, fed with ground-truth
/// robot states (a ScriptedWalk or any other source). Each model owns its random stream, seeded
/// from (seed, model), so a run is reproducible sample for sample.

#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "polygmap/core/sensor_data.hpp"
#include "sim/scripted_walk.hpp"
#include "sim/sim_params.hpp"

namespace polygmap::sim {

/// Standard gravity used by the simulator, m/s^2 (world -z).
constexpr double kGravity = 9.81;

/// Standard normal numbers: a 64-bit Mersenne Twister (seeded through std::seed_seq from the run's
/// seed and a stream id) and the Box-Muller transform, so the sequence is the same with any
/// standard library (std::normal_distribution's algorithm is implementation-defined).
class GaussianStream {
 public:
  GaussianStream(uint64_t seed, uint64_t stream_id);
  double operator()();
  Eigen::Vector3d vec3();

 private:
  std::mt19937_64 rng_;
  double cached_ = 0.0;
  bool has_cached_ = false;
};

/// Any source of ground-truth robot states (e.g. `[&](Timestamp t) { return walk.at(t); }`).
using RobotStateSource = std::function<RobotState(Timestamp)>;

/// IMU rigidly at the base origin with the base's axes (IMU frame = base_link).
/// accel = ᴮR_ᵂ (ᵂa + g ẑ) + b_a + n_a, gyro = ᴮω + b_g + n_g, with white noise n ~ N(0, σ²) per
/// sample (σ = accel_noise / gyro_noise) and biases doing a random walk from 0:
/// b(t_k) = b(t_{k-1}) + σ_walk √(t_k − t_{k−1}) ξ, ξ ~ N(0, I).
class ImuModel {
 public:
  ImuModel(const ImuParams& params, uint64_t seed);
  /// The next sample, for a state at a time after the previous call's. Throws InputError for a
  /// non-finite state or a time going backwards.
  ImuSample sample(const RobotState& state);
  const Eigen::Vector3d& accelBias() const { return b_a_; }
  const Eigen::Vector3d& gyroBias() const { return b_g_; }

 private:
  ImuParams p_;
  GaussianStream rng_;
  Eigen::Vector3d b_a_ = Eigen::Vector3d::Zero(), b_g_ = Eigen::Vector3d::Zero();
  Timestamp t_last_ = -1.0;
};

/// Joint encoders: q + N(0, noise²) per joint; rates dq + N(0, (√2 · noise · rate_hz)²), the
/// noise a finite difference of consecutive noisy angles would have.
class EncoderModel {
 public:
  EncoderModel(const EncoderParams& params, uint64_t seed);
  JointSample sample(const RobotState& state);

 private:
  EncoderParams p_;
  GaussianStream rng_;
};

/// LiDAR-inertial odometry: the LiDAR's pose ᵂT_lidar = ᵂT_base · ᴮT_lidar, corrupted by
///  - a slow drift: a position random walk, per world axis σ = drift_rate √Δt per sample;
///  - high-frequency oscillation: white position noise per sample, σ = oscillation per axis of
///    the robot's heading frame (x forward, y left, z up; the paper saw it larger along y), and a
///    white rotation noise exp(δθ) on the right, δθ ~ N(0, oscillation_rot_deg²) per axis;
/// and delivered late: t_arrival = t + latency.
class LioModel {
 public:
  LioModel(const LioParams& params, uint64_t seed);
  /// ᴮT_lidar: the mount extrinsic (lidar_in_base, pitched by lidar_pitch_deg about base y).
  static Pose lidarInBase(const LioParams& params);
  LioSample sample(const RobotState& state);
  const Eigen::Vector3d& drift() const { return drift_; }

 private:
  LioParams p_;
  Pose T_base_lidar_;
  GaussianStream rng_;
  Eigen::Vector3d drift_ = Eigen::Vector3d::Zero();
  Timestamp t_last_ = -1.0;
};

/// Foot contact flags straight from the ground truth (the kinematic robot's feet are either
/// planted or swinging).
ContactSample contactSample(const RobotState& state);

/// Every proprioceptive stream of one run.
struct SensorStreams {
  std::vector<ImuSample> imu;           ///< at imu.rate_hz
  std::vector<JointSample> joints;      ///< at encoders.rate_hz
  std::vector<ContactSample> contacts;  ///< at encoders.rate_hz (same stamps as joints)
  std::vector<LioSample> lio;           ///< at lio.rate_hz, stamped at measurement time
};

/// Samples `source` on [0, duration] at each sensor's rate (t_k = k / rate) with the models
/// above, seeded from params.seed. Deterministic for a seed.
SensorStreams simulateSensors(const RobotStateSource& source, Timestamp duration, const SimParams& params);

}  // namespace polygmap::sim
