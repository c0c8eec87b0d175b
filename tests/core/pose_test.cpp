#include <gtest/gtest.h>

#include <random>

#include "polygmap/core/pose.hpp"

using namespace polygmap;

TEST(So3, ExpLogRoundTripGeneric) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d w(u(rng), u(rng), u(rng));
    w = w.normalized() * (3.1 * std::abs(u(rng)));
    EXPECT_LT((so3Log(so3Exp(w)) - w).norm(), 1e-9) << w.transpose();
  }
}

TEST(So3, NearZero) {
  for (double a : {0.0, 1e-12, 1e-8, 1e-6, 1e-4}) {
    const Eigen::Vector3d w = a * Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    EXPECT_LT((so3Log(so3Exp(w)) - w).norm(), 1e-14 + 1e-9 * a);
    // exp against Eigen's AngleAxis
    const Eigen::Matrix3d R = a > 0 ? Eigen::AngleAxisd(a, w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
    EXPECT_LT((so3Exp(w) - R).norm(), 1e-12);
  }
}

TEST(So3, NearPi) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  for (double eps : {0.0, 1e-9, 1e-6, 1e-4, 1e-3, 2e-3}) {
    const double angle = M_PI - eps;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const Eigen::Vector3d w = so3Log(R);
    EXPECT_NEAR(w.norm(), angle, 1e-6);
    // The recovered rotation must equal R (at exactly pi, +-axis are both right).
    EXPECT_LT((so3Exp(w) - R).norm(), 1e-6) << "eps " << eps;
  }
}

TEST(Pose, ComposeInverse) {
  const Pose a = Pose::fromXYZRPY(1, 2, 3, 0.1, -0.2, 0.3);
  const Pose b = Pose::fromXYZRPY(-0.5, 0.4, 0.1, -0.3, 0.2, 1.3);
  const Eigen::Vector3d p(0.3, -0.7, 2.0);
  EXPECT_LT(((a * b) * p - a * (b * p)).norm(), 1e-12);
  EXPECT_LT(((a * a.inverse()) * p - p).norm(), 1e-12);
  EXPECT_NEAR(Pose::fromXYZYaw(0, 0, 0, 2.0).yaw(), 2.0, 1e-12);
}

TEST(Pose, YawOnlyKeepsPositionAndHeadingAndDropsTilt) {
  const Pose a = Pose::fromXYZRPY(1, -2, 0.5, 0.2, -0.15, 0.7);
  const Pose y = a.yawOnly();
  EXPECT_LT((y.translation - a.translation).norm(), 1e-15);
  EXPECT_NEAR(y.yaw(), a.yaw(), 1e-12);
  // Its z axis is world z: no roll or pitch left.
  EXPECT_LT((y.R() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  // The heading of a tilted body: its x axis projected on the floor.
  const Eigen::Vector3d x = a.R() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(y.yaw(), std::atan2(x.y(), x.x()), 1e-12);
}

TEST(Pose, InterpolateAndWrap) {
  const Pose a = Pose::fromXYZYaw(0, 0, 0, 0.0);
  const Pose b = Pose::fromXYZYaw(2, 0, 0, 1.0);
  const Pose m = interpolate(a, b, 0.5);
  EXPECT_NEAR(m.translation.x(), 1.0, 1e-12);
  EXPECT_NEAR(m.yaw(), 0.5, 1e-12);
  EXPECT_NEAR(std::abs(wrapAngle(3 * M_PI)), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-0.5), -0.5, 1e-12);
  EXPECT_NEAR(wrapAngle(2 * M_PI + 0.25), 0.25, 1e-12);
}

#include "polygmap/core/sensor_data.hpp"

TEST(PoseAtTime, InterpolatesAndRefusesGaps) {
  std::vector<StampedPose> v{{0.0, Pose::fromXYZYaw(0, 0, 0, 0)}, {1.0, Pose::fromXYZYaw(1, 0, 0, 0.5)},
                             {5.0, Pose::fromXYZYaw(2, 0, 0, 0)}};
  const auto m = poseAtTime(v, 0.25, 0.6);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->translation.x(), 0.25, 1e-12);
  EXPECT_NEAR(m->yaw(), 0.125, 1e-12);
  EXPECT_FALSE(poseAtTime(v, 3.0, 0.6));   // a 4 s hole between samples
  EXPECT_FALSE(poseAtTime(v, -1.0, 0.6));  // before the trajectory
  EXPECT_TRUE(poseAtTime(v, 5.5, 0.6));    // within max_gap after the end
  EXPECT_FALSE(poseAtTime({}, 0.0));
}
