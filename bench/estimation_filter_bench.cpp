// Speed of the estimator: one 30-state Kalman filter step (target <= 20 us), the URDF/KDL leg
// kinematics, and one whole StateEstimator IMU step (two filter channels + kinematics).
#include <benchmark/benchmark.h>

#include <memory>

#include "polygmap/estimation/leg_kalman_filter.hpp"
#include "polygmap/estimation/state_estimator.hpp"
#include "polygmap/estimation/urdf_leg_kinematics.hpp"

using namespace polygmap;
using namespace polygmap::estimation;

namespace {

std::shared_ptr<UrdfLegKinematics> urdfKinematics() {
  const EstimationParams p;
  return std::make_shared<UrdfLegKinematics>(humanoidUrdf(HumanoidDimensions()), p.kinematics.base_frame,
                                             splitNames(p.kinematics.contact_frames),
                                             splitNames(p.kinematics.joint_names));
}

LegJointVector standingJoints() {
  LegJointVector q = LegJointVector::Zero();
  for (int s = 0; s < 2; ++s) {
    q[6 * s + 2] = -0.3;  // hip pitch
    q[6 * s + 3] = 0.6;   // knee
    q[6 * s + 4] = -0.3;  // ankle pitch
  }
  return q;
}

}  // namespace

static void BM_KalmanStep(benchmark::State& state) {
  LegKalmanFilter kf;
  const auto kin = urdfKinematics();
  ContactKinematics k;
  kin->contacts(standingJoints(), LegJointVector::Constant(0.01), k);
  std::array<Eigen::Vector3d, kNumContacts> c;
  LegKalmanFilter::Heights h;
  for (int i = 0; i < kNumContacts; ++i) {
    c[i] = Eigen::Vector3d(0, 0, 0.8) + k.position[i];
    h[i] = c[i].z();
  }
  kf.reset(Eigen::Vector3d(0, 0, 0.8), Eigen::Vector3d::Zero(), c);
  LegKalmanFilter::Stance stance{true, true, true, true, false, false, false, false};
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const auto y = LegKalmanFilter::measurement(R, Eigen::Vector3d(0.01, 0.02, 0.03), k, h);
  for (auto _ : state) {
    kf.predict(Eigen::Vector3d(0.1, 0.0, -0.05), 0.002, stance);
    kf.update(y, stance);
    benchmark::DoNotOptimize(kf.state().data());
  }
}
BENCHMARK(BM_KalmanStep);

static void BM_UrdfKinematics(benchmark::State& state) {
  const auto kin = urdfKinematics();
  ContactKinematics k;
  const LegJointVector q = standingJoints(), dq = LegJointVector::Constant(0.1);
  for (auto _ : state) {
    kin->contacts(q, dq, k);
    benchmark::DoNotOptimize(k.position[0].data());
  }
}
BENCHMARK(BM_UrdfKinematics);

static void BM_AnalyticKinematics(benchmark::State& state) {
  const AnalyticLegKinematics kin;
  ContactKinematics k;
  const LegJointVector q = standingJoints(), dq = LegJointVector::Constant(0.1);
  for (auto _ : state) {
    kin.contacts(q, dq, k);
    benchmark::DoNotOptimize(k.position[0].data());
  }
}
BENCHMARK(BM_AnalyticKinematics);

// One IMU sample through the whole estimator (both channels), arg 0: analytic, 1: URDF kinematics.
static void BM_EstimatorImuStep(benchmark::State& state) {
  std::shared_ptr<const LegKinematics> kin;
  if (state.range(0) == 0) {
    kin = std::make_shared<AnalyticLegKinematics>();
  } else {
    kin = urdfKinematics();
  }
  StateEstimator est(EstimationParams(), kin);
  est.setInitialPose(Pose::fromXYZYaw(0, 0, 0.8, 0));
  JointSample j;
  j.q = standingJoints();
  est.addJoints(j);
  ImuSample s;
  s.accel = Eigen::Vector3d(0, 0, 9.81);
  for (auto _ : state) {
    s.t += 0.002;
    benchmark::DoNotOptimize(est.addImu(s));
  }
}
BENCHMARK(BM_EstimatorImuStep)->Arg(0)->Arg(1);

BENCHMARK_MAIN();
