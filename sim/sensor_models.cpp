#include "sim/sensor_models.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "polygmap/core/error.hpp"

namespace polygmap::sim {
namespace {

constexpr uint64_t kImuStream = 1, kEncoderStream = 2, kLioStream = 3, kCalibrationStream = 4, kSlipStream = 5;

/// Time after lift-off in which a slipped sole returns to the planned swing path, s (shorter than
/// any swing the walk allows, 0.2 s, so every touchdown lands where planned).
constexpr double kSlipReturnTime = 0.15;

/// Cubic smoothstep on [0, 1] and its derivative.
double smoothstep(double u) { return u <= 0 ? 0.0 : u >= 1 ? 1.0 : u * u * (3.0 - 2.0 * u); }
double smoothstepRate(double u) { return u <= 0 || u >= 1 ? 0.0 : 6.0 * u * (1.0 - u); }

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
  // Specific force: what an accelerometer reads, the reaction to gravity included.
  const Eigen::Matrix3d R = s.T_world_base.R();
  return corrupt(s.t, R.transpose() * (s.a_world + Eigen::Vector3d(0, 0, kGravity)), s.omega_body);
}

ImuSample ImuModel::measure(Timestamp t, const Eigen::Vector3d& specific_force, const Eigen::Vector3d& rate) {
  if (!isValidTimestamp(t) || !specific_force.allFinite() || !rate.allFinite()) {
    throw InputError("imu model: reading is not finite or has a negative time");
  }
  if (t <= t_last_) {
    std::ostringstream os;
    os << "imu model: sample time " << t << " s is not after the previous " << t_last_ << " s";
    throw InputError(os.str());
  }
  return corrupt(t, specific_force, rate);
}

ImuSample ImuModel::corrupt(Timestamp t, const Eigen::Vector3d& specific_force, const Eigen::Vector3d& rate) {
  if (t_last_ >= 0.0) {
    const double sq = std::sqrt(t - t_last_);
    b_a_ += p_.accel_bias_walk * sq * rng_.vec3();
    b_g_ += p_.gyro_bias_walk * sq * rng_.vec3();
  }
  t_last_ = t;
  ImuSample out;
  out.t = t;
  out.accel = specific_force + b_a_ + p_.accel_noise * rng_.vec3();
  out.gyro = rate + b_g_ + p_.gyro_noise * rng_.vec3();
  return out;
}

EncoderModel::EncoderModel(const EncoderParams& params, uint64_t seed, const HumanoidDimensions& dims)
    : p_(params), kin_(dims), rng_(seed, kEncoderStream), slip_rng_(seed, kSlipStream) {
  GaussianStream cal(seed, kCalibrationStream);
  for (int i = 0; i < kNumLegJoints; ++i) offsets_[i] = p_.calibration_sigma * cal();
}

void EncoderModel::updateSlip(const RobotState& s) {
  const bool slip_on = p_.touchdown_slip_sigma > 0.0 || p_.touchdown_slip_forward != 0.0;
  for (int side = 0; side < 2; ++side) {
    FootSlip& f = feet_[side];
    const bool contact = s.in_contact[side];
    if (!started_) {
      f.in_contact = contact;
      continue;
    }
    if (contact && !f.in_contact) {
      // Touchdown: a new slide from wherever the sole is towards slip + d, d in the sole's
      // heading frame (x along the toes, projected on the ground).
      Eigen::Vector3d x = s.T_world_sole[side].R().col(0);
      x.z() = 0.0;
      x = x.norm() > 1e-9 ? Eigen::Vector3d(x.normalized()) : Eigen::Vector3d::UnitX();
      const Eigen::Vector3d y(-x.y(), x.x(), 0.0);
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      if (slip_on) {
        const double ex = slip_rng_(), ey = slip_rng_();
        d = (p_.touchdown_slip_forward + p_.touchdown_slip_sigma * ex) * x + p_.touchdown_slip_sigma * ey * y;
      }
      f.from = f.slip;
      f.to = f.slip + d;
      f.t_event = s.t;
      f.sliding_in = true;
      ++touchdowns_;
      last_touchdown_ = side;
      t_touchdown_ = s.t;
    } else if (!contact && f.in_contact) {
      // Lift-off: the swing returns to the planned path.
      f.from = f.slip;
      f.to.setZero();
      f.t_event = s.t;
      f.sliding_in = false;
    }
    f.in_contact = contact;
    const double T = f.sliding_in ? p_.touchdown_slip_time : kSlipReturnTime;
    const double u = (s.t - f.t_event) / T;
    f.slip = f.from + smoothstep(u) * (f.to - f.from);
    f.slip_rate = (smoothstepRate(u) / T) * (f.to - f.from);
  }
}

void EncoderModel::slipJoints(const RobotState& s, LegJointVector& q, LegJointVector& dq) const {
  const Eigen::Matrix3d Rt = s.T_world_base.R().transpose();
  for (int side = 0; side < 2; ++side) {
    const FootSlip& f = feet_[side];
    if (f.slip.isZero(0.0) && f.slip_rate.isZero(0.0)) continue;
    const Side sd = static_cast<Side>(side);
    LegAngles ql = q.segment<6>(6 * side);
    const Pose target(kin_.soleInBase(sd, ql).rotation, kin_.soleInBase(sd, ql).translation + Rt * f.slip);
    // Newton on the sole Jacobian from the ground-truth angles (millimetre moves: two iterations
    // reach ~1e-12 m; no branch switch as closed-form IK could make).
    for (int it = 0; it < 3; ++it) {
      const Pose cur = kin_.soleInBase(sd, ql);
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = target.translation - cur.translation;
      e.tail<3>() = so3Log(target.R() * cur.R().transpose());
      if (e.norm() < 1e-13) break;
      ql += kin_.soleJacobian(sd, ql).partialPivLu().solve(e);
    }
    q.segment<6>(6 * side) = ql;
    if (!f.slip_rate.isZero(0.0)) {
      Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Zero();
      v.head<3>() = Rt * f.slip_rate;
      dq.segment<6>(6 * side) += kin_.soleJacobian(sd, ql).partialPivLu().solve(v);
    }
  }
}

void EncoderModel::updateLoad(const RobotState& s) {
  // The latest touchdown was registered by updateSlip before this runs.
  const bool l = s.in_contact[0], r = s.in_contact[1];
  if (l != r) {
    load_ = {l ? 1.0 : 0.0, r ? 1.0 : 0.0};
  } else if (!l) {
    load_ = {0.0, 0.0};  // both in the air (not in a walk; no load)
  } else if (last_touchdown_ >= 0) {
    const double w = smoothstep((s.t - t_touchdown_) / p_.load_transfer_time);
    load_[last_touchdown_] = w;
    load_[1 - last_touchdown_] = 1.0 - w;
  } else {
    load_ = {0.5, 0.5};
  }
}

JointSample EncoderModel::sample(const RobotState& s) {
  checkState(s, -1.0, "encoder model");
  if (s.t < t_last_) {
    std::ostringstream os;
    os << "encoder model: sample time " << s.t << " s is before the previous " << t_last_ << " s";
    throw InputError(os.str());
  }
  t_last_ = s.t;
  updateSlip(s);
  slipped_.t = s.t;
  slipped_.q = s.q;
  slipped_.dq = s.dq;
  slipJoints(s, slipped_.q, slipped_.dq);
  updateLoad(s);
  // Compliance: the motor angle is the output's minus the deflection Jᵀ F / k.
  LegJointVector q_motor = slipped_.q;
  if (p_.joint_stiffness > 0.0) {
    const Eigen::Matrix3d Rt = s.T_world_base.R().transpose();
    for (int side = 0; side < 2; ++side) {
      if (load_[side] <= 0.0) continue;
      const Side sd = static_cast<Side>(side);
      Eigen::Matrix<double, 6, 1> wrench = Eigen::Matrix<double, 6, 1>::Zero();
      wrench.head<3>() = Rt * Eigen::Vector3d(0.0, 0.0, load_[side] * p_.robot_mass * kGravity);
      const LegAngles ql = slipped_.q.segment<6>(6 * side);
      q_motor.segment<6>(6 * side) -= kin_.soleJacobian(sd, ql).transpose() * wrench / p_.joint_stiffness;
    }
  }
  return read(s.t, q_motor, slipped_.dq);
}

JointSample EncoderModel::measure(Timestamp t, const LegJointVector& q, const LegJointVector& dq) {
  if (!isValidTimestamp(t) || !q.allFinite() || !dq.allFinite()) throw InputError("encoder model: reading is not finite or has a negative time");
  if (t < t_last_) {
    std::ostringstream os;
    os << "encoder model: sample time " << t << " s is before the previous " << t_last_ << " s";
    throw InputError(os.str());
  }
  t_last_ = t;
  slipped_.t = t;
  slipped_.q = q;
  slipped_.dq = dq;
  return read(t, q, dq);
}

JointSample EncoderModel::read(Timestamp t, const LegJointVector& q_motor, const LegJointVector& rate) {
  if (!started_) motor_ = q_motor;  // the play starts centred
  started_ = true;
  JointSample out;
  out.t = t;
  const double rate_sigma = std::sqrt(2.0) * p_.noise * p_.rate_hz;
  const double half_play = 0.5 * p_.backlash;
  for (int i = 0; i < kNumLegJoints; ++i) {
    double motor_rate = rate[i];
    if (half_play > 0.0) {
      const double before = motor_[i];
      motor_[i] = std::clamp(motor_[i], q_motor[i] - half_play, q_motor[i] + half_play);
      if (motor_[i] == before) motor_rate = 0.0;  // crossing the gap: the output does not follow
    } else {
      motor_[i] = q_motor[i];
    }
    out.q[i] = motor_[i] + offsets_[i] + p_.noise * rng_();
    out.dq[i] = motor_rate + rate_sigma * rng_();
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

SensorStreams simulateSensors(const RobotStateSource& source, Timestamp duration, const SimParams& params,
                              const HumanoidDimensions& dims) {
  if (!source) throw InputError("simulate sensors: no robot state source");
  if (!std::isfinite(duration) || duration < 0.0) throw InputError("simulate sensors: duration must be finite and >= 0");
  const uint64_t seed = static_cast<uint64_t>(params.seed);
  SensorStreams out;
  ImuModel imu(params.imu, seed);
  EncoderModel enc(params.encoders, seed, dims);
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
