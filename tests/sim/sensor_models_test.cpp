#include <gtest/gtest.h>

#include "tests/sim/sample_stats.hpp"

#include <cmath>

#include "polygmap/core/error.hpp"
#include "sim/sensor_models.hpp"
#include "sim/stair_scene.hpp"

using namespace polygmap;
using namespace polygmap::sim;

namespace {

/// A robot standing still with the given base pose.
RobotState still(Timestamp t, const Pose& T = Pose::identity()) {
  RobotState s;
  s.t = t;
  s.T_world_base = T;
  return s;
}

using test::stddev;

double rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / v.size());
}

ImuParams quietImu() {
  ImuParams p;
  p.accel_noise = p.gyro_noise = p.accel_bias_walk = p.gyro_bias_walk = 0.0;
  return p;
}

LioParams quietLio() {
  LioParams p;
  p.oscillation.setZero();
  p.oscillation_rot_deg = 0.0;
  p.drift_rate.setZero();
  return p;
}

/// Encoders with every leg-odometry error source off (white noise as given).
EncoderParams plainEncoders(double noise) {
  EncoderParams p;
  p.noise = noise;
  p.calibration_sigma = p.backlash = p.touchdown_slip_forward = p.touchdown_slip_sigma = p.joint_stiffness = 0.0;
  return p;
}

const ScriptedWalk& stairsWalk() {
  static const ScriptedWalk walk = [] {
    StairSpec spec;
    return ScriptedWalk(buildStairScene(spec), Pose::fromXYZYaw(-0.8, 0, 0, 0), WalkParams());
  }();
  return walk;
}

}  // namespace

TEST(ImuModel, AtRestReadsPlusGAlongZ) {
  ImuModel imu(quietImu(), 1);
  const ImuSample s = imu.sample(still(0.0));
  EXPECT_NEAR((s.accel - Eigen::Vector3d(0, 0, kGravity)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.gyro.norm(), 0.0, 1e-12);
  // Tilted at rest: gravity's reaction seen in the base frame.
  const Pose T = Pose::fromXYZRPY(1, 2, 3, 0.3, -0.2, 1.0);
  const ImuSample t = imu.sample(still(0.002, T));
  EXPECT_NEAR((t.accel - T.R().transpose() * Eigen::Vector3d(0, 0, kGravity)).norm(), 0.0, 1e-12);
  // With noise on, the mean over many samples is still +g z.
  ImuModel noisy(ImuParams(), 2);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const int n = 5000;
  for (int k = 0; k < n; ++k) mean += noisy.sample(still(k * 0.002)).accel / n;
  EXPECT_NEAR(mean.z(), kGravity, 5 * 0.02 / std::sqrt(n) + 0.01);
  EXPECT_NEAR(mean.x(), 0.0, 5 * 0.02 / std::sqrt(n) + 0.01);
}

TEST(ImuModel, WhiteNoiseSigmaWithin10Percent) {
  ImuParams p = quietImu();
  p.accel_noise = 0.05;
  p.gyro_noise = 0.003;
  ImuModel imu(p, 3);
  std::vector<double> ax, gy;
  for (int k = 0; k < 20000; ++k) {
    const ImuSample s = imu.sample(still(k * 0.002));
    ax.push_back(s.accel.x());
    ax.push_back(s.accel.z() - kGravity);
    gy.push_back(s.gyro.y());
  }
  EXPECT_NEAR(stddev(ax), 0.05, 0.005);
  EXPECT_NEAR(stddev(gy), 0.003, 0.0003);
}

TEST(ImuModel, BiasRandomWalkGrowsAsSigmaSqrtT) {
  ImuParams p = quietImu();
  p.accel_bias_walk = 1e-3;
  p.gyro_bias_walk = 2e-4;
  const double T = 4.0;
  std::vector<double> ba, bg;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    ImuModel imu(p, seed);
    ImuSample last;
    for (int k = 0; k <= 2000; ++k) last = imu.sample(still(k * 0.002));
    for (int i = 0; i < 3; ++i) {
      ba.push_back(imu.accelBias()[i]);
      bg.push_back(imu.gyroBias()[i]);
    }
    // With white noise off the reading is truth + bias.
    EXPECT_NEAR((last.accel - Eigen::Vector3d(0, 0, kGravity) - imu.accelBias()).norm(), 0.0, 1e-12);
  }
  EXPECT_NEAR(rms(ba), 1e-3 * std::sqrt(T), 0.1 * 1e-3 * std::sqrt(T));
  EXPECT_NEAR(rms(bg), 2e-4 * std::sqrt(T), 0.1 * 2e-4 * std::sqrt(T));
}

TEST(ImuModel, MatchesTheTrajectorysSecondDerivative) {
  // Noise off: accel = R^T (d^2 p / dt^2 + g z) and gyro = body rate, checked against central
  // differences of the walk's base pose.
  const ScriptedWalk& walk = stairsWalk();
  ImuModel imu(quietImu(), 4);
  const double h = 1e-3;
  double ea = 0, eg = 0, amax = 0;
  for (double t = 0.5; t < walk.duration() - 0.5; t += 0.1) {
    const RobotState m = walk.at(t - h), c = walk.at(t), p = walk.at(t + h);
    const ImuSample s = imu.sample(c);
    const Eigen::Vector3d a_fd = (p.T_world_base.translation - 2 * c.T_world_base.translation + m.T_world_base.translation) / (h * h);
    const Eigen::Vector3d f = c.T_world_base.R().transpose() * (a_fd + Eigen::Vector3d(0, 0, kGravity));
    ea = std::max(ea, (s.accel - f).norm());
    amax = std::max(amax, a_fd.norm());
    const Eigen::Vector3d w_fd = so3Log(m.T_world_base.R().transpose() * p.T_world_base.R()) / (2 * h);
    eg = std::max(eg, (s.gyro - w_fd).norm());
  }
  EXPECT_GT(amax, 0.1);
  EXPECT_LT(ea, 1e-3);
  EXPECT_LT(eg, 1e-4);
}

TEST(ImuModel, RejectsBadInput) {
  ImuModel imu(ImuParams(), 1);
  imu.sample(still(1.0));
  EXPECT_THROW(imu.sample(still(0.5)), InputError);  // backwards
  EXPECT_THROW(imu.sample(still(1.0)), InputError);  // repeated
  RobotState bad = still(2.0);
  bad.a_world.x() = std::nan("");
  EXPECT_THROW(imu.sample(bad), InputError);
}

TEST(EncoderModel, NoiseSigmaWithin10PercentAndExactWhenOff) {
  const ScriptedWalk& walk = stairsWalk();
  EncoderParams p = plainEncoders(0.002);
  EncoderModel enc(p, 5);
  std::vector<double> dqn, dqr;
  for (int k = 0; k < 2000; ++k) {
    const RobotState s = walk.at(5.0 + k * 0.002);
    const JointSample j = enc.sample(s);
    EXPECT_EQ(j.t, s.t);
    for (int i = 0; i < kNumLegJoints; ++i) {
      dqn.push_back(j.q[i] - s.q[i]);
      dqr.push_back(j.dq[i] - s.dq[i]);
    }
  }
  EXPECT_NEAR(stddev(dqn), 0.002, 0.0002);
  EXPECT_NEAR(stddev(dqr), std::sqrt(2.0) * 0.002 * p.rate_hz, 0.1 * std::sqrt(2.0) * 0.002 * p.rate_hz);
  p.noise = 0.0;
  EncoderModel exact(p, 5);
  const RobotState s = walk.at(7.3);
  const JointSample j = exact.sample(s);
  EXPECT_EQ(j.q, s.q);
  EXPECT_EQ(j.dq, s.dq);
}

TEST(EncoderModel, CalibrationOffsetsSigmaWithin10PercentConstantAndDeterministic) {
  const ScriptedWalk& walk = stairsWalk();
  EncoderParams p = plainEncoders(0.0);
  p.calibration_sigma = 0.01;
  std::vector<double> offsets;
  for (uint64_t seed = 0; seed < 400; ++seed) {  // 400 seeds x 12 joints
    EncoderModel enc(p, seed);
    for (int i = 0; i < kNumLegJoints; ++i) offsets.push_back(enc.calibrationOffsets()[i]);
  }
  double mean = 0;
  for (double x : offsets) mean += x;
  mean /= offsets.size();
  EXPECT_NEAR(stddev(offsets), 0.01, 0.001);
  EXPECT_NEAR(mean, 0.0, 4.0 * 0.01 / std::sqrt(offsets.size()));
  // Constant over the run: every reading is truth + the same offset (noise off).
  EncoderModel enc(p, 7), again(p, 7), other(p, 8);
  EXPECT_EQ(enc.calibrationOffsets(), again.calibrationOffsets());
  EXPECT_NE(enc.calibrationOffsets(), other.calibrationOffsets());
  for (double t : {1.0, 4.5, 9.25}) {
    const RobotState s = walk.at(t);
    const JointSample j = enc.sample(s);
    EXPECT_LT((j.q - s.q - enc.calibrationOffsets()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(j.dq, s.dq);
  }
  // Off: exactly zero, and the white-noise sequence is the same as with offsets on.
  EncoderParams off = p, on = p;
  off.calibration_sigma = 0.0;
  off.noise = on.noise = 0.001;
  EncoderModel a(off, 3), b(on, 3);
  EXPECT_EQ(a.calibrationOffsets(), LegJointVector::Zero());
  const RobotState s = walk.at(2.0);
  const JointSample ja = a.sample(s), jb = b.sample(s);
  EXPECT_LT((jb.q - ja.q - b.calibrationOffsets()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(ja.dq, jb.dq);
  // Time going backwards is refused (the model has state); the same time again is fine.
  EXPECT_NO_THROW(b.sample(s));
  EXPECT_THROW(b.sample(walk.at(1.0)), InputError);
}

TEST(EncoderModel, BacklashIsAPlayOperatorOfTheGivenWidth) {
  EncoderParams p = plainEncoders(0.0);
  p.backlash = 0.01;
  EncoderModel enc(p, 1);
  RobotState s = still(0.0);
  auto at = [&](double t, double q, double dq) {
    s.t = t;
    s.q.setConstant(q);
    s.dq.setConstant(dq);
    return enc.sample(s);
  };
  EXPECT_NEAR(at(0.0, 0.0, 0.0).q[3], 0.0, 1e-15);  // starts centred
  // Rising by less than half the play: the reading stays (the gap is being crossed), rate 0.
  JointSample j = at(0.01, 0.004, 1.0);
  EXPECT_NEAR(j.q[3], 0.0, 1e-15);
  EXPECT_EQ(j.dq[3], 0.0);
  // Rising further: the reading follows half the play behind, at the joint's rate.
  for (int k = 2; k <= 10; ++k) {
    j = at(0.01 * k, 0.004 * k, 1.0);
    EXPECT_NEAR(j.q[3], 0.004 * k - 0.005, 1e-12);
    EXPECT_EQ(j.dq[3], 1.0);
  }
  // Reversal at q = 0.04: the reading holds at 0.035 until q has fallen by the full play, 0.01.
  j = at(0.11, 0.032, -1.0);
  EXPECT_NEAR(j.q[3], 0.035, 1e-12);
  EXPECT_EQ(j.dq[3], 0.0);
  j = at(0.12, 0.026, -1.0);
  EXPECT_NEAR(j.q[3], 0.031, 1e-12);
  EXPECT_EQ(j.dq[3], -1.0);
}

TEST(EncoderModel, TouchdownSlipMovesTheStanceSoleInTheReadJointsOnly) {
  const ScriptedWalk& walk = stairsWalk();
  const HumanoidKinematics kin;
  EncoderParams p = plainEncoders(0.0);
  p.touchdown_slip_forward = 0.004;  // deterministic: forward 4 mm per touchdown
  EncoderModel enc(p, 2);
  int checked_stance = 0, checked_return = 0;
  std::array<bool, 2> prev{true, true};
  std::array<double, 2> t_down{-1.0, -1.0}, t_up{-1.0, -1.0};
  for (double t = 0.0; t <= 12.0; t += 0.002) {
    const RobotState s = walk.at(t);
    const JointSample j = enc.sample(s);
    for (int side = 0; side < 2; ++side) {
      if (s.in_contact[side] && !prev[side]) t_down[side] = t;
      if (!s.in_contact[side] && prev[side]) t_up[side] = t;
      prev[side] = s.in_contact[side];
      const Side sd = static_cast<Side>(side);
      const Eigen::Vector3d slip = enc.soleSlip(sd);
      // The read joints put the sole at the ground truth's sole + slip (base frame), same attitude.
      const Pose read = kin.soleInBase(sd, j.q.segment<6>(6 * side));
      const Pose truth = kin.soleInBase(sd, s.q.segment<6>(6 * side));
      ASSERT_LT((read.translation - truth.translation - s.T_world_base.R().transpose() * slip).norm(), 1e-9) << t;
      ASSERT_LT(so3Log(read.R() * truth.R().transpose()).norm(), 1e-9) << t;
      if (s.in_contact[side] && t_down[side] >= 0 && t - t_down[side] > p.touchdown_slip_time) {
        // Stance after the slide: 4 mm along the sole's heading, horizontal.
        Eigen::Vector3d x = s.T_world_sole[side].R().col(0);
        x.z() = 0;
        EXPECT_NEAR(slip.dot(x.normalized()), 0.004, 1e-12);
        EXPECT_NEAR(slip.norm(), 0.004, 1e-12);
        ++checked_stance;
      }
      if (!s.in_contact[side] && t_up[side] >= 0 && t - t_up[side] > 0.15) {
        EXPECT_EQ(slip, Eigen::Vector3d::Zero());  // back on the planned swing path
        ++checked_return;
      }
    }
  }
  EXPECT_GT(enc.touchdowns(), 4);
  EXPECT_GT(checked_stance, 1000);
  EXPECT_GT(checked_return, 100);
}

TEST(EncoderModel, TouchdownSlipStatisticsInTheSoleHeadingFrame) {
  const RobotState base = stairsWalk().at(0.5);  // standing
  EncoderParams p = plainEncoders(0.0);
  p.touchdown_slip_forward = 0.001;
  p.touchdown_slip_sigma = 0.002;
  EncoderModel enc(p, 11);
  Eigen::Vector3d x = base.T_world_sole[0].R().col(0);
  x.z() = 0;
  x.normalize();
  const Eigen::Vector3d y(-x.y(), x.x(), 0.0);
  std::vector<double> fx, fy;
  // The left foot lifts and lands every 0.4 s (the slip returns in between).
  for (int k = 0; k < 3000; ++k) {
    RobotState s = base;
    const double t0 = 0.4 * k;
    s.t = t0;
    s.in_contact = {true, true};
    enc.sample(s);
    s.t = t0 + 0.1;
    const Eigen::Vector3d before = enc.soleSlip(Side::Left);
    enc.sample(s);
    const Eigen::Vector3d d = enc.soleSlip(Side::Left) - before;
    if (k > 0) {
      fx.push_back(d.dot(x));
      fy.push_back(d.dot(y));
      EXPECT_NEAR(d.z(), 0.0, 1e-15);
    }
    s.t = t0 + 0.2;
    s.in_contact = {false, true};
    enc.sample(s);
    s.t = t0 + 0.39;
    enc.sample(s);
    EXPECT_EQ(enc.soleSlip(Side::Left), Eigen::Vector3d::Zero());
  }
  double mx = 0, my = 0;
  for (size_t i = 0; i < fx.size(); ++i) mx += fx[i] / fx.size(), my += fy[i] / fy.size();
  EXPECT_NEAR(mx, 0.001, 4 * 0.002 / std::sqrt(fx.size()));
  EXPECT_NEAR(my, 0.0, 4 * 0.002 / std::sqrt(fy.size()));
  EXPECT_NEAR(stddev(fx), 0.002, 0.0002);
  EXPECT_NEAR(stddev(fy), 0.002, 0.0002);
  EXPECT_EQ(enc.soleSlip(Side::Right), Eigen::Vector3d::Zero());  // never lifted
}

TEST(EncoderModel, ComplianceReadsTheLoadedDeflectionOfTheStanceLegs) {
  const ScriptedWalk& walk = stairsWalk();
  const HumanoidKinematics kin;
  EncoderParams p = plainEncoders(0.0);
  EncoderModel rigid(p, 3);
  const double k = p.joint_stiffness = 2e4, m = p.robot_mass;
  EncoderModel soft(p, 3);
  auto expected = [&](const RobotState& s, Side sd, double w) {
    Eigen::Matrix<double, 6, 1> wrench = Eigen::Matrix<double, 6, 1>::Zero();
    wrench.head<3>() = s.T_world_base.R().transpose() * Eigen::Vector3d(0, 0, w * m * kGravity);
    const int o = 6 * static_cast<int>(sd);
    return LegAngles(s.q.segment<6>(o) - kin.soleJacobian(sd, s.q.segment<6>(o)).transpose() * wrench / k);
  };
  // Standing on both feet: half the weight each.
  const RobotState s0 = walk.at(0.5);
  JointSample j = soft.sample(s0);
  EXPECT_EQ(soft.loadShare()[0], 0.5);
  for (Side sd : {Side::Left, Side::Right})
    EXPECT_LT((j.q.segment<6>(6 * static_cast<int>(sd)) - expected(s0, sd, 0.5)).norm(), 1e-12);
  // The loaded leg reads straighter than it is: its sole appears lower in the base (the sag the
  // encoders miss), by about a millimetre for this robot.
  const double sag = kin.soleInBase(Side::Left, s0.q.head<6>()).translation.z() - kin.soleInBase(Side::Left, j.q.head<6>()).translation.z();
  EXPECT_GT(sag, 1e-4);
  EXPECT_LT(sag, 5e-3);
  // Through the walk: single support carries all, the landing foot takes over smoothly, and the
  // readings always equal the model with the current shares.
  bool saw_single = false, saw_transfer = false;
  for (double t = 0.502; t <= 8.0; t += 0.002) {
    const RobotState s = walk.at(t);
    j = soft.sample(s);
    const auto w = soft.loadShare();
    EXPECT_NEAR(w[0] + w[1], 1.0, 1e-12);
    if (s.in_contact[0] != s.in_contact[1]) {
      EXPECT_EQ(w[s.in_contact[0] ? 0 : 1], 1.0);
      saw_single = true;
    } else if (w[0] > 0.05 && w[0] < 0.95) {
      saw_transfer = true;
    }
    for (Side sd : {Side::Left, Side::Right})
      ASSERT_LT((j.q.segment<6>(6 * static_cast<int>(sd)) - expected(s, sd, w[static_cast<int>(sd)])).norm(), 1e-12) << t;
  }
  EXPECT_TRUE(saw_single);
  EXPECT_TRUE(saw_transfer);
  // Rigid: exact readings.
  EXPECT_EQ(rigid.sample(s0).q, s0.q);
}

TEST(LioModel, NoiseOffGivesBasePoseTimesExtrinsic) {
  LioParams p = quietLio();
  p.lidar_in_base = Eigen::Vector3d(0.05, -0.02, 0.55);
  p.lidar_pitch_deg = 20.0;
  LioModel lio(p, 6);
  const Pose T_wb = Pose::fromXYZRPY(1.0, -2.0, 0.7, 0.05, -0.1, 2.0);
  const LioSample s = lio.sample(still(3.0, T_wb));
  EXPECT_DOUBLE_EQ(s.t, 3.0);
  EXPECT_DOUBLE_EQ(s.t_arrival, 3.0 + p.latency);
  // Hand-built extrinsic: pitch about base y, then the mount offset.
  const Eigen::Matrix3d R_bl = Eigen::AngleAxisd(20.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d p_wl = T_wb.R() * p.lidar_in_base + T_wb.translation;
  EXPECT_LT((s.T_world_lidar.translation - p_wl).norm(), 1e-12);
  EXPECT_LT((s.T_world_lidar.R() - T_wb.R() * R_bl).norm(), 1e-12);
  // And back: the estimator's ᵂT_base = ᵂT_lidar (ᴮT_lidar)^-1.
  const Pose back = s.T_world_lidar * LioModel::lidarInBase(p).inverse();
  EXPECT_LT((back.translation - T_wb.translation).norm(), 1e-12);
}

TEST(LioModel, OscillationIsLargerAlongYAndWithin10Percent) {
  LioParams p = quietLio();
  p.oscillation = Eigen::Vector3d(0.004, 0.012, 0.004);
  p.oscillation_rot_deg = 0.2;
  LioModel lio(p, 7);
  // Heading 90 deg: the robot's y (left) is world -x.
  const Pose T_wb = Pose::fromXYZYaw(0, 0, 0.64, M_PI / 2);
  const Pose truth = T_wb * LioModel::lidarInBase(p);
  std::vector<double> fx, fy, fz, rot;
  for (int k = 0; k < 20000; ++k) {
    const LioSample s = lio.sample(still(k * 0.05, T_wb));
    const Eigen::Vector3d d = T_wb.R().transpose() * (s.T_world_lidar.translation - truth.translation);
    fx.push_back(d.x());
    fy.push_back(d.y());
    fz.push_back(d.z());
    const Eigen::Vector3d r = so3Log(truth.R().transpose() * s.T_world_lidar.R());
    rot.push_back(r.x());
    rot.push_back(r.z());
  }
  EXPECT_NEAR(stddev(fx), 0.004, 0.0004);
  EXPECT_NEAR(stddev(fy), 0.012, 0.0012);
  EXPECT_NEAR(stddev(fz), 0.004, 0.0004);
  EXPECT_NEAR(stddev(rot), 0.2 * M_PI / 180.0, 0.02 * M_PI / 180.0);
}

TEST(LioModel, DriftRandomWalkGrowsAsSigmaSqrtT) {
  LioParams p = quietLio();
  p.drift_rate = Eigen::Vector3d(0.002, 0.004, 0.001);
  const double T = 10.0;
  std::vector<double> dx, dy, dz;
  for (uint64_t seed = 0; seed < 400; ++seed) {
    LioModel lio(p, seed);
    for (int k = 0; k <= 200; ++k) lio.sample(still(k * 0.05));
    dx.push_back(lio.drift().x());
    dy.push_back(lio.drift().y());
    dz.push_back(lio.drift().z());
  }
  EXPECT_NEAR(rms(dx), 0.002 * std::sqrt(T), 0.1 * 0.002 * std::sqrt(T));
  EXPECT_NEAR(rms(dy), 0.004 * std::sqrt(T), 0.1 * 0.004 * std::sqrt(T));
  EXPECT_NEAR(rms(dz), 0.001 * std::sqrt(T), 0.1 * 0.001 * std::sqrt(T));
}

TEST(SimulateSensors, RatesStampsAndDeterminism) {
  const ScriptedWalk& walk = stairsWalk();
  SimParams p;
  p.seed = 9;
  const auto src = [&](Timestamp t) { return walk.at(t); };
  const double D = 6.0;
  const SensorStreams a = simulateSensors(src, D, p), b = simulateSensors(src, D, p);
  EXPECT_EQ(a.imu.size(), static_cast<size_t>(D * p.imu.rate_hz) + 1);
  EXPECT_EQ(a.joints.size(), static_cast<size_t>(D * p.encoders.rate_hz) + 1);
  EXPECT_EQ(a.contacts.size(), a.joints.size());
  EXPECT_EQ(a.lio.size(), static_cast<size_t>(D * p.lio.rate_hz) + 1);
  EXPECT_DOUBLE_EQ(a.imu[1].t - a.imu[0].t, 1.0 / p.imu.rate_hz);
  EXPECT_DOUBLE_EQ(a.lio[3].t, 3.0 / p.lio.rate_hz);
  EXPECT_DOUBLE_EQ(a.lio[3].t_arrival, 3.0 / p.lio.rate_hz + p.lio.latency);
  for (size_t k = 0; k < a.imu.size(); ++k) {
    ASSERT_EQ(a.imu[k].accel, b.imu[k].accel);
    ASSERT_EQ(a.imu[k].gyro, b.imu[k].gyro);
  }
  for (size_t k = 0; k < a.joints.size(); ++k) ASSERT_EQ(a.joints[k].q, b.joints[k].q);
  for (size_t k = 0; k < a.lio.size(); ++k) ASSERT_EQ(a.lio[k].T_world_lidar.translation, b.lio[k].T_world_lidar.translation);
  // Contacts follow the walk; some swing happens in the window.
  int swinging = 0;
  for (const auto& c : a.contacts) {
    EXPECT_EQ(c.in_contact, walk.at(c.t).in_contact);
    swinging += !c.in_contact[0] || !c.in_contact[1];
  }
  EXPECT_GT(swinging, 100);
  // Another seed, other noise.
  p.seed = 10;
  const SensorStreams c = simulateSensors(src, D, p);
  EXPECT_NE(a.imu[100].accel, c.imu[100].accel);
  EXPECT_NE(a.lio[10].T_world_lidar.translation, c.lio[10].T_world_lidar.translation);
  EXPECT_THROW(simulateSensors(src, std::nan(""), p), InputError);
}

TEST(GaussianStream, StandardNormalMomentsAndReproducible) {
  GaussianStream g(42, 7), h(42, 7), other(42, 8);
  std::vector<double> v;
  double m4 = 0;
  bool differs = false;
  for (int k = 0; k < 200000; ++k) {
    const double x = g();
    ASSERT_EQ(x, h());
    differs |= x != other();
    v.push_back(x);
    m4 += x * x * x * x;
  }
  double mean = 0;
  for (double x : v) mean += x / v.size();
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(stddev(v), 1.0, 0.01);
  EXPECT_NEAR(m4 / v.size(), 3.0, 0.1);  // Gaussian kurtosis (standard error ~0.022 at this N)
  EXPECT_TRUE(differs);
}
