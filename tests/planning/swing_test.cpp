// The paper's footstep-planning equations, one test each.
#include <cmath>

#include <gtest/gtest.h>

#include "polygmap/planning/swing.hpp"

using namespace polygmap;
using namespace polygmap::planning;

TEST(FootOffset, PaperEquationAtZeroAndNinetyDegrees) {
  TorsoPose t;
  t.position = {1.0, 2.0, 0.8};
  t.yaw = 0.0;
  // b_f = [0, +-y_b, -z_t], R_z(0) = I.
  EXPECT_TRUE(footFromTorso(t, Side::Left, 0.1, 0.72).isApprox(Eigen::Vector3d(1.0, 2.1, 0.08)));
  EXPECT_TRUE(footFromTorso(t, Side::Right, 0.1, 0.72).isApprox(Eigen::Vector3d(1.0, 1.9, 0.08)));
  t.yaw = M_PI / 2;  // R_z(90 deg) maps +y to -x: the left foot is at -x.
  EXPECT_LT((footFromTorso(t, Side::Left, 0.1, 0.72) - Eigen::Vector3d(0.9, 2.0, 0.08)).norm(), 1e-12);
  EXPECT_LT((footFromTorso(t, Side::Right, 0.1, 0.72) - Eigen::Vector3d(1.1, 2.0, 0.08)).norm(), 1e-12);
  // The offset always has length sqrt(y_b^2 + z_t^2) whatever the yaw.
  t.yaw = 0.7;
  EXPECT_NEAR((footFromTorso(t, Side::Left, 0.1, 0.72) - t.position).norm(), std::hypot(0.1, 0.72), 1e-12);
}

TEST(SwingProfile, ValuesAtTheCharacteristicTimes) {
  SwingProfile p{0.13, 0.26, 0.33, 0.3, 0.4};
  EXPECT_DOUBLE_EQ(p.duration(), 0.7);
  EXPECT_NEAR(p.z(0.0), 0.13, 1e-12);
  EXPECT_NEAR(p.z(0.3), 0.33, 1e-12);
  EXPECT_NEAR(p.z(0.7), 0.26, 1e-12);
  // Half way through the lift: z_s + (z_a - z_s) sin(pi/4).
  EXPECT_NEAR(p.z(0.15), 0.13 + 0.20 * std::sin(M_PI / 4), 1e-12);
  // Half way through the landing: z_l + (z_a - z_l) cos(pi/4).
  EXPECT_NEAR(p.z(0.5), 0.26 + 0.07 * std::cos(M_PI / 4), 1e-12);
}

TEST(SwingProfile, EqualsThePapersFormWhenStartAndLandingAreAtZero) {
  const double zmax = 0.1, tl = 0.25, td = 0.35;
  SwingProfile p{0.0, 0.0, zmax, tl, td};
  for (double t = 0.0; t <= tl + td; t += 0.01) {
    const double paper = t <= tl ? zmax * std::sin(M_PI * t / (2 * tl)) : zmax * std::cos(M_PI * (t - tl) / (2 * td)) + 0.0;
    EXPECT_NEAR(p.z(t), paper, 1e-12) << t;
  }
}

TEST(SwingProfile, ContinuousWhereThePrintedFormulaJumps) {
  // The printed formula jumps by z0 at t_lift; the continuous form does not, and its velocity
  // is 0 from both sides of the apex.
  SwingProfile p{0.0, 0.13, 0.25, 0.3, 0.3};
  const double e = 1e-7;
  EXPECT_NEAR(p.z(0.3 - e), p.z(0.3 + e), 1e-6);
  EXPECT_NEAR(p.zdot(0.3 - e), 0.0, 1e-5);
  EXPECT_NEAR(p.zdot(0.3 + e), 0.0, 1e-5);
  // Finite differences match zdot; |zdot| never exceeds the stated bound.
  double worst = 0.0;
  for (double t = 0.001; t < 0.599; t += 0.001) {
    const double fd = (p.z(t + 1e-6) - p.z(t - 1e-6)) / 2e-6;
    EXPECT_NEAR(fd, p.zdot(t), 1e-4) << t;
    worst = std::max(worst, std::abs(p.zdot(t)));
  }
  EXPECT_LE(worst, p.maxVerticalSpeed() + 1e-12);
  EXPECT_NEAR(p.maxVerticalSpeed(), 0.5 * M_PI * 0.25 / 0.3, 1e-12);
  // Affine in the apex: z = alpha + beta z_apex.
  double a, b;
  p.affine(0.1, a, b);
  EXPECT_NEAR(a + b * p.z_apex, p.z(0.1), 1e-12);
  EXPECT_NEAR(b, std::sin(M_PI * 0.1 / 0.6), 1e-12);
}

TEST(SwingProgress, LinearOverTStepAfterTheLiftDelay) {
  // rho = 0: the paper's x_f(t) = x_s + (x_e - x_s) t / t_step with t_step = T.
  EXPECT_DOUBLE_EQ(swingProgress(0.15, 0.3, 0.3, 0.0), 0.25);
  EXPECT_DOUBLE_EQ(swingProgress(0.6, 0.3, 0.3, 0.0), 1.0);
  // rho = 0.5: still for 0.15 s, linear over t_step = 0.3 s, still for the last 0.15 s.
  EXPECT_DOUBLE_EQ(swingProgress(0.1, 0.3, 0.3, 0.5), 0.0);
  EXPECT_NEAR(swingProgress(0.30, 0.3, 0.3, 0.5), 0.5, 1e-12);
  EXPECT_NEAR(swingProgress(0.25, 0.3, 0.3, 0.5), (0.25 - 0.15) / 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(swingProgress(0.5, 0.3, 0.3, 0.5), 1.0);
}

TEST(RotatingRectangle, OverlapTest) {
  RotatingRectangle a{{0, 0}, 0.26, 0.096, 0.0};
  RotatingRectangle b{{0, 0.2}, 0.26, 0.096, 0.0};
  EXPECT_FALSE(rectanglesOverlap(a, b));  // parallel feet 0.2 m apart
  b.centre = {0.0, 0.09};
  EXPECT_TRUE(rectanglesOverlap(a, b));   // 0.09 < 0.096: the soles overlap by 6 mm
  b.centre = {0.0, 0.097};
  EXPECT_FALSE(rectanglesOverlap(a, b));
  // Rotated: a foot turned 90 deg whose centre is 0.14 m ahead reaches back 0.13 m < 0.13 + 0.048.
  b = {{0.16, 0.0}, 0.26, 0.096, M_PI / 2};
  EXPECT_TRUE(rectanglesOverlap(a, b));
  b.centre = {0.13 + 0.048 + 0.001, 0.0};
  EXPECT_FALSE(rectanglesOverlap(a, b));
  // 45 deg: axis-aligned bounding boxes overlap, but the separating axis of the rotated one exists.
  RotatingRectangle c{{0.0, 0.0}, 0.2, 0.02, M_PI / 4};
  RotatingRectangle d{{0.09, -0.09}, 0.02, 0.02, 0.0};
  EXPECT_FALSE(rectanglesOverlap(c, d));
  d.centre = {0.0, 0.0};
  EXPECT_TRUE(rectanglesOverlap(c, d));
}

TEST(RotatingRectangle, SegmentDistance) {
  RotatingRectangle r{{0, 0}, 0.26, 0.096, 0.0};
  // A riser edge across the path 5 cm ahead of the toe.
  EXPECT_NEAR(segmentRectangleDistance({0.18, -1}, {0.18, 1}, r), 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(segmentRectangleDistance({0.1, -1}, {0.1, 1}, r), 0.0);
  // Diagonal to a corner.
  EXPECT_NEAR(segmentRectangleDistance({0.16, 0.078}, {0.2, 0.078}, r), std::hypot(0.03, 0.03), 1e-12);
  EXPECT_NEAR(r.distance({0.13, 0.0}), 0.0, 1e-15);
}

TEST(SwingLeg, PapersRule) {
  TorsoPose a;
  TorsoPose b = a;
  b.position = {0.3, 0.0, 0.0};
  EXPECT_EQ(swingLeg(a, b), Side::Right);  // straight ahead: Delta y = 0, no turn -> right
  b.position = {0.3, 0.05, 0.0};
  EXPECT_EQ(swingLeg(a, b), Side::Left);   // moving left
  b.position = {0.3, -0.05, 0.0};
  EXPECT_EQ(swingLeg(a, b), Side::Right);
  b.yaw = 0.2;
  EXPECT_EQ(swingLeg(a, b), Side::Left);   // turning left
  // Delta p_t is expressed in the previous torso frame: facing +y, moving to +x is moving right.
  a.yaw = M_PI / 2;
  b = a;
  b.position = {0.1, 0.3, 0.0};
  EXPECT_EQ(swingLeg(a, b), Side::Right);
  b.position = {-0.1, 0.3, 0.0};
  EXPECT_EQ(swingLeg(a, b), Side::Left);
}

TEST(Discretisation, TiIsIDt) {
  const auto t = discretise(0.55, 0.01);
  ASSERT_EQ(t.size(), 55u);
  for (size_t i = 0; i < t.size(); ++i) EXPECT_DOUBLE_EQ(t[i], (i + 1) * 0.01);
  EXPECT_TRUE(discretise(1.0, 0.0).empty());
  EXPECT_NEAR(roundToStep(0.304, 0.01), 0.30, 1e-12);
  EXPECT_NEAR(roundToStep(0.001, 0.01), 0.01, 1e-12);
}
