#include "sim/sensor_models.hpp"

#include <cmath>
#include <sstream>

#include "polygmap/core/error.hpp"

namespace polygmap::sim {
namespace {

// One independent random stream per model, from the run's seed.
std::mt19937_64 stream(uint64_t seed, uint64_t model) {
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), static_cast<uint32_t>(model),
                    0x9e3779b9u};
  return std::mt19937_64(seq);
}

Eigen::Vector3d gaussian3(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double x = n(rng), y = n(rng), z = n(rng);
  return {x, y, z};
}

void checkState(const RobotState& s, Timestamp t_last, const char* who) {
  const bool finite = isValidTimestamp(s.t) && s.T_world_base.isFinite() && s.a_world.allFinite() &&
                      s.omega_body.allFinite() && s.q.allFinite() && s.dq.allFinite();
  if (!finite) throw InputError(std::string(who) + ": robot state is not finite or has a negative time");
  if (s.t <= t_last) {
    std::ostringstream os;
    os << who << ": sample time " << s.t << " s is not after the previous " << t_last << " s";
    throw InputError(os.str());
  }
}

}  // namespace

ImuModel::ImuModel(const ImuParams& params, uint64_t seed) : p_(params), rng_(stream(seed, 1)) {}

ImuSample ImuModel::sample(const RobotState& s) {
  checkState(s, t_last_, "imu model");
  if (t_last_ >= 0.0) {
    const double sq = std::sqrt(s.t - t_last_);
    b_a_ += p_.accel_bias_walk * sq * gaussian3(rng_);
    b_g_ += p_.gyro_bias_walk * sq * gaussian3(rng_);
  }
  t_last_ = s.t;
  ImuSample out;
  out.t = s.t;
  const Eigen::Matrix3d R = s.T_world_base.R();
  // Specific force: what an accelerometer reads, the reaction to gravity included.
  out.accel = R.transpose() * (s.a_world + Eigen::Vector3d(0, 0, kGravity)) + b_a_ + p_.accel_noise * gaussian3(rng_);
  out.gyro = s.omega_body + b_g_ + p_.gyro_noise * gaussian3(rng_);
  return out;
}

EncoderModel::EncoderModel(const EncoderParams& params, uint64_t seed) : p_(params), rng_(stream(seed, 2)) {}

JointSample EncoderModel::sample(const RobotState& s) {
  checkState(s, -1.0, "encoder model");
  std::normal_distribution<double> n(0.0, 1.0);
  JointSample out;
  out.t = s.t;
  const double rate_sigma = std::sqrt(2.0) * p_.noise * p_.rate_hz;
  for (int i = 0; i < kNumLegJoints; ++i) {
    out.q[i] = s.q[i] + p_.noise * n(rng_);
    out.dq[i] = s.dq[i] + rate_sigma * n(rng_);
  }
  return out;
}

LioModel::LioModel(const LioParams& params, uint64_t seed)
    : p_(params), T_base_lidar_(lidarInBase(params)), rng_(stream(seed, 3)) {}

Pose LioModel::lidarInBase(const LioParams& p) {
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(p.lidar_pitch_deg * M_PI / 180.0, Eigen::Vector3d::UnitY())),
              p.lidar_in_base);
}

LioSample LioModel::sample(const RobotState& s) {
  checkState(s, t_last_, "lio model");
  if (t_last_ >= 0.0) drift_ += p_.drift_rate.cwiseProduct(gaussian3(rng_)) * std::sqrt(s.t - t_last_);
  t_last_ = s.t;
  const Pose truth = s.T_world_base * T_base_lidar_;
  const Eigen::Matrix3d R_heading = Eigen::AngleAxisd(s.T_world_base.yaw(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d osc = R_heading * p_.oscillation.cwiseProduct(gaussian3(rng_));
  const Eigen::Vector3d dtheta = (p_.oscillation_rot_deg * M_PI / 180.0) * gaussian3(rng_);
  LioSample out;
  out.t = s.t;
  out.t_arrival = s.t + p_.latency;
  out.T_world_lidar = Pose(truth.R() * so3Exp(dtheta), truth.translation + drift_ + osc);
  return out;
}

ContactSample contactSample(const RobotState& s) {
  ContactSample c;
  c.t = s.t;
  c.in_contact = s.in_contact;
  return c;
}

SensorStreams simulateSensors(const RobotStateSource& source, Timestamp duration, const SimParams& params) {
  if (!source) throw InputError("simulate sensors: no robot state source");
  if (!std::isfinite(duration) || duration < 0.0) throw InputError("simulate sensors: duration must be finite and >= 0");
  const uint64_t seed = static_cast<uint64_t>(params.seed);
  SensorStreams out;
  ImuModel imu(params.imu, seed);
  EncoderModel enc(params.encoders, seed);
  LioModel lio(params.lio, seed);
  auto times = [duration](double rate) {
    std::vector<Timestamp> t;
    const long n = static_cast<long>(std::floor(duration * rate + 1e-9));
    for (long k = 0; k <= n; ++k) t.push_back(static_cast<double>(k) / rate);
    return t;
  };
  for (Timestamp t : times(params.imu.rate_hz)) out.imu.push_back(imu.sample(source(t)));
  for (Timestamp t : times(params.encoders.rate_hz)) {
    const RobotState s = source(t);
    out.joints.push_back(enc.sample(s));
    out.contacts.push_back(contactSample(s));
  }
  for (Timestamp t : times(params.lio.rate_hz)) out.lio.push_back(lio.sample(source(t)));
  return out;
}

}  // namespace polygmap::sim
