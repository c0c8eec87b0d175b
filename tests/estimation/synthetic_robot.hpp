#pragma once
// Synthetic sensor streams for the estimator tests: the project's humanoid standing with a
// swaying base while both stance feet slip backward at a constant rate (so the leg odometry,
// which assumes planted feet, drifts forward at that rate), joints from the analytic IK, an
// ideal IMU and a noisy, late LIO of the true pose.
#include <random>
#include <vector>

#include "polygmap/core/humanoid_kinematics.hpp"
#include "polygmap/core/sensor_data.hpp"
#include "polygmap/estimation/estimation_params.hpp"

namespace polygmap::estimation::testing {

struct SyntheticRobot {
  double slip = 0.01;       ///< stance feet slide along -x at this rate, m/s
  double sway = 0.01;       ///< base sway amplitude, m
  double base_height = 0.70;
  HumanoidKinematics fk;

  Eigen::Vector3d basePos(double t) const {
    const double w = 2 * M_PI * 0.5;
    return {sway * std::sin(w * t), 0.5 * sway * std::sin(0.5 * w * t), base_height + 0.3 * sway * std::sin(2 * w * t)};
  }
  Eigen::Vector3d baseAcc(double t) const {
    const double w = 2 * M_PI * 0.5;
    return {-sway * w * w * std::sin(w * t), -0.5 * sway * 0.25 * w * w * std::sin(0.5 * w * t),
            -0.3 * sway * 4 * w * w * std::sin(2 * w * t)};
  }
  Pose base(double t) const { return Pose(Eigen::Quaterniond::Identity(), basePos(t)); }
  Pose sole(Side s, double t) const {
    const double y = (s == Side::Left ? 0.5 : -0.5) * fk.dimensions().hip_spacing;
    return Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-slip * t, y, 0.0));
  }
  LegJointVector joints(double t) const {
    LegJointVector q;
    for (Side s : {Side::Left, Side::Right}) {
      LegAngles ql = LegAngles::Zero();
      fk.inverse(s, base(t).inverse() * sole(s, t), ql);
      q.segment<6>(6 * static_cast<int>(s)) = ql;
    }
    return q;
  }
};

struct Streams {
  std::vector<ImuSample> imu;
  std::vector<JointSample> joints;
  std::vector<LioSample> lio;
};

struct LioOptions {
  double noise = 0.005;      ///< white position noise per axis, m
  double latency = 0.05;     ///< s
  double rate = 20.0;        ///< Hz
  double silence_from = -1;  ///< no LIO samples in [silence_from, silence_to)
  double silence_to = -1;
  double jump_from = -1;     ///< LIO offset by jump (world x) in [jump_from, jump_to)
  double jump_to = -1;
  double jump = 0.5;
};

inline Streams makeStreams(const SyntheticRobot& r, double duration, const LioOptions& lo, const Pose& T_base_lidar,
                           uint32_t seed = 1) {
  Streams s;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const double dt = 0.002, h = 1e-5;
  for (int k = 0; k * dt <= duration + 1e-9; ++k) {
    const double t = k * dt;
    ImuSample imu;
    imu.t = t;
    imu.accel = r.baseAcc(t) + Eigen::Vector3d(0, 0, 9.81);
    s.imu.push_back(imu);
    JointSample j;
    j.t = t;
    j.q = r.joints(t);
    j.dq = (r.joints(t + h) - r.joints(t - h)) / (2 * h);
    s.joints.push_back(j);
  }
  for (int k = 0; k / lo.rate <= duration + 1e-9; ++k) {
    const double t = k / lo.rate;
    if (t >= lo.silence_from && t < lo.silence_to) continue;
    LioSample l;
    l.t = t;
    l.t_arrival = t + lo.latency;
    Pose T = r.base(t) * T_base_lidar;
    T.translation += lo.noise * Eigen::Vector3d(n(rng), n(rng), n(rng));
    if (t >= lo.jump_from && t < lo.jump_to) T.translation.x() += lo.jump;
    l.T_world_lidar = T;
    s.lio.push_back(l);
  }
  return s;
}

inline Pose lidarExtrinsic(const FusionParams& f) {
  return Pose::fromXYZRPY(f.lidar_in_base.x(), f.lidar_in_base.y(), f.lidar_in_base.z(), f.lidar_rpy_deg.x() * M_PI / 180,
                          f.lidar_rpy_deg.y() * M_PI / 180, f.lidar_rpy_deg.z() * M_PI / 180);
}

}  // namespace polygmap::estimation::testing
