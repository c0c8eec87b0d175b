#include "sim/sensor_models.hpp"

#include <cmath>
#include <sstream>

#include "polygmap/core/error.hpp"

namespace polygmap::sim {
namespace {

constexpr uint64_t kImuStream = 1, kEncoderStream = 2, kLioStream = 3;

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

GaussianStream::GaussianStream(uint64_t seed, uint64_t stream_id) {
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), static_cast<uint32_t>(stream_id),
                    0x9e3779b9u};
  rng_.seed(seq);
}

double GaussianStream::operator()() {
  if (has_cached_) {
    has_cached_ = false;
    return cached_;
  }
  constexpr double k53 = 1.0 / 9007199254740992.0;  // 2^-53
  const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * k53;  // (0, 1]: log is finite
  const double u2 = static_cast<double>(rng_() >> 11) * k53;          // [0, 1)
  const double r = std::sqrt(-2.0 * std::log(u1));
  cached_ = r * std::sin(2.0 * M_PI * u2);
  has_cached_ = true;
  return r * std::cos(2.0 * M_PI * u2);
}

Eigen::Vector3d GaussianStream::vec3() {
  const double x = (*this)(), y = (*this)(), z = (*this)();
  return {x, y, z};
}

ImuModel::ImuModel(const ImuParams& params, uint64_t seed) : p_(params), rng_(seed, kImuStream) {}

ImuSample ImuModel::sample(const RobotState& s) {
  checkState(s, t_last_, "imu model");
  if (t_last_ >= 0.0) {
    const double sq = std::sqrt(s.t - t_last_);
    b_a_ += p_.accel_bias_walk * sq * rng_.vec3();
    b_g_ += p_.gyro_bias_walk * sq * rng_.vec3();
  }
  t_last_ = s.t;
  ImuSample out;
  out.t = s.t;
  const Eigen::Matrix3d R = s.T_world_base.R();
  // Specific force: what an accelerometer reads, the reaction to gravity included.
  out.accel = R.transpose() * (s.a_world + Eigen::Vector3d(0, 0, kGravity)) + b_a_ + p_.accel_noise * rng_.vec3();
  out.gyro = s.omega_body + b_g_ + p_.gyro_noise * rng_.vec3();
  return out;
}

EncoderModel::EncoderModel(const EncoderParams& params, uint64_t seed) : p_(params), rng_(seed, kEncoderStream) {}

JointSample EncoderModel::sample(const RobotState& s) {
  checkState(s, -1.0, "encoder model");
  JointSample out;
  out.t = s.t;
  const double rate_sigma = std::sqrt(2.0) * p_.noise * p_.rate_hz;
  for (int i = 0; i < kNumLegJoints; ++i) {
    out.q[i] = s.q[i] + p_.noise * rng_();
    out.dq[i] = s.dq[i] + rate_sigma * rng_();
  }
  return out;
}

LioModel::LioModel(const LioParams& params, uint64_t seed)
    : p_(params), T_base_lidar_(lidarInBase(params)), rng_(seed, kLioStream) {}

Pose LioModel::lidarInBase(const LioParams& p) {
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(p.lidar_pitch_deg * M_PI / 180.0, Eigen::Vector3d::UnitY())),
              p.lidar_in_base);
}

LioSample LioModel::sample(const RobotState& s) {
  checkState(s, t_last_, "lio model");
  if (t_last_ >= 0.0) drift_ += p_.drift_rate.cwiseProduct(rng_.vec3()) * std::sqrt(s.t - t_last_);
  t_last_ = s.t;
  const Pose truth = s.T_world_base * T_base_lidar_;
  const Eigen::Matrix3d R_heading = Eigen::AngleAxisd(s.T_world_base.yaw(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d osc = R_heading * p_.oscillation.cwiseProduct(rng_.vec3());
  const Eigen::Vector3d dtheta = (p_.oscillation_rot_deg * M_PI / 180.0) * rng_.vec3();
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
