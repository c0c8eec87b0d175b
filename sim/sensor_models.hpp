#pragma once
/// @file Noise models of the robot's proprioceptive sensors and the LIO, fed with ground-truth
/// robot states (a ScriptedWalk or any other source). Each model owns its random stream, seeded
/// from (seed, model), so a run is reproducible sample for sample.

#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "polygmap/core/humanoid_kinematics.hpp"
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
  /// The next sample from the true specific force (m/s^2) and angular rate (rad/s) in the IMU
  /// frame (e.g. a physics engine's accelerometer and gyro), with this model's bias and noise.
  /// Throws InputError for non-finite readings or a time not after the previous sample's.
  ImuSample measure(Timestamp t, const Eigen::Vector3d& specific_force, const Eigen::Vector3d& rate);
  const Eigen::Vector3d& accelBias() const { return b_a_; }
  const Eigen::Vector3d& gyroBias() const { return b_g_; }

 private:
  ImuSample corrupt(Timestamp t, const Eigen::Vector3d& specific_force, const Eigen::Vector3d& rate);
  ImuParams p_;
  GaussianStream rng_;
  Eigen::Vector3d b_a_ = Eigen::Vector3d::Zero(), b_g_ = Eigen::Vector3d::Zero();
  Timestamp t_last_ = -1.0;
};

/// Joint encoders of a real leg, read on the ground-truth robot state, with the error sources
/// that make real leg odometry drift (parameters: `EncoderParams`):
///  - foot slip at touchdown: the ground truth plants each foot exactly where planned; the model
///    lets the landing sole skid horizontally by a displacement d (drawn per touchdown, in the
///    sole's heading frame) over the first touchdown_slip_time s of the stance (smoothstep), hold
///    it for the rest of the stance and return to the planned swing path within 0.15 s after
///    lift-off. The leg joints are those of the slipped configuration: the sole's pose in the
///    base moved by ᴮR_ᵂ d(t) at the same orientation (Newton on the sole Jacobian from the
///    ground-truth angles), with rates including the slide. The base still moves exactly as the
///    ground truth says, so the base pose remains the truth to compare against;
///  - joint compliance: the output deflects under the stance load by τ/k (τ = −Jᵀ F, F the
///    foot's share w of the weight, w from the contact sequence), unseen by the motor-side
///    encoder: the motor angle is q − Jᵀ F / k (rates unaffected);
///  - backlash: the motor-side reading m follows the output angle q through a play operator,
///    m ← clamp(m, q − b/2, q + b/2) (b = backlash); its rate is q̇ while the play is engaged
///    and 0 while the motor crosses the gap;
///  - calibration: a constant per-joint offset δ_i ~ N(0, calibration_sigma²) drawn once from its
///    own random stream;
///  - white noise: angle + N(0, noise²); rate + N(0, (√2 · noise · rate_hz)²), the noise a finite
///    difference of consecutive noisy angles would have.
/// Reading = m + δ + noise. Each source has its own random stream, so switching one on or off
/// leaves the others' sequences unchanged. Samples must come in time order (equal times allowed).
class EncoderModel {
 public:
  /// `dims`: the robot whose legs the slip moves (its sole Jacobian; the ground truth's robot).
  EncoderModel(const EncoderParams& params, uint64_t seed, const HumanoidDimensions& dims = HumanoidDimensions());
  /// The reading for a state at or after the previous call's. Throws InputError for a
  /// non-finite state or a time going backwards.
  JointSample sample(const RobotState& state);
  /// The reading of joints whose true (output) angles and rates are q, dq (a physics engine's:
  /// its contacts slip and its loads act for real, so the synthesised slip and compliance are not
  /// added): backlash, calibration and white noise only. Same time rule as sample().
  JointSample measure(Timestamp t, const LegJointVector& q, const LegJointVector& dq);
  /// The calibration offsets δ added to every angle reading, rad (zero when calibration_sigma = 0).
  const LegJointVector& calibrationOffsets() const { return offsets_; }
  /// The current slip of a sole away from the ground truth's sole, world, m.
  Eigen::Vector3d soleSlip(Side side) const { return feet_[static_cast<int>(side)].slip; }
  /// Touchdowns seen so far (each drew one slip when slip is on).
  int touchdowns() const { return touchdowns_; }
  /// The true joint angles and rates of the slipped robot at the last sample (before compliance,
  /// backlash, calibration and noise).
  const JointSample& slippedJoints() const { return slipped_; }
  /// The share of the weight each foot carried at the last sample [left, right].
  const std::array<double, 2>& loadShare() const { return load_; }

 private:
  struct FootSlip {
    bool in_contact = true;
    Timestamp t_event = 0.0;  ///< last touchdown or lift-off
    bool sliding_in = false;  ///< in stance (towards `to`) or returning in swing (towards 0)
    Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
    Eigen::Vector3d slip = Eigen::Vector3d::Zero(), slip_rate = Eigen::Vector3d::Zero();
  };
  void updateSlip(const RobotState& s);
  void slipJoints(const RobotState& s, LegJointVector& q, LegJointVector& dq) const;
  void updateLoad(const RobotState& s);
  /// Backlash, calibration and noise on the motor-side angles and the joints' rates.
  JointSample read(Timestamp t, const LegJointVector& q_motor, const LegJointVector& rate);

  EncoderParams p_;
  HumanoidKinematics kin_;
  GaussianStream rng_, slip_rng_;
  LegJointVector offsets_ = LegJointVector::Zero();
  LegJointVector motor_ = LegJointVector::Zero();  ///< backlash play state (motor-side angle)
  std::array<FootSlip, 2> feet_{};
  std::array<double, 2> load_{0.5, 0.5};
  int last_touchdown_ = -1;          ///< side that touched down last (-1: none yet)
  Timestamp t_touchdown_ = 0.0;
  int touchdowns_ = 0;
  bool started_ = false;
  Timestamp t_last_ = -1.0;
  JointSample slipped_;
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
/// `dims`: the robot of the ground truth (the encoder model's foot slip moves its legs).
SensorStreams simulateSensors(const RobotStateSource& source, Timestamp duration, const SimParams& params,
                              const HumanoidDimensions& dims = HumanoidDimensions());

}  // namespace polygmap::sim
