// The humanoid's link inertials and joint limits (core/humanoid_links.hpp, core/humanoid.hpp).
#include <cmath>

#include <gtest/gtest.h>

#include "polygmap/core/humanoid_links.hpp"

using namespace polygmap;

TEST(HumanoidLinks, MassIsTheSumOfTheConfiguredLinks) {
  HumanoidDimensions d;
  const LinkMasses& m = d.mass;
  const double expected = m.pelvis + m.torso + m.head + 2 * m.arm +
                          2 * (m.hip_yaw_link + m.hip_roll_link + m.thigh + m.shank + m.ankle_link + m.foot);
  EXPECT_NEAR(humanoidMass(d), expected, 1e-12);
  EXPECT_NEAR(humanoidMass(d), 44.5, 1e-9);  // the documented default, KUAVO-class (about 45 kg)
  d.mass.thigh = 5.0;
  EXPECT_NEAR(humanoidMass(d), expected + 2 * 1.5, 1e-12);
  EXPECT_EQ(humanoidLinks(d).size(), 17u);
}

TEST(HumanoidLinks, SolidInertiasMatchTheTextbookFormulas) {
  // Box 0.2 x 0.4 x 0.6 m of 3 kg: I_x = m (b^2 + c^2) / 12 = 3 (0.16 + 0.36) / 12 = 0.13.
  const Eigen::Vector3d box = boxInertia(3.0, Eigen::Vector3d(0.2, 0.4, 0.6));
  EXPECT_NEAR(box.x(), 0.13, 1e-12);
  EXPECT_NEAR(box.y(), 3.0 * (0.04 + 0.36) / 12, 1e-12);
  EXPECT_NEAR(box.z(), 3.0 * (0.04 + 0.16) / 12, 1e-12);
  // Cylinder r 0.05, l 0.3, 2 kg along z: I_z = m r^2 / 2, I_x = m (3 r^2 + l^2) / 12.
  const Eigen::Vector3d cyl = cylinderInertia(2.0, 0.05, 0.3);
  EXPECT_NEAR(cyl.z(), 0.0025, 1e-12);
  EXPECT_NEAR(cyl.x(), 2.0 * (3 * 0.0025 + 0.09) / 12, 1e-12);
  EXPECT_NEAR(cyl.x(), cyl.y(), 1e-15);
  EXPECT_NEAR(sphereInertia(2.5, 0.1).x(), 0.4 * 2.5 * 0.01, 1e-12);
}

TEST(HumanoidLinks, CentresOfMassSitOnTheLinksShapes) {
  const HumanoidDimensions d;
  for (const auto& l : humanoidLinks(d)) {
    EXPECT_GT(l.mass, 0.0) << l.name;
    EXPECT_GT(l.inertia.minCoeff(), 0.0) << l.name;
    if (l.name == "l_thigh") EXPECT_NEAR(l.com.z(), -0.5 * d.thigh, 1e-12);
    if (l.name == "r_shank") EXPECT_NEAR(l.com.z(), -0.5 * d.shank, 1e-12);
    if (l.name == "l_foot") {
      // The foot box spans the sole rectangle (x from -heel to toe) from the sole up to foot_top.
      EXPECT_NEAR(l.com.x(), d.foot.ankle_to_toe - 0.5 * d.foot.length, 1e-12);
      EXPECT_NEAR(l.com.z(), -d.foot.sole_height + 0.5 * d.body.foot_top, 1e-12);
    }
    if (l.name == "head") {
      // 166 cm: the head's top is 0.94 m above the base, the base 0.72 m above the soles.
      EXPECT_NEAR(l.com.z() + d.upper.head_radius + 0.72, 1.66, 1e-9);
    }
    if (l.name == "r_arm") EXPECT_LT(l.com.y(), 0.0);
  }
}

TEST(LegJointLimits, TheRightLegMirrorsYawAndRoll) {
  const LegJointLimits j;
  for (int i = 0; i < 6; ++i) {
    const JointLimit l = j.forLeg(Side::Left, i), r = j.forLeg(Side::Right, i);
    EXPECT_DOUBLE_EQ(l.max_torque, r.max_torque);
    if (i == 0 || i == 1 || i == 5) {
      EXPECT_DOUBLE_EQ(r.lower, -l.upper) << i;
      EXPECT_DOUBLE_EQ(r.upper, -l.lower) << i;
    } else {
      EXPECT_DOUBLE_EQ(r.lower, l.lower) << i;
      EXPECT_DOUBLE_EQ(r.upper, l.upper) << i;
    }
  }
  // The torque classes: 150 N m at the hips and knees, 80 N m at the ankles.
  EXPECT_DOUBLE_EQ(j.forLeg(Side::Left, 3).max_torque, 150.0);
  EXPECT_DOUBLE_EQ(j.forLeg(Side::Right, 4).max_torque, 80.0);
  // Left hip roll: outward (+) reaches farther than inward.
  EXPECT_GT(j.forLeg(Side::Left, 1).upper, -j.forLeg(Side::Left, 1).lower);
}
