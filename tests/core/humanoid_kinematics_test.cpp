#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "polygmap/core/humanoid_kinematics.hpp"

using namespace polygmap;

namespace {

LegAngles randomAngles(std::mt19937_64& rng) {
  // A humanoid's working range: knee bent 0.05..2.3 rad, the rest moderate.
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  LegAngles q;
  q << 0.6 * u(rng), 0.5 * u(rng), -0.6 + 0.9 * u(rng), 1.15 + 1.1 * u(rng), 0.6 * u(rng), 0.4 * u(rng);
  return q;
}

}  // namespace

TEST(HumanoidKinematics, ZeroAnglesIsStraightLegUnderTheHip) {
  const HumanoidDimensions d;
  const HumanoidKinematics k(d);
  for (Side s : {Side::Left, Side::Right}) {
    const Pose T = k.soleInBase(s, LegAngles::Zero());
    const double y = (s == Side::Left ? 1 : -1) * 0.087;
    EXPECT_NEAR(T.translation.x(), 0.0, 1e-15);
    EXPECT_NEAR(T.translation.y(), y, 1e-15);
    EXPECT_NEAR(T.translation.z(), -(d.hip_below_base + 0.284 + 0.346 + 0.06), 1e-15);
    EXPECT_TRUE(T.R().isIdentity(1e-15));
    const auto c = k.contactsInBase(s, LegAngles::Zero());
    EXPECT_NEAR(c[static_cast<int>(Corner::ToeLeft)].x(), 0.15, 1e-15);
    EXPECT_NEAR(c[static_cast<int>(Corner::ToeLeft)].y(), y + 0.048, 1e-15);
    EXPECT_NEAR(c[static_cast<int>(Corner::HeelRight)].x(), -0.11, 1e-15);
    EXPECT_NEAR(c[static_cast<int>(Corner::HeelRight)].y(), y - 0.048, 1e-15);
  }
}

TEST(HumanoidKinematics, KneeBendMatchesHandComputedGeometry) {
  // Knee bent by 90° with the thigh straight down: the ankle lies one shank behind the knee.
  const HumanoidDimensions d;
  const HumanoidKinematics k(d);
  LegAngles q = LegAngles::Zero();
  q[3] = M_PI / 2;
  q[4] = -M_PI / 2;  // keep the sole level
  const Pose T = k.soleInBase(Side::Left, q);
  EXPECT_NEAR(T.translation.x(), -0.346, 1e-12);
  EXPECT_NEAR(T.translation.z(), -d.hip_below_base - 0.284 - 0.06, 1e-12);
  EXPECT_TRUE(T.R().isIdentity(1e-12));
}

TEST(HumanoidKinematics, InverseForwardRoundTripWithin1e9) {
  const HumanoidKinematics k;
  std::mt19937_64 rng(42);
  int n = 0;
  double worst_p = 0, worst_R = 0, worst_q = 0;
  for (int i = 0; i < 20000; ++i) {
    const Side s = i % 2 ? Side::Right : Side::Left;
    const LegAngles q_true = randomAngles(rng);
    const Pose T = k.soleInBase(s, q_true);
    LegAngles q;
    ASSERT_TRUE(k.inverse(s, T, q)) << "i=" << i << " q=" << q_true.transpose();
    ASSERT_TRUE(q.allFinite());
    const Pose T2 = k.soleInBase(s, q);
    worst_p = std::max(worst_p, (T2.translation - T.translation).norm());
    worst_R = std::max(worst_R, (T2.R() - T.R()).norm());
    worst_q = std::max(worst_q, (q - q_true).cwiseAbs().maxCoeff());
    // The contacts follow exactly too.
    const auto c1 = k.contactsInBase(s, q_true), c2 = k.contactsInBase(s, q);
    for (int j = 0; j < 4; ++j) worst_p = std::max(worst_p, (c1[j] - c2[j]).norm());
    ++n;
  }
  EXPECT_EQ(n, 20000);
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_R, 1e-9);
  // Inside the chosen branch the solution is unique, so the angles come back too.
  EXPECT_LT(worst_q, 1e-7);
}

TEST(HumanoidKinematics, InverseOfWalkingPoses) {
  // Level soles at typical stance/swing positions relative to the base.
  const HumanoidKinematics k;
  for (double x : {-0.2, -0.1, 0.0, 0.15, 0.25})
    for (double z : {-0.55, -0.62, -0.68})
      for (double yaw : {-0.3, 0.0, 0.4}) {
        const Pose T = Pose::fromXYZYaw(x, 0.087, z, yaw);
        LegAngles q;
        ASSERT_TRUE(k.inverse(Side::Left, T, q));
        EXPECT_GT(q[3], 0.0);
        const Pose T2 = k.soleInBase(Side::Left, q);
        EXPECT_LT((T2.translation - T.translation).norm(), 1e-9);
        EXPECT_LT((T2.R() - T.R()).norm(), 1e-9);
      }
}

TEST(HumanoidKinematics, UnreachablePosesReturnFalseWithoutTouchingQ) {
  const HumanoidDimensions d;
  const HumanoidKinematics k(d);
  const LegAngles sentinel = LegAngles::Constant(7.0);
  LegAngles q = sentinel;
  // Too far: the ankle 1 cm beyond thigh + shank.
  const double far = d.hip_below_base + d.thigh + d.shank + d.foot.sole_height + 0.01;
  EXPECT_FALSE(k.inverse(Side::Left, Pose::fromXYZYaw(0, 0.087, -far, 0), q));
  EXPECT_EQ(q, sentinel);
  // Too close: the ankle at the hip.
  EXPECT_FALSE(k.inverse(Side::Right, Pose::fromXYZYaw(0, -0.087, -d.hip_below_base - d.foot.sole_height, 0), q));
  EXPECT_EQ(q, sentinel);
  // Far to the side and forward.
  EXPECT_FALSE(k.inverse(Side::Left, Pose::fromXYZYaw(0.7, 0.5, -0.3, 0), q));
  EXPECT_EQ(q, sentinel);
  // Not finite.
  Pose nan_pose = Pose::fromXYZYaw(0, 0.087, -0.6, 0);
  nan_pose.translation.x() = std::nan("");
  EXPECT_FALSE(k.inverse(Side::Left, nan_pose, q));
  EXPECT_EQ(q, sentinel);
  // Exactly stretched is reachable.
  EXPECT_TRUE(k.inverse(Side::Left, k.soleInBase(Side::Left, LegAngles::Zero()), q));
  EXPECT_TRUE(q.allFinite());
  EXPECT_NEAR(q.norm(), 0.0, 1e-6);
}

TEST(HumanoidKinematics, ContactJacobianMatchesFiniteDifferences) {
  const HumanoidKinematics k;
  std::mt19937_64 rng(7);
  const double h = 1e-6;
  double worst = 0;
  for (int i = 0; i < 200; ++i) {
    const Side s = i % 2 ? Side::Right : Side::Left;
    const LegAngles q = randomAngles(rng);
    for (int c = 0; c < 4; ++c) {
      const Eigen::Matrix<double, 3, 6> J = k.contactJacobian(s, static_cast<Corner>(c), q);
      for (int j = 0; j < 6; ++j) {
        LegAngles qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        const Eigen::Vector3d fd = (k.contactsInBase(s, qp)[c] - k.contactsInBase(s, qm)[c]) / (2 * h);
        worst = std::max(worst, (fd - J.col(j)).norm());
      }
    }
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(HumanoidKinematics, SoleJacobianMatchesFiniteDifferences) {
  const HumanoidKinematics k;
  std::mt19937_64 rng(9);
  const double h = 1e-6;
  double worst = 0;
  for (int i = 0; i < 200; ++i) {
    const Side s = i % 2 ? Side::Right : Side::Left;
    const LegAngles q = randomAngles(rng);
    const Eigen::Matrix<double, 6, 6> J = k.soleJacobian(s, q);
    for (int j = 0; j < 6; ++j) {
      LegAngles qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Pose Tp = k.soleInBase(s, qp), Tm = k.soleInBase(s, qm);
      const Eigen::Vector3d v = (Tp.translation - Tm.translation) / (2 * h);
      // Angular velocity in the base frame: log(Rp Rm^T) / 2h.
      const Eigen::Vector3d w = so3Log(Tp.R() * Tm.R().transpose()) / (2 * h);
      worst = std::max(worst, (v - J.block<3, 1>(0, j)).norm());
      worst = std::max(worst, (w - J.block<3, 1>(3, j)).norm());
    }
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(HumanoidKinematics, EightContactsUseContactIndex) {
  const HumanoidKinematics k;
  std::mt19937_64 rng(3);
  Eigen::Matrix<double, 12, 1> q;
  q << randomAngles(rng), randomAngles(rng);
  const auto all = k.contactsInBase(q);
  for (Side s : {Side::Left, Side::Right}) {
    const auto one = k.contactsInBase(s, q.segment<6>(6 * static_cast<int>(s)));
    for (int c = 0; c < 4; ++c) EXPECT_EQ(all[contactIndex(s, static_cast<Corner>(c))], one[c]);
  }
}
