// The paper's footstep-planning equations (and where the swing departs from them), one test each.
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

namespace {
/// The documented rise g(u) = sin(pi/2 h(u)) with its blend b.
double documentedRise(double u) {
  const double b = SwingProfile::kBlend;
  const double h = (u < b ? u * u / (2 * b) : u - b / 2) / (1 - b / 2);
  return std::sin(M_PI / 2 * h);
}
}  // namespace

TEST(SwingProfile, ValuesAtTheCharacteristicTimes) {
  SwingProfile p{0.13, 0.26, 0.33, 0.3, 0.4};
  EXPECT_DOUBLE_EQ(p.duration(), 0.7);
  EXPECT_NEAR(p.z(0.0), 0.13, 1e-12);
  EXPECT_NEAR(p.z(0.3), 0.33, 1e-12);
  EXPECT_NEAR(p.z(0.7), 0.26, 1e-12);
  // Half way through the lift (past the blend): z_s + (z_a - z_s) sin(pi/2 (0.5 - b/2) / (1 - b/2)).
  EXPECT_NEAR(p.z(0.15), 0.13 + 0.20 * std::sin(M_PI / 2 * (0.5 - SwingProfile::kBlend / 2) / (1 - SwingProfile::kBlend / 2)), 1e-12);
  // In the landing's blend, 2 % of t_land before touchdown: z_l + (z_a - z_l) g(0.02).
  EXPECT_NEAR(p.z(0.7 - 0.008), 0.26 + 0.07 * documentedRise(0.02), 1e-12);
  for (double t = 0.0; t <= 0.3; t += 0.01) EXPECT_NEAR(p.z(t), 0.13 + 0.20 * documentedRise(t / 0.3), 1e-12) << t;
}

TEST(SwingProfile, LeavesPassesTheApexAndLandsAtRest) {
  // The paper's quarter waves leave and meet the ground at their largest vertical speed; this
  // profile does so at rest, passes the apex at rest, and its velocity is continuous.
  SwingProfile p{0.0, 0.13, 0.25, 0.3, 0.3};
  const double e = 1e-7;
  EXPECT_NEAR(p.zdot(e), 0.0, 1e-4);
  EXPECT_NEAR(p.zdot(0.6 - e), 0.0, 1e-4);
  EXPECT_NEAR(p.z(0.3 - e), p.z(0.3 + e), 1e-6);
  EXPECT_NEAR(p.zdot(0.3 - e), 0.0, 1e-5);
  EXPECT_NEAR(p.zdot(0.3 + e), 0.0, 1e-5);
  const double tb = SwingProfile::kBlend * 0.3;  // the end of the lift's blend
  EXPECT_NEAR(p.zdot(tb - e), p.zdot(tb + e), 1e-4);
  // Monotone up, then monotone down.
  for (double t = 0.001; t < 0.3; t += 0.001) EXPECT_GE(p.z(t + 0.001), p.z(t)) << t;
  for (double t = 0.301; t < 0.599; t += 0.001) EXPECT_LE(p.z(t + 0.001), p.z(t)) << t;
}

TEST(SwingProfile, SpeedBoundAndAffineInTheApex) {
  SwingProfile p{0.0, 0.13, 0.25, 0.3, 0.3};
  // Finite differences match zdot; |zdot| never exceeds the stated bound, which is reached at
  // the end of the lift's blend (the larger rise).
  double worst = 0.0;
  for (double t = 0.0005; t < 0.5995; t += 0.0005) {
    const double fd = (p.z(t + 1e-7) - p.z(t - 1e-7)) / 2e-7;
    EXPECT_NEAR(fd, p.zdot(t), 2e-4) << t;
    worst = std::max(worst, std::abs(p.zdot(t)));
  }
  EXPECT_LE(worst, p.maxVerticalSpeed() + 1e-12);
  EXPECT_NEAR(std::abs(p.zdot(SwingProfile::kBlend * 0.3)), p.maxVerticalSpeed(), 1e-9);
  // Affine in the apex: z = alpha + beta z_apex.
  double a, b;
  p.affine(0.1, a, b);
  EXPECT_NEAR(a + b * p.z_apex, p.z(0.1), 1e-12);
  EXPECT_NEAR(b, documentedRise(0.1 / 0.3), 1e-12);
}

TEST(SwingProgress, SmoothstepOverTStepAfterTheLiftDelay) {
  auto smooth = [](double f) { return f * f * (3.0 - 2.0 * f); };
  // rho = 0: over the whole swing T = 0.6 s.
  EXPECT_NEAR(swingProgress(0.15, 0.3, 0.3, 0.0), smooth(0.25), 1e-12);
  EXPECT_NEAR(swingProgress(0.3, 0.3, 0.3, 0.0), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(swingProgress(0.6, 0.3, 0.3, 0.0), 1.0);
  // rho = 0.5: still for 0.15 s, a smoothstep over t_step = 0.3 s, still for the last 0.15 s.
  EXPECT_DOUBLE_EQ(swingProgress(0.1, 0.3, 0.3, 0.5), 0.0);
  EXPECT_NEAR(swingProgress(0.30, 0.3, 0.3, 0.5), 0.5, 1e-12);
  EXPECT_NEAR(swingProgress(0.25, 0.3, 0.3, 0.5), smooth((0.25 - 0.15) / 0.3), 1e-12);
  EXPECT_DOUBLE_EQ(swingProgress(0.5, 0.3, 0.3, 0.5), 1.0);
}

TEST(SwingProgress, StartsAndStopsAtRestWithThePeakSpeedRatio) {
  // Finite-difference speed of the progress (per unit of t_step = 0.6 s, rho = 0).
  const double h = 1e-6, T = 0.6;
  auto speed = [&](double t) { return (swingProgress(t + h, 0.3, 0.3, 0.0) - swingProgress(t - h, 0.3, 0.3, 0.0)) / (2 * h) * T; };
  EXPECT_NEAR(speed(1e-5), 0.0, 1e-3);
  EXPECT_NEAR(speed(T - 1e-5), 0.0, 1e-3);
  EXPECT_NEAR(speed(0.5 * T), kSwingPeakSpeedRatio, 1e-6);  // the mean speed is 1 per t_step
}

TEST(SwingProgress, FractionInvertsTheProgress) {
  for (double f : {0.0, 0.01, 0.2, 0.5, 0.77, 0.99, 1.0}) {
    const double u = swingProgress(f * 0.6, 0.3, 0.3, 0.0);
    EXPECT_NEAR(swingProgressFraction(u), f, 1e-9) << f;
  }
  EXPECT_NEAR(swingProgressFraction(-0.5), 0.0, 1e-12);
  EXPECT_NEAR(swingProgressFraction(2.0), 1.0, 1e-12);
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
