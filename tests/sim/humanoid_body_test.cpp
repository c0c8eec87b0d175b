#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cstdio>

#include "polygmap/core/depth_image.hpp"
#include "polygmap/perception/self_filter.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/humanoid_body.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/scripted_walk.hpp"
#include "sim/sim_params.hpp"
#include "sim/stair_scene.hpp"

using namespace polygmap;
using namespace polygmap::sim;

namespace {

struct Fixture {
  Scene scene = buildStairScene(StairSpec());
  HumanoidBody body;
  ScriptedWalk walk{scene, Pose::fromXYZYaw(-0.8, 0, 0, 0), WalkParams()};
  MujocoWorld world = [this] {
    MjcfOptions o;
    o.offwidth = 160;
    o.offheight = 120;
    o.robot_bodies = body.mjcf();
    return MujocoWorld::fromXml(toMjcf(scene, o));
  }();
};

}  // namespace

TEST(HumanoidBody, LinkPosesFollowTheKinematicChain) {
  const HumanoidDimensions d;
  const HumanoidBody body(d);
  const HumanoidKinematics k(d);
  ASSERT_EQ(body.linkNames().size(), 7u);
  const Pose T_wb = Pose::fromXYZRPY(0.3, -0.2, 0.64, 0.02, -0.05, 0.4);
  LegJointVector q;
  q << 0.1, 0.05, -0.4, 0.8, -0.4, -0.05, -0.1, -0.03, -0.2, 0.5, -0.3, 0.02;
  const std::vector<Pose> poses = body.linkPoses(T_wb, q);
  ASSERT_EQ(poses.size(), 7u);
  EXPECT_LT((poses[0].translation - T_wb.translation).norm(), 1e-15);
  for (Side s : {Side::Left, Side::Right}) {
    const int b = 1 + 3 * static_cast<int>(s);
    const LegAngles qs = q.segment<6>(6 * static_cast<int>(s));
    // The thigh starts at the hip, its -z axis reaches the knee (= the shank's origin), and the
    // shank's -z reaches the ankle; the foot is the sole frame.
    EXPECT_LT((poses[b].translation - T_wb * d.hipInBase(s)).norm(), 1e-12);
    EXPECT_LT((poses[b] * Eigen::Vector3d(0, 0, -d.thigh) - poses[b + 1].translation).norm(), 1e-12);
    const Pose sole = T_wb * k.soleInBase(s, qs);
    EXPECT_LT((poses[b + 1] * Eigen::Vector3d(0, 0, -d.shank) - sole * Eigen::Vector3d(0, 0, d.foot.sole_height)).norm(), 1e-12);
    EXPECT_LT((poses[b + 2].translation - sole.translation).norm(), 1e-12);
    EXPECT_LT((poses[b + 2].R() - sole.R()).norm(), 1e-12);
  }
}

TEST(HumanoidBody, MjcfLoadsAndMocapBodiesTakeThePoses) {
  Fixture f;
  const RobotState st = f.walk.at(9.0);
  f.body.apply(f.world, st.T_world_base, st.q);
  f.world.forward();
  const std::vector<Pose> want = f.body.linkPoses(st.T_world_base, st.q);
  for (size_t i = 0; i < want.size(); ++i) {
    const Pose got = f.world.bodyPose(f.body.linkNames()[i]);
    EXPECT_LT((got.translation - want[i].translation).norm(), 1e-9) << f.body.linkNames()[i];
    EXPECT_LT((got.R() - want[i].R()).norm(), 1e-9) << f.body.linkNames()[i];
  }
  // The feet are where the walk put the soles.
  EXPECT_LT((f.world.bodyPose("robot_l_foot").translation - st.T_world_sole[0].translation).norm(), 1e-9);
  EXPECT_LT((f.world.bodyPose("robot_r_foot").translation - st.T_world_sole[1].translation).norm(), 1e-9);
}

TEST(HumanoidBody, DepthCameraSeesTheFoot) {
  Fixture f;
  const RobotState st = f.walk.at(0.0);  // standing on the floor
  f.body.apply(f.world, st.T_world_base, st.q);
  f.world.forward();
  // A camera 0.5 m to the left of the left foot's centre, 25 mm above the sole, looking at it
  // horizontally (optical z = world -y, optical y = world -z).
  const FootGeometry& foot = HumanoidDimensions().foot;
  const Eigen::Vector3d centre = st.T_world_sole[0] * Eigen::Vector3d(0.5 * (foot.ankle_to_toe - foot.ankleToHeel()), 0, 0);
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitX();
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(2) = -Eigen::Vector3d::UnitY();
  const Pose T_wc(R, centre + Eigen::Vector3d(0, 0.5, 0.025));
  CameraIntrinsics K;
  K.width = 160;
  K.height = 120;
  K.fx = K.fy = 115;
  K.cx = 79.5;
  K.cy = 59.5;
  DepthRenderer renderer;
  DepthImage depth;
  cv::Mat1i labels;
  renderer.render(f.world, T_wc, K, 0.1f, 4.0f, depth, &labels);
  // Centre pixel: the foot's outer side face, half a sole width nearer than the sole's centre line.
  EXPECT_NEAR(depth.depth(60, 80), 0.5 - 0.5 * foot.width, 0.003);
  EXPECT_EQ(labels(60, 80), 0);
  // 0.25 m ahead along the view's x (world -x): past both feet, the ray meets no robot link.
  const int u = 80 + static_cast<int>(0.25 * 115 / 0.5);
  const float far = depth.depth(60, u);
  EXPECT_TRUE(far == 0.0f || far > 0.6f) << far;
}

TEST(HumanoidBody, TheSelfFilterCutsTheLegsTheCameraSeesAndLittleElse) {
  // The robot's own camera (default mount and intrinsics) over a scripted climb: rendered with
  // and without the body, the difference is the robot. The self-filter, posed from the true joint
  // angles, must remove every robot pixel and few others (the tread right around the feet within
  // the margin, seen past the legs).
  Fixture f;
  MjcfOptions bare;
  bare.offwidth = 640;
  bare.offheight = 480;
  MujocoWorld no_body = MujocoWorld::fromXml(toMjcf(f.scene, bare));
  MjcfOptions full = bare;
  full.robot_bodies = f.body.mjcf();
  MujocoWorld with_body = MujocoWorld::fromXml(toMjcf(f.scene, full));
  const DepthCameraParams cam;
  const Pose T_base_cam = cameraMountInBase(cam);
  const HumanoidKinematics kin;
  const perception::SelfFilter filter(cam.intrinsics, static_cast<float>(cam.min_range), static_cast<float>(cam.max_range));
  DepthRenderer renderer;
  DepthImage a, b;
  long robot_px = 0, robot_kept = 0, other_px = 0, other_cut = 0;
  for (double t = 0.5; t < f.walk.duration(); t += 0.7) {
    const RobotState st = f.walk.at(t);
    f.body.apply(with_body, st.T_world_base, st.q);
    with_body.forward();
    no_body.forward();
    const Pose T_wc = st.T_world_base * T_base_cam;
    renderer.render(with_body, T_wc, cam.intrinsics, static_cast<float>(cam.min_range), static_cast<float>(cam.max_range), a);
    renderer.render(no_body, T_wc, cam.intrinsics, static_cast<float>(cam.min_range), static_cast<float>(cam.max_range), b);
    cv::Mat1f cut = a.depth.clone();
    filter.apply(cut, perception::legShapeInCamera(kin, st.q, T_base_cam, 0.03));
    for (int v = 0; v < a.height(); ++v) {
      for (int u = 0; u < a.width(); ++u) {
        const float za = a.depth(v, u), zb = b.depth(v, u);
        if (za <= 0.0f) continue;
        const bool robot = zb <= 0.0f || za < zb - 0.002f;
        if (robot) {
          ++robot_px;
          robot_kept += cut(v, u) > 0.0f;
        } else {
          ++other_px;
          other_cut += cut(v, u) == 0.0f;
        }
      }
    }
  }
  ASSERT_GT(robot_px, 10000) << "the camera should see the legs";
  EXPECT_EQ(robot_kept, 0) << robot_kept << " of " << robot_px << " robot pixels kept";
  EXPECT_LT(static_cast<double>(other_cut) / other_px, 0.02) << other_cut << " of " << other_px;
  RecordProperty("robot_px", std::to_string(robot_px));
  RecordProperty("other_cut", std::to_string(other_cut));
  std::printf("robot pixels %ld (kept %ld), others %ld (cut %ld, %.2f%%)\n", robot_px, robot_kept, other_px, other_cut,
              100.0 * other_cut / other_px);
}
