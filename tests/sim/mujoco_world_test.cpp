// MujocoWorld: loading, errors as exceptions (never a prompt or exit), mocap bodies.
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <iostream>
#include <string>

#include "polygmap/core/error.hpp"
#include "sim/mujoco_world.hpp"

namespace polygmap::sim {
namespace {

const char* kXml = R"(<mujoco>
  <worldbody>
    <geom name="surface_1_floor" type="box" size="1 1 0.05" pos="0 0 -0.05"/>
    <body name="foot" mocap="true" pos="0 0 0.5"><geom type="box" size="0.1 0.05 0.02"/></body>
    <body name="free" pos="0 0 1"><freejoint/><geom type="sphere" size="0.1"/></body>
  </worldbody>
</mujoco>)";

TEST(MujocoWorld, LoadsFromStringAndMovesMocapBodies) {
  MujocoWorld w = MujocoWorld::fromXml(kXml);
  ASSERT_NE(w.model(), nullptr);
  EXPECT_EQ(w.model()->nmocap, 1);
  EXPECT_NEAR(w.bodyPose("foot").translation.z(), 0.5, 1e-12);
  const Pose target = Pose::fromXYZRPY(0.3, -0.2, 0.1, 0.1, -0.2, 0.7);
  w.setMocapPose("foot", target);
  w.forward();
  const Pose got = w.bodyPose("foot");
  EXPECT_LT((got.translation - target.translation).norm(), 1e-12);
  EXPECT_LT(got.rotation.angularDistance(target.rotation), 1e-9);
  EXPECT_EQ(w.mocapId("foot"), 0);
  EXPECT_THROW(w.mocapId("free"), InputError);     // not mocap
  EXPECT_THROW(w.mocapId("nothing"), InputError);  // unknown
  EXPECT_THROW(w.setMocapPose(3, target), InputError);
  Pose bad = target;
  bad.translation.y() = NAN;
  EXPECT_THROW(w.setMocapPose("foot", bad), InputError);
}

TEST(MujocoWorld, IsMovableAndUidsAreUnique) {
  MujocoWorld a = MujocoWorld::fromXml(kXml);
  MujocoWorld b = MujocoWorld::fromXml(kXml);
  EXPECT_NE(a.uid(), b.uid());
  const auto uid = a.uid();
  MujocoWorld c = std::move(a);
  EXPECT_EQ(c.uid(), uid);
  EXPECT_EQ(c.model()->nmocap, 1);
  b = std::move(c);
  EXPECT_EQ(b.uid(), uid);
}

TEST(MujocoWorld, BadXmlIsOneLineInputError) {
  for (const std::string& xml : {std::string(""), std::string("<mujoco><worldbody><geom type=\"box\"/>"),
                                std::string("<mujoco><worldbody><geom type=\"nonsense\" size=\"1\"/></worldbody></mujoco>"),
                                std::string("not xml at all")}) {
    try {
      MujocoWorld::fromXml(xml);
      FAIL() << "accepted: " << xml;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind("MJCF: ", 0), 0u) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      EXPECT_GT(msg.size(), 8u);
      std::cout << "  refused: " << msg << "\n";
    }
  }
  EXPECT_THROW(MujocoWorld::fromFile("/nonexistent/model.xml"), InputError);
}

TEST(MujocoWorld, MujocoErrorThrowsInsteadOfExiting) {
  installMujocoHandlers();
  // MuJoCo's default handler would print, wait for Enter and exit(1); ours throws.
  try {
    mju_error("forced failure\nsecond line");
    FAIL() << "mju_error returned";
  } catch (const MujocoError& e) {
    EXPECT_EQ(std::string(e.what()), "MuJoCo error: forced failure; second line");
  }
  // An error raised inside MuJoCo's C code (mjData stack overflow) unwinds too, and the process
  // carries on with the same world.
  MujocoWorld w = MujocoWorld::fromXml(kXml);
  EXPECT_THROW(mj_stackAlloc(w.data(), 1 << 30), MujocoError);
  w.forward();
  mju_warning("a warning");
  EXPECT_EQ(lastMujocoWarning(), "a warning");
}

}  // namespace
}  // namespace polygmap::sim
