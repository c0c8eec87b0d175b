// The state estimator on synthetic streams: leg odometry drift bounded by LIO, late LIO, LIO
// silence and jumps, bad input, tread heights; and the complementary blend itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "polygmap/estimation/lio_fusion.hpp"
#include "polygmap/estimation/state_estimator.hpp"
#include "synthetic_robot.hpp"

using namespace polygmap;
using namespace polygmap::estimation;
using namespace polygmap::estimation::testing;

namespace {

struct RunResult {
  std::vector<Odometry> out;
  EstimatorStats stats;
  double maxFusedStep() const {
    double m = 0;
    for (size_t i = 1; i < out.size(); ++i) {
      m = std::max(m, (out[i].odom_fused.translation - out[i - 1].odom_fused.translation).norm());
    }
    return m;
  }
};

// Feeds the streams in arrival order (joints and LIO available by each IMU stamp first).
RunResult run(const Streams& s, const EstimationParams& p, const SyntheticRobot& r, bool initial_pose = true,
        TreadHeightProvider provider = {}, const Pose* initial = nullptr) {
  StateEstimator est(p, std::make_shared<AnalyticLegKinematics>());
  if (initial) {
    est.setInitialPose(*initial);
  } else if (initial_pose) {
    est.setInitialPose(r.base(0));
  }
  if (provider) est.setTreadHeightProvider(provider);
  RunResult out;
  size_t l = 0;
  for (size_t k = 0; k < s.imu.size(); ++k) {
    est.addJoints(s.joints[k]);
    while (l < s.lio.size() && s.lio[l].t_arrival <= s.imu[k].t) est.addLio(s.lio[l++]);
    if (auto o = est.addImu(s.imu[k])) out.out.push_back(*o);
  }
  out.stats = est.stats();
  return out;
}

double fusedError(const Odometry& o, const SyntheticRobot& r) { return (o.odom_fused.translation - r.basePos(o.t)).norm(); }
double baseError(const Odometry& o, const SyntheticRobot& r) { return (o.odom_base.translation - r.basePos(o.t)).norm(); }

}  // namespace

TEST(ComplementaryBlend, PaperEquations) {
  EXPECT_DOUBLE_EQ(complementaryAlpha(0.5, 0.05), 0.5 / 0.55);
  const Pose a(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(1, 2, 3));
  const Pose b(Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(2, 0, 3));
  const Pose f = complementaryBlend(a, b, 0.75);
  EXPECT_LT((f.translation - Eigen::Vector3d(1.25, 1.5, 3)).norm(), 1e-12);
  EXPECT_NEAR(f.yaw(), 0.2 + 0.25 * 0.4, 1e-12);
  EXPECT_LT((complementaryBlend(a, b, 1.0).R() - a.R()).norm(), 1e-12);
  EXPECT_LT((complementaryBlend(a, b, 0.0).R() - b.R()).norm(), 1e-12);
  // LIO 179.9° away about x: the blend turns a fraction of that angle about that axis.
  const double big = M_PI - 1e-3;
  const Pose c(Eigen::Quaterniond(Eigen::AngleAxisd(big, Eigen::Vector3d::UnitX())), Eigen::Vector3d::Zero());
  const Pose g = complementaryBlend(Pose(), c, 0.5);
  EXPECT_LT((so3Log(g.R()) - Eigen::Vector3d(0.5 * big, 0, 0)).norm(), 1e-6);
  // ᵂT_base⁽ᴸ⁾ = ᵂT_lidar (ᴮT_lidar)⁻¹.
  const Pose T_bl = Pose::fromXYZRPY(0.05, 0, 0.55, 0, 0.1, 0);
  EXPECT_LT((lidarToBase(a * T_bl, T_bl).translation - a.translation).norm(), 1e-12);
}

// Near 0 and π, exp/log round trips hold for the fractions the blend uses.
TEST(ComplementaryBlend, So3RoundTripsAtTheExtremes) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.8, 0.5).normalized();
  for (double angle : {0.0, 1e-10, 1e-7, 1e-4, 0.5, M_PI - 1e-2, M_PI - 1e-5, M_PI - 1e-8}) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const Eigen::Vector3d w = so3Log(R);
    EXPECT_LT((so3Exp(w) - R).norm(), 1e-7) << angle;
    if (angle < M_PI - 1e-3) {
      EXPECT_LT((w - angle * axis).norm(), 1e-9) << angle;
    }
    // Half of the rotation, twice, is the rotation.
    const Eigen::Matrix3d half = so3Exp(0.5 * w);
    EXPECT_LT((half * half - R).norm(), 1e-7) << angle;
  }
}

TEST(StateEstimator, LegOdometryDriftsAndLioBoundsIt) {
  const SyntheticRobot r;  // feet slip 1 cm/s: leg odometry drifts +x by 1 cm/s
  EstimationParams p;
  const Streams s = makeStreams(r, 10.0, LioOptions(), lidarExtrinsic(p.fusion));
  const RunResult res = run(s, p, r);
  ASSERT_GT(res.out.size(), 4000u);
  const Odometry& last = res.out.back();
  EXPECT_NEAR(last.odom_base.translation.x() - r.basePos(last.t).x(), 0.10, 0.01);  // 10 s x 1 cm/s
  double worst = 0;
  for (const auto& o : res.out) {
    if (o.t > 2.0) worst = std::max(worst, fusedError(o, r));
  }
  EXPECT_LT(worst, 0.02);
  EXPECT_LT(fusedError(last, r), 0.012);
  EXPECT_LT(res.maxFusedStep(), 0.005);
  EXPECT_EQ(res.stats.rejected(), 0);
  EXPECT_EQ(res.stats.lio_gated, 0);
}

// The LIO sample is blended against the filter state of its own time: a late LIO gives the same
// accuracy as an on-time one, although the robot moved meanwhile.
TEST(StateEstimator, LateLioIsBlendedAtItsTimestamp) {
  SyntheticRobot r;
  r.sway = 0.05;  // base moves ~0.15 m/s, so 0.2 s of latency is ~3 cm of motion
  EstimationParams p;
  LioOptions on_time, late;
  on_time.latency = 0.0;
  late.latency = 0.2;
  const RunResult a = run(makeStreams(r, 8.0, on_time, lidarExtrinsic(p.fusion)), p, r);
  const RunResult b = run(makeStreams(r, 8.0, late, lidarExtrinsic(p.fusion)), p, r);
  double ea = 0, eb = 0;
  int n = 0;
  for (size_t i = 0; i < std::min(a.out.size(), b.out.size()); ++i) {
    if (a.out[i].t < 3.0) continue;
    ea += std::pow(fusedError(a.out[i], r), 2);
    eb += std::pow(fusedError(b.out[i], r), 2);
    ++n;
  }
  ea = std::sqrt(ea / n);
  eb = std::sqrt(eb / n);
  EXPECT_LT(eb, 0.012);
  EXPECT_LT(eb, ea + 0.004);  // latency costs only the drift accumulated over 0.2 s (2 mm)
  EXPECT_EQ(b.stats.lio_too_old, 0);
}

TEST(StateEstimator, LioSilenceThenSmoothConvergence) {
  const SyntheticRobot r;
  EstimationParams p;
  LioOptions lo;
  lo.silence_from = 5.0;
  lo.silence_to = 7.0;
  const RunResult res = run(makeStreams(r, 10.0, lo, lidarExtrinsic(p.fusion)), p, r);
  // Steady state under a 1 cm/s drift: a lag of drift x tau = 5 mm plus LIO noise.
  double before = 0, at_return = 0, after = 0;
  int nb = 0, na = 0;
  for (const auto& o : res.out) {
    if (o.t > 3.0 && o.t < 5.0) before += fusedError(o, r), ++nb;
    if (std::abs(o.t - 7.05) < 1e-3) at_return = fusedError(o, r);
    if (o.t > 8.05) after += fusedError(o, r), ++na;
  }
  before /= nb;
  after /= na;
  EXPECT_GT(at_return, 0.015);          // the filter carried on alone and drifted ~2 cm
  EXPECT_LT(after, before + 0.002);     // converged back within 1 s of LIO's return
  EXPECT_LT(res.maxFusedStep(), 0.005); // never a step > 5 mm between consecutive outputs
  for (const auto& o : res.out) ASSERT_TRUE(o.odom_fused.isFinite());
}

TEST(StateEstimator, LioJumpIsGatedOut) {
  const SyntheticRobot r;
  EstimationParams p;
  LioOptions clean, glitch;
  glitch.jump_from = 4.0;
  glitch.jump_to = 5.0;  // a 0.5 m relocalisation glitch for 1 s
  const RunResult a = run(makeStreams(r, 8.0, clean, lidarExtrinsic(p.fusion)), p, r);
  const RunResult b = run(makeStreams(r, 8.0, glitch, lidarExtrinsic(p.fusion)), p, r);
  double diff = 0;
  for (size_t i = 0; i < b.out.size(); ++i) diff = std::max(diff, (a.out[i].odom_fused.translation - b.out[i].odom_fused.translation).norm());
  // While LIO is refused the filter runs alone and drifts 1 cm/s x 1 s; never toward the jump.
  EXPECT_LT(diff, 0.015);
  EXPECT_EQ(b.stats.lio_gated, 20);
  EXPECT_EQ(b.stats.lio_followed_jump, 0);
  EXPECT_LT(b.maxFusedStep(), 0.005);
}

// A jump that persists (a real relocalisation) is followed after gate_hold, at the clipped rate.
TEST(StateEstimator, PersistentLioJumpIsFollowedRateLimited) {
  const SyntheticRobot r;
  EstimationParams p;
  LioOptions lo;
  lo.jump_from = 3.0;
  lo.jump_to = 100.0;
  lo.jump = 0.3;
  const RunResult res = run(makeStreams(r, 10.0, lo, lidarExtrinsic(p.fusion)), p, r);
  EXPECT_NEAR(res.stats.lio_gated, p.fusion.gate_hold * 20, 1);
  EXPECT_GT(res.stats.lio_followed_jump, 0);
  EXPECT_LT(res.maxFusedStep(), 0.005);
  // After 5 s of following at <= 3 mm per sample (20 Hz) it has moved toward the jump, limited.
  const double moved = res.out.back().odom_fused.translation.x() - r.basePos(res.out.back().t).x();
  EXPECT_GT(moved, 0.05);
  EXPECT_LT(moved, p.fusion.max_step * 20 * 5.5);
}

TEST(StateEstimator, BadSamplesAreRejectedAndCounted) {
  const SyntheticRobot r;
  EstimationParams p;
  Streams s = makeStreams(r, 6.0, LioOptions(), lidarExtrinsic(p.fusion));
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  StateEstimator est(p, std::make_shared<AnalyticLegKinematics>());
  est.setInitialPose(r.base(0));
  size_t l = 0;
  long expected_non_finite = 0, expected_backward = 0;
  std::vector<Odometry> out;
  for (size_t k = 0; k < s.imu.size(); ++k) {
    est.addJoints(s.joints[k]);
    while (l < s.lio.size() && s.lio[l].t_arrival <= s.imu[k].t) est.addLio(s.lio[l++]);
    if (k % 97 == 50) {
      ImuSample bad = s.imu[k];
      bad.accel.y() = (k % 2) ? nan : inf;
      EXPECT_FALSE(est.addImu(bad));
      ++expected_non_finite;
      JointSample bj = s.joints[k];
      bj.q[4] = nan;
      EXPECT_FALSE(est.addJoints(bj));
      ++expected_non_finite;
      LioSample bl = s.lio[std::min(l, s.lio.size() - 1)];
      bl.T_world_lidar.translation.z() = inf;
      EXPECT_FALSE(est.addLio(bl));
      ++expected_non_finite;
    }
    if (k % 101 == 60 && k > 0) {
      ImuSample old = s.imu[k - 1];  // time going backwards
      old.t -= 0.001;
      EXPECT_FALSE(est.addImu(old).has_value());
      ++expected_backward;
      JointSample oj = s.joints[k - 1];
      EXPECT_FALSE(est.addJoints(oj));
      ++expected_backward;
    }
    if (auto o = est.addImu(s.imu[k])) out.push_back(*o);
  }
  LioSample back = s.lio[5];  // a LIO sample older than the latest one
  EXPECT_FALSE(est.addLio(back));
  ++expected_backward;
  EXPECT_EQ(est.stats().rejected_non_finite, expected_non_finite);
  EXPECT_GE(est.stats().rejected_backward, expected_backward);
  ASSERT_FALSE(out.empty());
  for (const auto& o : out) {
    ASSERT_TRUE(o.odom_fused.isFinite());
    ASSERT_TRUE(o.odom_base.isFinite());
  }
  EXPECT_LT(fusedError(out.back(), r), 0.015);
}

// Tread heights anchor the base height: with a 3 cm wrong initial height the map-aided fused
// filter recovers (LIO off), the touchdown-height filter keeps the offset.
TEST(StateEstimator, TreadHeightProviderAnchorsBaseHeight) {
  SyntheticRobot r;
  r.slip = 0.0;
  EstimationParams p;
  p.fusion.enabled = false;
  const Streams s = makeStreams(r, 4.0, LioOptions(), lidarExtrinsic(p.fusion));
  Pose wrong = r.base(0);
  wrong.translation.z() += 0.03;
  // The feet are planted throughout: make them touch down by feeding contact flags below.
  StateEstimator est(p, std::make_shared<AnalyticLegKinematics>());
  est.setInitialPose(wrong);
  est.setTreadHeightProvider([](const Eigen::Vector3d&) { return std::optional<double>(0.0); });
  std::optional<Odometry> last;
  for (size_t k = 0; k < s.imu.size(); ++k) {
    est.addJoints(s.joints[k]);
    ContactSample c;
    c.t = s.imu[k].t;
    c.in_contact = {true, true};
    if (s.imu[k].t > 0.5 && s.imu[k].t < 0.52) c.in_contact = {false, false};  // a brief lift: re-touchdown
    est.addContacts(c);
    if (auto o = est.addImu(s.imu[k])) last = o;
  }
  ASSERT_TRUE(last);
  EXPECT_NEAR(last->odom_fused.translation.z(), r.basePos(last->t).z(), 0.003);
  EXPECT_NEAR(last->odom_base.translation.z() - r.basePos(last->t).z(), 0.03, 0.005);
}

// The fused height has its own time constant: a LIO 2 cm off in x and z (from the start, the
// legs exact) pulls x over within a second (tau) but z only as 1 - alpha_z^n after n samples.
TEST(StateEstimator, TheFusedHeightFollowsLioOnlyWithTauZ) {
  SyntheticRobot r;
  r.slip = 0.0;
  EstimationParams p;
  LioOptions lo;
  lo.noise = 0.0;
  Streams s = makeStreams(r, 5.0, lo, lidarExtrinsic(p.fusion));
  for (auto& l : s.lio) l.T_world_lidar.translation += Eigen::Vector3d(0.02, 0.0, 0.02);
  const RunResult res = run(s, p, r);
  ASSERT_FALSE(res.out.empty());
  const Odometry& last = res.out.back();
  int n = 0;  // samples blended by then (arrival <= the last output)
  for (const auto& l : s.lio) n += l.t_arrival <= last.t ? 1 : 0;
  const double alpha_z = complementaryAlpha(p.fusion.tau_z, 1.0 / lo.rate);
  const Eigen::Vector3d e = last.odom_fused.translation - r.basePos(last.t);
  EXPECT_NEAR(e.x(), 0.02, 0.001);
  EXPECT_NEAR(e.z(), 0.02 * (1.0 - std::pow(alpha_z, n)), 0.0005);
  EXPECT_LT(e.z(), 0.9 * e.x());  // 16 mm after 5 s with the default tau_z = 3 s
  EXPECT_EQ(res.stats.lio_gated, 0);
}

// Without an initial pose the first LIO sample fixes the world frame of both odometries.
TEST(StateEstimator, FirstLioAlignsWithoutInitialPose) {
  SyntheticRobot r;
  r.slip = 0.0;
  EstimationParams p;
  const Streams s = makeStreams(r, 3.0, LioOptions(), lidarExtrinsic(p.fusion));
  const RunResult res = run(s, p, r, /*initial_pose=*/false);
  ASSERT_FALSE(res.out.empty());
  EXPECT_LT(fusedError(res.out.back(), r), 0.012);
  EXPECT_LT(baseError(res.out.back(), r), 0.02);
}

// Aligned on its first LIO sample, the fused pose starts with that sample's error. Here the first
// sample is 8 mm high and every later one exact: the fused height follows the samples' running
// mean (8 mm / k after the k-th) until the complementary weight takes over (k ~ tau / dt = 10),
// where an exponential filter started on the first sample keeps 8 mm x alpha^k (3.1 mm after 10).
TEST(StateEstimator, WithoutInitialPoseTheFirstLioSamplesAreAveraged) {
  SyntheticRobot r;
  r.slip = 0.0;
  EstimationParams p;
  p.fusion.max_step = 0.05;  // no clipping of the 4 mm correction of the second sample
  LioOptions lo;
  lo.noise = 0.0;
  Streams s = makeStreams(r, 3.0, lo, lidarExtrinsic(p.fusion));
  ASSERT_GT(s.lio.size(), 20u);
  s.lio.front().T_world_lidar.translation.z() += 0.008;
  const RunResult res = run(s, p, r, /*initial_pose=*/false);
  auto errorAt = [&](double t) {
    const auto it = std::lower_bound(res.out.begin(), res.out.end(), t, [](const Odometry& o, double x) { return o.t < x; });
    return it == res.out.end() ? std::numeric_limits<double>::quiet_NaN() : it->odom_fused.translation.z() - r.basePos(it->t).z();
  };
  // Just after the k-th sample has been blended (arrival = stamp + latency; k = 1 is the first).
  for (int k : {2, 4, 8}) {
    const double t = s.lio[k - 1].t_arrival + 0.003;
    EXPECT_NEAR(errorAt(t), 0.008 / k, 0.0008) << "after sample " << k;
  }
  EXPECT_LT(std::abs(errorAt(s.lio[9].t_arrival + 0.003)), 0.0012);
  EXPECT_LT(std::abs(errorAt(2.5)), 0.0005);
}

TEST(OrientationEstimator, TiltConvergesFromAccelerometer) {
  OrientationParams p;
  p.tilt_gain = 2.0;
  OrientationEstimator o(p);
  const Eigen::Quaterniond truth(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitY()));
  o.reset(Eigen::Quaterniond::Identity());  // wrong start
  ImuSample s;
  s.accel = truth.conjugate() * Eigen::Vector3d(0, 0, 9.81);
  for (int k = 0; k < 2500; ++k) {
    s.t = k * 0.002;
    o.update(s, 0.002);
  }
  const Eigen::Vector3d up_est = o.orientation().conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_true = truth.conjugate() * Eigen::Vector3d::UnitZ();
  EXPECT_LT((up_est - up_true).norm(), 1e-3);
  // From the accelerometer alone at the first sample.
  EXPECT_LT((tiltFromAccel(s.accel).conjugate() * Eigen::Vector3d::UnitZ() - up_true).norm(), 1e-12);
}

TEST(OrientationEstimator, ALinearAccelerationTiltsTheAccelerometerCorrectionOnly) {
  // A level base accelerating forward at 1 m/s^2 (gyro 0): the accelerometer reads gravity plus
  // that acceleration, so its tilt correction pitches the estimate towards atan(1 / 9.81) = 5.8
  // deg; gyro integration alone (tilt_correction false: the LIO corrects the tilt) stays level.
  for (const bool tilt : {true, false}) {
    OrientationParams p;
    p.tilt_gain = 2.0;
    OrientationEstimator o(p);
    o.reset(Eigen::Quaterniond::Identity());
    ImuSample s;
    s.accel = Eigen::Vector3d(1.0, 0.0, 9.81);
    for (int k = 0; k < 1500; ++k) {
      s.t = k * 0.002;
      o.update(s, 0.002, tilt);
    }
    const double err = std::acos(std::clamp((o.orientation().conjugate() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
    if (tilt) {
      EXPECT_NEAR(err, std::atan(1.0 / 9.81), 0.01);
    } else {
      EXPECT_LT(err, 1e-9);
    }
  }
}

TEST(OrientationEstimator, GyroIntegrationAndImuOrientation) {
  OrientationEstimator o;
  ImuSample s;
  s.accel = Eigen::Vector3d(0, 0, 9.81);
  s.gyro = Eigen::Vector3d(0, 0, 0.5);  // yaw at 0.5 rad/s for 1 s
  for (int k = 0; k <= 500; ++k) {
    s.t = k * 0.002;
    o.update(s, 0.002);
  }
  EXPECT_NEAR(Pose(o.orientation(), Eigen::Vector3d::Zero()).yaw(), 0.5, 1e-6);
  // With an IMU orientation output, that is used through the initial alignment.
  OrientationEstimator oi;
  oi.reset(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ())));
  ImuSample si;
  si.has_orientation = true;
  si.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  oi.update(si, 0.0);
  si.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  oi.update(si, 0.002);
  EXPECT_NEAR(Pose(oi.orientation(), Eigen::Vector3d::Zero()).yaw(), 1.1, 1e-9);
}
