// The 30-state linear Kalman filter against the textbook equations written out densely.
#include <gtest/gtest.h>

#include <random>

#include "polygmap/estimation/leg_kalman_filter.hpp"

using namespace polygmap;
using namespace polygmap::estimation;
using KF = LegKalmanFilter;

namespace {

std::array<Eigen::Vector3d, kNumContacts> someContacts() {
  std::array<Eigen::Vector3d, kNumContacts> c;
  for (int i = 0; i < kNumContacts; ++i) c[i] = Eigen::Vector3d(0.1 * i - 0.3, (i < 4 ? 0.1 : -0.1) + 0.01 * i, 0.02 * i);
  return c;
}

ContactKinematics someKinematics() {
  ContactKinematics k;
  for (int i = 0; i < kNumContacts; ++i) {
    k.position[i] = Eigen::Vector3d(0.12 * (i % 2) - 0.05, i < 4 ? 0.09 : -0.09, -0.82 + 0.01 * i);
    k.velocity[i] = Eigen::Vector3d(0.01 * i, -0.02, 0.005 * i);
  }
  return k;
}

}  // namespace

TEST(LegKalmanFilter, ModelMatricesAreThePapers) {
  const double dt = 0.002;
  const KF::StateMatrix A = KF::A(dt);
  const KF::InputMatrix B = KF::B(dt);
  EXPECT_TRUE((A.block<3, 3>(0, 0).isIdentity()));
  EXPECT_TRUE((A.block<3, 3>(0, 3).isApprox(dt * Eigen::Matrix3d::Identity())));
  EXPECT_TRUE((A.block<24, 24>(6, 6).isIdentity()));
  EXPECT_EQ((A - KF::StateMatrix::Identity()).cwiseAbs().sum(), 3 * dt);
  EXPECT_TRUE((B.block<3, 3>(0, 0).isApprox(0.5 * dt * dt * Eigen::Matrix3d::Identity())));
  EXPECT_TRUE((B.block<3, 3>(3, 0).isApprox(dt * Eigen::Matrix3d::Identity())));
  EXPECT_TRUE(B.bottomRows<24>().isZero());
  // H: contact 3, axis y: +1 on p_c3,y and -1 on p_base,y; velocity rows -1 on v_base; height rows.
  const KF::MeasurementMatrix H = KF::H();
  EXPECT_EQ(H(3 * 3 + 1, 6 + 3 * 3 + 1), 1.0);
  EXPECT_EQ(H(3 * 3 + 1, 1), -1.0);
  EXPECT_EQ(H.row(3 * 3 + 1).cwiseAbs().sum(), 2.0);
  EXPECT_EQ(H(24 + 3 * 5 + 2, 5), -1.0);
  EXPECT_EQ(H.row(24 + 3 * 5 + 2).cwiseAbs().sum(), 1.0);
  EXPECT_EQ(H(48 + 7, 6 + 3 * 7 + 2), 1.0);
  EXPECT_EQ(H.row(48 + 7).cwiseAbs().sum(), 1.0);
}

// One predict + update against x⁻ = A x + B u, P⁻ = A P Aᵀ + Q, K = P⁻Hᵀ(HP⁻Hᵀ + R)⁻¹,
// x⁺ = x⁻ + K(y − Hx⁻), P⁺ = (I − KH)P⁻, with swing contacts inflated.
TEST(LegKalmanFilter, PredictUpdateMatchesDenseTextbookEquations) {
  KalmanParams p;
  p.swing_inflation = 100.0;  // moderate, so the dense reference stays well conditioned
  KF kf(p);
  const Eigen::Vector3d p0(0.3, -0.2, 0.85), v0(0.2, 0.05, -0.01);
  kf.reset(p0, v0, someContacts());
  KF::Stance stance{true, true, true, true, false, false, false, false};

  // Step 1: build a non-diagonal covariance with a first cycle, then check the second exactly.
  const double dt = 0.002;
  const Eigen::Vector3d a(0.4, -0.3, 0.2);
  KF::Heights h;
  for (int i = 0; i < kNumContacts; ++i) h[i] = someContacts()[i].z() + 0.001 * i;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.1, Eigen::Vector3d(0.2, 0.3, 1).normalized()).toRotationMatrix();
  const KF::MeasurementVector y = KF::measurement(R, Eigen::Vector3d(0.01, -0.02, 0.3), someKinematics(), h);
  kf.predict(a, dt, stance);
  kf.update(y, stance);

  const KF::StateVector x = kf.state();
  const KF::StateMatrix P = kf.covariance();
  const KF::StateVector xm = KF::A(dt) * x + KF::B(dt) * a;
  const KF::StateMatrix Pm = KF::A(dt) * P * KF::A(dt).transpose() + kf.Q(dt, stance);
  kf.predict(a, dt, stance);
  EXPECT_LT((kf.state() - xm).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((kf.covariance() - Pm).cwiseAbs().maxCoeff(), 1e-14);

  const KF::MeasurementMatrix H = KF::H();
  const Eigen::Matrix<double, 56, 56> Rm = kf.Rdiag(stance).asDiagonal();
  const Eigen::Matrix<double, 56, 56> S = H * Pm * H.transpose() + Rm;
  const Eigen::Matrix<double, 30, 56> K = Pm * H.transpose() * S.inverse();
  const KF::StateVector xp = xm + K * (y - H * xm);
  const KF::StateMatrix Pp = (KF::StateMatrix::Identity() - K * H) * Pm;
  kf.update(y, stance);
  EXPECT_LT((kf.state() - xp).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((kf.covariance() - Pp).cwiseAbs().maxCoeff() / Pp.cwiseAbs().maxCoeff(), 1e-8);
}

// Measurement rows written out by hand: y_p = R ᴮp, y_v = R(ᴮv + ω × ᴮp), y_h = h.
TEST(LegKalmanFilter, MeasurementVector) {
  const ContactKinematics k = someKinematics();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d w(0, 0, 1.0);
  KF::Heights h{};
  h[2] = 0.15;
  const KF::MeasurementVector y = KF::measurement(R, w, k, h);
  // Yaw 90°: body x -> world y, body y -> world -x.
  const Eigen::Vector3d pb = k.position[2];
  EXPECT_NEAR(y(6 + 0), -pb.y(), 1e-15);
  EXPECT_NEAR(y(6 + 1), pb.x(), 1e-15);
  EXPECT_NEAR(y(6 + 2), pb.z(), 1e-15);
  // ω × p with ω = z: (-p_y, p_x, 0); then rotated.
  const Eigen::Vector3d vb = k.velocity[2] + Eigen::Vector3d(-pb.y(), pb.x(), 0);
  EXPECT_NEAR(y(24 + 6 + 0), -vb.y(), 1e-15);
  EXPECT_NEAR(y(24 + 6 + 1), vb.x(), 1e-15);
  EXPECT_NEAR(y(48 + 2), 0.15, 0);
}

// A robot standing still with both feet down: from a wrong initial base estimate the filter
// converges to (contact states − R ᴮp), the velocity to zero, and the contact heights hold.
TEST(LegKalmanFilter, StandingStillConverges) {
  KF kf;
  const ContactKinematics k = someKinematics();
  ContactKinematics still = k;
  for (auto& v : still.velocity) v.setZero();
  const Eigen::Vector3d truth(1.0, 2.0, 0.82);
  std::array<Eigen::Vector3d, kNumContacts> c;
  KF::Heights h;
  for (int i = 0; i < kNumContacts; ++i) {
    c[i] = truth + k.position[i];
    h[i] = c[i].z();
  }
  kf.reset(truth + Eigen::Vector3d(0.005, -0.004, 0.006), Eigen::Vector3d(0.05, 0, 0), c);
  KF::Stance stance;
  stance.fill(true);
  const KF::MeasurementVector y = KF::measurement(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), still, h);
  for (int n = 0; n < 2000; ++n) {
    kf.predict(Eigen::Vector3d::Zero(), 0.002, stance);
    kf.update(y, stance);
  }
  // x, y: only the (equal) contact priors and the base prior anchor the frame; z: the heights.
  EXPECT_NEAR(kf.basePosition().z(), truth.z(), 2e-4);
  EXPECT_LT(kf.baseVelocity().norm(), 1e-4);
  for (int i = 0; i < kNumContacts; ++i) {
    EXPECT_LT((kf.contact(i) - kf.basePosition() - k.position[i]).norm(), 1e-4);
  }
}

// A swing contact's state follows the kinematic foot while it moves, without dragging the
// base: the stance foot holds the base in place.
TEST(LegKalmanFilter, SwingContactFollowsFootWithoutPullingBase) {
  KF kf;
  ContactKinematics k = someKinematics();
  for (auto& v : k.velocity) v.setZero();
  const Eigen::Vector3d base(0, 0, 0.82);
  std::array<Eigen::Vector3d, kNumContacts> c;
  KF::Heights h;
  for (int i = 0; i < kNumContacts; ++i) {
    c[i] = base + k.position[i];
    h[i] = c[i].z();
  }
  kf.reset(base, Eigen::Vector3d::Zero(), c);
  KF::Stance stance{true, true, true, true, false, false, false, false};
  const double dt = 0.002, speed = 0.5;  // right foot moves forward at 0.5 m/s for 0.4 s
  for (int n = 0; n < 200; ++n) {
    for (int i = 4; i < 8; ++i) {
      k.position[i].x() += speed * dt;
      k.velocity[i] = Eigen::Vector3d(speed, 0, 0);
    }
    kf.predict(Eigen::Vector3d::Zero(), dt, stance);
    kf.update(KF::measurement(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), k, h), stance);
  }
  EXPECT_LT((kf.basePosition() - base).norm(), 1e-3);
  for (int i = 4; i < 8; ++i) EXPECT_LT((kf.contact(i) - (kf.basePosition() + k.position[i])).norm(), 2e-3);
}

// With the base sliding forward over stance feet, the base velocity follows −R(ᴮv + ω×ᴮp).
TEST(LegKalmanFilter, BaseVelocityFromStanceKinematics) {
  KF kf;
  ContactKinematics k = someKinematics();
  const Eigen::Vector3d v(0.3, -0.1, 0.0);
  for (auto& vc : k.velocity) vc = -v;
  std::array<Eigen::Vector3d, kNumContacts> c;
  KF::Heights h;
  Eigen::Vector3d base(0, 0, 0.82);
  for (int i = 0; i < kNumContacts; ++i) {
    c[i] = base + k.position[i];
    h[i] = c[i].z();
  }
  kf.reset(base, Eigen::Vector3d::Zero(), c);
  KF::Stance stance;
  stance.fill(true);
  const double dt = 0.002;
  for (int n = 0; n < 250; ++n) {
    base += v * dt;
    for (int i = 0; i < kNumContacts; ++i) k.position[i] = c[i] - base;
    kf.predict(Eigen::Vector3d::Zero(), dt, stance);
    kf.update(KF::measurement(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), k, h), stance);
  }
  EXPECT_LT((kf.baseVelocity() - v).norm(), 5e-3);
  EXPECT_LT((kf.basePosition() - base).norm(), 2e-3);
}
