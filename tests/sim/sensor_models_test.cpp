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
  EncoderParams p;
  p.noise = 0.002;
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
