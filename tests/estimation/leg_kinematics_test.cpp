// Leg kinematics: the analytic humanoid chain against the shipped URDF through KDL (1e-9 m).
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "polygmap/core/error.hpp"
#include "polygmap/estimation/estimation_params.hpp"
#include "polygmap/estimation/urdf_leg_kinematics.hpp"

using namespace polygmap;
using namespace polygmap::estimation;

namespace {

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string shippedUrdf() { return readFile(std::string(POLYGMAP_SOURCE_DIR) + "/urdf/humanoid.urdf"); }

UrdfLegKinematics makeUrdf(const std::string& xml) {
  const KinematicsParams p;
  return UrdfLegKinematics(xml, p.base_frame, splitNames(p.contact_frames), splitNames(p.joint_names));
}

LegJointVector randomJoints(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  LegJointVector q;
  for (int i = 0; i < kNumLegJoints; ++i) q[i] = u(rng);
  return q;
}

}  // namespace

TEST(UrdfLegKinematics, ShippedUrdfIsTheGeneratedOne) {
  const std::string shipped = shippedUrdf();
  ASSERT_FALSE(shipped.empty()) << "urdf/humanoid.urdf missing";
  EXPECT_EQ(shipped, humanoidUrdf(HumanoidDimensions()))
      << "regenerate urdf/humanoid.urdf with `polygmap estimate --print-urdf > urdf/humanoid.urdf`";
}

TEST(UrdfLegKinematics, MatchesAnalyticChainWithin1e9) {
  const UrdfLegKinematics urdf = makeUrdf(shippedUrdf());
  const AnalyticLegKinematics analytic;
  std::mt19937 rng(7);
  double worst_p = 0, worst_v = 0;
  for (int n = 0; n < 500; ++n) {
    const LegJointVector q = randomJoints(rng, 1.2), dq = randomJoints(rng, 3.0);
    ContactKinematics a, b;
    analytic.contacts(q, dq, a);
    urdf.contacts(q, dq, b);
    for (int i = 0; i < kNumContacts; ++i) {
      worst_p = std::max(worst_p, (a.position[i] - b.position[i]).norm());
      worst_v = std::max(worst_v, (a.velocity[i] - b.velocity[i]).norm());
    }
  }
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_v, 1e-9);
}

TEST(UrdfLegKinematics, GeneratedUrdfFollowsOtherDimensions) {
  HumanoidDimensions d;
  d.thigh = 0.40;
  d.shank = 0.37;
  d.hip_spacing = 0.22;
  d.foot.length = 0.22;
  d.foot.ankle_to_toe = 0.14;
  const UrdfLegKinematics urdf = makeUrdf(humanoidUrdf(d));
  const AnalyticLegKinematics analytic(d);
  std::mt19937 rng(11);
  for (int n = 0; n < 50; ++n) {
    const LegJointVector q = randomJoints(rng, 1.0), dq = randomJoints(rng, 2.0);
    ContactKinematics a, b;
    analytic.contacts(q, dq, a);
    urdf.contacts(q, dq, b);
    for (int i = 0; i < kNumContacts; ++i) {
      EXPECT_LT((a.position[i] - b.position[i]).norm(), 1e-9);
      EXPECT_LT((a.velocity[i] - b.velocity[i]).norm(), 1e-9);
    }
  }
}

// Straight legs: toe-left of the left foot at (ankle_to_toe, hip_y + w/2, -(hip_below + A + L + h)).
TEST(UrdfLegKinematics, ZeroPoseByHand) {
  const HumanoidDimensions d;
  const UrdfLegKinematics urdf = makeUrdf(shippedUrdf());
  ContactKinematics k;
  urdf.contacts(LegJointVector::Zero(), LegJointVector::Zero(), k);
  const double z = -(d.hip_below_base + d.thigh + d.shank + d.foot.sole_height);
  EXPECT_LT((k.position[contactIndex(Side::Left, Corner::ToeLeft)] -
             Eigen::Vector3d(d.foot.ankle_to_toe, 0.5 * d.hip_spacing + 0.5 * d.foot.width, z)).norm(), 1e-12);
  EXPECT_LT((k.position[contactIndex(Side::Right, Corner::HeelRight)] -
             Eigen::Vector3d(d.foot.ankle_to_toe - d.foot.length, -0.5 * d.hip_spacing - 0.5 * d.foot.width, z)).norm(), 1e-12);
  // Knee rate only: the contact moves on a circle about the knee axis (y): v = ω ŷ × (p − o_k).
  LegJointVector dq = LegJointVector::Zero();
  dq[3] = 2.0;
  urdf.contacts(LegJointVector::Zero(), dq, k);
  const Eigen::Vector3d knee(0, 0.5 * d.hip_spacing, -(d.hip_below_base + d.thigh));
  const Eigen::Vector3d p = k.position[contactIndex(Side::Left, Corner::ToeLeft)];
  EXPECT_LT((k.velocity[contactIndex(Side::Left, Corner::ToeLeft)] - Eigen::Vector3d(0, 2.0, 0).cross(p - knee)).norm(), 1e-12);
  EXPECT_LT(k.velocity[contactIndex(Side::Right, Corner::ToeLeft)].norm(), 1e-15);
}

TEST(UrdfLegKinematics, VelocityIsTheDerivativeOfPosition) {
  const UrdfLegKinematics urdf = makeUrdf(shippedUrdf());
  std::mt19937 rng(5);
  const LegJointVector q = randomJoints(rng, 1.0), dq = randomJoints(rng, 2.0);
  ContactKinematics k, k1, k0;
  const double h = 1e-6;
  urdf.contacts(q, dq, k);
  urdf.contacts(q + h * dq, dq, k1);
  urdf.contacts(q - h * dq, dq, k0);
  for (int i = 0; i < kNumContacts; ++i) EXPECT_LT((k.velocity[i] - (k1.position[i] - k0.position[i]) / (2 * h)).norm(), 1e-7);
}

TEST(UrdfLegKinematics, SoleLinkMatchesAnalyticSolePose) {
  const UrdfLegKinematics urdf = makeUrdf(shippedUrdf());
  const HumanoidKinematics fk;
  std::mt19937 rng(9);
  const LegJointVector q = randomJoints(rng, 1.0);
  for (Side s : {Side::Left, Side::Right}) {
    const Pose a = fk.soleInBase(s, q.segment<6>(6 * static_cast<int>(s)));
    const Pose b = urdf.linkInBase(s == Side::Left ? "l_sole" : "r_sole", q);
    EXPECT_LT((a.translation - b.translation).norm(), 1e-9);
    EXPECT_LT(so3Log(a.R().transpose() * b.R()).norm(), 1e-9);
  }
}

TEST(UrdfLegKinematics, BadInputIsRefusedWithReason) {
  const KinematicsParams p;
  const auto frames = splitNames(p.contact_frames);
  const auto joints = splitNames(p.joint_names);
  ASSERT_EQ(frames.size(), 8u);
  ASSERT_EQ(joints.size(), 12u);
  auto bad_frames = frames;
  bad_frames[3] = "no_such_link";
  EXPECT_THROW(UrdfLegKinematics(shippedUrdf(), p.base_frame, bad_frames, joints), InputError);
  EXPECT_THROW(UrdfLegKinematics(shippedUrdf(), p.base_frame, std::vector<std::string>(frames.begin(), frames.begin() + 7), joints), InputError);
  auto bad_joints = joints;
  bad_joints[0] = "no_such_joint";
  EXPECT_THROW(UrdfLegKinematics(shippedUrdf(), p.base_frame, frames, bad_joints), InputError);
  EXPECT_THROW(UrdfLegKinematics(shippedUrdf(), "pelvis", frames, joints), InputError);
  EXPECT_THROW(UrdfLegKinematics("<robot name='x'><link", p.base_frame, frames, joints), InputError);
  try {
    UrdfLegKinematics(shippedUrdf(), p.base_frame, bad_frames, joints);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_link"), std::string::npos) << e.what();
  }
}

TEST(SplitNames, TrimsAndDropsEmpty) {
  EXPECT_EQ(splitNames(" a, b ,,c "), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_TRUE(splitNames("").empty());
}
