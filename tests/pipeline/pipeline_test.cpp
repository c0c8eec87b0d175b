// Wiring of the Pipeline: pose interpolation at the frame stamp, out-of-order inputs refused and
// counted, the map fed by perception, candidates from the map; and the offline replay of a
// recorded closed-loop run giving the live run's plan.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "io/config.hpp"
#include "io/dataset.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"
#include "polygmap/pipeline/pipeline.hpp"
#include "../perception/synthetic_stairs.hpp"
#include "../planning/stair_polygons.hpp"
#include "sim/closed_loop.hpp"
#include "sim/scenario.hpp"

namespace polygmap {
namespace {

pipeline::PipelineParams smallParams() {
  Config cfg = loadConfig({defaultConfigPath()});
  cfg.sim.camera.intrinsics.width = 320;
  cfg.sim.camera.intrinsics.height = 240;
  cfg.sim.camera.intrinsics.fx = cfg.sim.camera.intrinsics.fy = 230;
  cfg.sim.camera.intrinsics.cx = 159.5;
  cfg.sim.camera.intrinsics.cy = 119.5;
  return sim::pipelineParams(cfg);
}

/// Standing joint angles for a base `h` above the soles (feet under the hips).
LegJointVector standing(const HumanoidDimensions& d, double h) {
  HumanoidKinematics k(d);
  LegJointVector q = LegJointVector::Zero();
  for (Side s : {Side::Left, Side::Right}) {
    LegAngles qs = LegAngles::Zero();
    const Eigen::Vector3d hip = d.hipInBase(s);
    EXPECT_TRUE(k.inverse(s, Pose::fromXYZYaw(hip.x(), hip.y(), -h, 0.0), qs));
    q.segment<6>(6 * static_cast<int>(s)) = qs;
  }
  return q;
}

/// Feeds a robot standing still but turning its base (gyro yaw rate) at 500 Hz up to t_end.
struct Feeder {
  pipeline::Pipeline& p;
  LegJointVector q;
  double yaw_rate = 0.5;
  long k = 1;
  std::vector<estimation::Odometry> out{};
  void until(double t_end) {
    for (; k / 500.0 <= t_end + 1e-12; ++k) {
      const double t = k / 500.0;
      JointSample j;
      j.t = t;
      j.q = q;
      p.onJoints(j);
      ContactSample c;
      c.t = t;
      p.onContacts(c);
      ImuSample s;
      s.t = t;
      s.accel = Eigen::Vector3d(0, 0, 9.81);
      s.gyro = Eigen::Vector3d(0, 0, yaw_rate);
      if (auto o = p.onImu(s)) out.push_back(*o);
    }
  }
};

/// Depth of a level floor at z = 0 seen from T_world_cam.
DepthImage floorDepth(const CameraIntrinsics& K, const Pose& T_world_cam, double stamp) {
  DepthImage d;
  d.stamp = stamp;
  d.depth = cv::Mat1f(K.height, K.width, 0.0f);
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d ray_c((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const Eigen::Vector3d ray_w = T_world_cam.R() * ray_c;
      if (ray_w.z() >= -1e-6) continue;
      const double z = -T_world_cam.translation.z() / ray_w.z();  // ray_c has unit depth
      if (z < 4.0) d.depth(v, u) = static_cast<float>(z);
    }
  }
  return d;
}

TEST(Pipeline, FramePoseIsInterpolatedAtTheFrameStampAndOutOfOrderInputsAreRefused) {
  const auto P = smallParams();
  pipeline::Pipeline p(P);
  const double h = 0.72;
  p.setInitialPose(Pose::fromXYZYaw(0, 0, h, 0));
  Feeder f{p, standing(P.robot, h)};
  f.until(0.5);
  ASSERT_FALSE(f.out.empty());
  // A frame between two IMU samples (0.5011: after the latest pose at 0.5) waits for the next one.
  const double stamp = 0.5011;
  const Pose T_cam_guess = p.odometry()->odom_fused * P.T_base_camera;
  EXPECT_TRUE(p.onDepth(floorDepth(P.intrinsics, T_cam_guess, stamp)));
  EXPECT_EQ(p.stats().frames_processed + p.stats().frames_failed, 0);
  f.until(0.503);
  ASSERT_EQ(p.stats().frames_processed, 1) << p.lastFrame().reason;
  // The bracketing odometry outputs at 0.500 and 0.502 and the expected interpolation.
  const estimation::Odometry* a = nullptr;
  const estimation::Odometry* b = nullptr;
  for (const auto& o : f.out) {
    if (std::abs(o.t - 0.500) < 1e-9) a = &o;
    if (std::abs(o.t - 0.502) < 1e-9) b = &o;
  }
  ASSERT_TRUE(a && b);
  const Pose expected = interpolate(a->odom_fused, b->odom_fused, (stamp - 0.5) / 0.002);
  const Pose& used = p.lastFrame().T_world_base;
  EXPECT_NEAR((used.translation - expected.translation).norm(), 0.0, 1e-12);
  EXPECT_NEAR(used.rotation.angularDistance(expected.rotation), 0.0, 1e-12);
  // The base turns at 0.5 rad/s: the frame's pose is not the latest one.
  EXPECT_GT(used.rotation.angularDistance(p.odometry()->odom_fused.rotation), 1e-4);
  const Pose cam = used * P.T_base_camera;
  EXPECT_NEAR((p.lastFrame().T_world_cam.translation - cam.translation).norm(), 0.0, 1e-12);

  // Out of order: an IMU sample, a joint sample and a frame not after the previous ones.
  const long before = p.stats().refused_out_of_order;
  ImuSample old;
  old.t = 0.25;
  old.accel = Eigen::Vector3d(0, 0, 9.81);
  EXPECT_FALSE(p.onImu(old).has_value());
  JointSample oj;
  oj.t = 0.25;
  EXPECT_FALSE(p.onJoints(oj));
  EXPECT_FALSE(p.onDepth(floorDepth(P.intrinsics, cam, stamp)));
  EXPECT_EQ(p.stats().refused_out_of_order, before + 3);
}

TEST(Pipeline, AStaggeredStanceGetsOneSupportPerSoleHeightNeverTheirMean) {
  // An SS stance on stairs: the left sole 0.28 m ahead and 0.13 m up (a tread above), the right
  // on the floor; nothing mapped yet (the camera cannot see under the robot).
  const auto P = smallParams();
  pipeline::Pipeline p(P);
  const double h = 0.72;
  p.setInitialPose(Pose::fromXYZYaw(0, 0, h, 0));
  HumanoidKinematics k(P.robot);
  LegJointVector q = LegJointVector::Zero();
  for (Side s : {Side::Left, Side::Right}) {
    LegAngles qs = LegAngles::Zero();
    const Eigen::Vector3d hip = P.robot.hipInBase(s);
    const Pose sole = s == Side::Left ? Pose::fromXYZYaw(hip.x() + 0.14, hip.y(), -h + 0.13, 0.0)
                                      : Pose::fromXYZYaw(hip.x() - 0.14, hip.y(), -h, 0.0);
    ASSERT_TRUE(k.inverse(s, sole, qs));
    q.segment<6>(6 * static_cast<int>(s)) = qs;
  }
  Feeder f{p, q, 0.0};
  f.until(0.2);
  const auto soles = p.solePoses();
  ASSERT_TRUE(soles);
  const double zl = (*soles)[0].translation.z(), zr = (*soles)[1].translation.z();
  ASSERT_NEAR(zl - zr, 0.13, 1e-3);
  const std::vector<Polygon3> sup = p.stanceSupports();
  ASSERT_EQ(sup.size(), 2u);
  // Each rectangle at its own sole's height, under that sole, and covering the torso's centre line.
  for (int i = 0; i < 2; ++i) {
    const Pose& S = (*soles)[i];
    const Polygon3& r = sup[i];
    for (const auto& v : r.vertices) EXPECT_NEAR(v.z(), S.translation.z(), 1e-9) << i;
    std::vector<Eigen::Vector2d> ring;
    for (const auto& v : r.vertices) ring.emplace_back(v.x(), v.y());
    for (const auto& c : P.robot.foot.corners()) EXPECT_TRUE(pointInPolygon(ring, (S * c).head<2>())) << i;
    const Eigen::Vector2d on_centre_line(S.translation.x(), p.odometry()->odom_fused.translation.y());
    EXPECT_TRUE(pointInPolygon(ring, on_centre_line)) << i;
  }
  // stanceSupport() (the first) is kept for existing callers.
  ASSERT_TRUE(p.stanceSupport());
  EXPECT_NEAR(p.stanceSupport()->vertices[0].z(), sup[0].vertices[0].z(), 1e-12);
}

TEST(Pipeline, TheStanceSupportReachesStanceSideMarginBesideTheOuterSoleEdges) {
  // Standing side by side, nothing mapped: one rectangle, from each sole's outer long edge out
  // by stance_side_margin (the first station of a turning approach moves the torso sideways).
  auto P = smallParams();
  P.stance_side_margin = 0.10;
  pipeline::Pipeline p(P);
  const double h = 0.72;
  p.setInitialPose(Pose::fromXYZYaw(0, 0, h, 0));
  Feeder f{p, standing(P.robot, h), 0.0};
  f.until(0.2);
  const auto soles = p.solePoses();
  ASSERT_TRUE(soles);
  const std::vector<Polygon3> sup = p.stanceSupports();
  ASSERT_EQ(sup.size(), 1u);
  std::vector<Eigen::Vector2d> ring;
  for (const auto& v : sup[0].vertices) ring.emplace_back(v.x(), v.y());
  const double w = 0.5 * P.robot.foot.width;
  for (int i = 0; i < 2; ++i) {
    const Pose& S = (*soles)[i];
    const double out = i == 0 ? 1.0 : -1.0;  // the left sole's outer edge is at +y
    const Eigen::Vector2d mid = (S * Eigen::Vector3d(P.robot.foot.ankle_to_toe - 0.5 * P.robot.foot.length, 0, 0)).head<2>();
    EXPECT_TRUE(pointInPolygon(ring, mid + Eigen::Vector2d(0, out * (w + 0.095)))) << i;
    EXPECT_FALSE(pointInPolygon(ring, mid + Eigen::Vector2d(0, out * (w + 0.105)))) << i;
  }
}

/// A robot standing still 0.72 m above a level floor at z = 0, its camera fed frames of it.
struct StandingOnFloor {
  pipeline::PipelineParams P = smallParams();
  pipeline::Pipeline p{P};
  Feeder f;
  StandingOnFloor() : f{p, standing(P.robot, 0.72)} {
    p.setInitialPose(Pose::fromXYZYaw(0, 0, 0.72, 0));
    f.yaw_rate = 0.0;
  }
  /// Frames 1..n at t = 0.1 i, each rendered from the odometry's camera pose lowered by drop(t);
  /// then the IMU on to 0.1 (n + 1).
  void frames(int n, const std::function<double(double)>& drop = [](double) { return 0.0; }) {
    for (int i = 1; i <= n; ++i) {
      const double t = 0.1 * i;
      f.until(t);
      Pose T_wc = p.odometry()->odom_fused * P.T_base_camera;
      T_wc.translation.z() -= drop(t);
      p.onDepth(floorDepth(P.intrinsics, T_wc, t + 1e-4));
    }
    f.until(0.1 * (n + 1));
  }
};

TEST(Pipeline, PerceptionFeedsTheMapAndTheMapGivesCandidates) {
  StandingOnFloor s;
  auto& p = s.p;
  s.frames(5);
  EXPECT_EQ(p.stats().frames_processed, 5) << p.lastFrame().reason;
  ASSERT_GE(p.map().polygons().size(), 1u);
  // The floor polygon is at z = 0 (the feet are on it).
  EXPECT_NEAR(p.map().polygons().front().meanHeight(), 0.0, 0.01);
  const foothold::FootholdResult r = p.footholds();
  EXPECT_GE(r.polygons_used, 1);
  EXPECT_NEAR(r.z_foot, 0.0, 0.01);
}

// The odometry drifts down against the world by 5 mm/s after the map settled (frames rendered
// from a camera that much lower than the odometry says): the floor reads ever higher in the
// frames. The map keeps it at 0; what planning gets (mapInOdometry) is at the frames' height.
TEST(Pipeline, PlanningGetsTheMapAtTheOdometrysHeight) {
  StandingOnFloor s;
  auto& p = s.p;
  auto drop = [](double t) { return 0.005 * std::max(0.0, t - 1.2); };
  s.frames(30, drop);
  const double drift = drop(3.0);
  ASSERT_EQ(p.stats().frames_processed, 30) << p.lastFrame().reason;
  const std::vector<Polygon3> map = p.map().polygons(), planning = p.mapInOdometry();
  ASSERT_EQ(map.size(), 1u);
  ASSERT_EQ(planning.size(), 1u);
  EXPECT_NEAR(map.front().meanHeight(), 0.0, 0.002);
  // 9 mm of drift at the end, less the low-pass's lag (5 mm/s x 0.5 s).
  EXPECT_NEAR(planning.front().meanHeight(), drift - 0.0025, 0.0015);
  EXPECT_NEAR(planning.front().meanHeight() - map.front().meanHeight(), p.map().odometryHeightOffset(), 1e-9);
  EXPECT_NEAR(planning.front().heightAt(0.5, 0.0), planning.front().meanHeight(), 1e-6);  // the plane moved too
}

// A flight ahead of the standing robot; from t = 2 s the odometry is 15 mm behind the camera in
// x (frames rendered from a camera that much farther forward than the odometry says): the frames
// see every nosing 15 mm nearer than the map has it. The map's outlines stay (its votes are
// mostly older frames'); the odometry's XY offset moves by the 15 mm, and what planning gets
// (mapInOdometry) by the offset.
TEST(Pipeline, PlanningGetsTheMapWhereTheOdometrySeesIt) {
  StandingOnFloor s;
  s.P.mapping.xy_smoothing_time = 0.0;  // the frame's estimate as it is
  s.P.intrinsics = CameraIntrinsics{};   // 640x480: at 320x240 a far nosing's pixel is ~15 mm deep
  pipeline::Pipeline p(s.P);
  p.setInitialPose(Pose::fromXYZYaw(0, 0, 0.72, 0));
  Feeder f{p, standing(s.P.robot, 0.72)};
  f.yaw_rate = 0.0;
  polygmap::testing::BoxStairs stairs;
  stairs.x0 = 0.7;
  stairs.width = 0.8;
  const double ahead = 0.015;
  // Before the shift the offset is the map's own error against the frames (its outlines lie on
  // the 1 cm vote raster): about 1 mm here.
  Eigen::Vector2d before = Eigen::Vector2d::Zero();
  for (int i = 1; i <= 25; ++i) {
    const double t = 0.1 * i;
    f.until(t);
    Pose T_wc = p.odometry()->odom_fused * s.P.T_base_camera;
    if (t >= 2.0) T_wc.translation.x() += ahead;
    DepthImage d = polygmap::testing::renderStairs(stairs, s.P.intrinsics, T_wc, polygmap::testing::NoiseModel{}, i);
    d.stamp = t + 1e-4;
    p.onDepth(d);
    f.until(t + 0.002);
    if (t > 1.45 && t < 1.95) before += p.map().odometryXYOffset() / 5.0;
  }
  f.until(2.6);
  ASSERT_EQ(p.stats().frames_processed, 25) << p.lastFrame().reason;
  EXPECT_LT(before.norm(), 0.003);
  EXPECT_NEAR(p.map().odometryXYOffset().x() - before.x(), -ahead, 0.002);
  EXPECT_NEAR(p.map().odometryXYOffset().y() - before.y(), 0.0, 0.002);
  const std::vector<Polygon3> map = p.map().polygons(), planning = p.mapInOdometry();
  ASSERT_GE(map.size(), 3u);  // the floor and treads
  ASSERT_EQ(planning.size(), map.size());
  const Eigen::Vector3d t = p.map().odometryOffset();
  EXPECT_EQ(t.head<2>(), p.map().odometryXYOffset());
  EXPECT_EQ(t.z(), p.map().odometryHeightOffset());
  for (size_t k = 0; k < map.size(); ++k) {
    ASSERT_EQ(planning[k].vertices.size(), map[k].vertices.size());
    for (size_t v = 0; v < map[k].vertices.size(); ++v) {
      EXPECT_NEAR((planning[k].vertices[v] - map[k].vertices[v] - t).norm(), 0.0, 1e-12);
      const Eigen::Vector3d& pv = planning[k].vertices[v];
      EXPECT_NEAR(planning[k].heightAt(pv.x(), pv.y()), pv.z(), 1e-9);  // the plane moved too
    }
  }
}

TEST(Pipeline, OfflineReplayOfARecordedRunGivesTheLivePlan) {
  const sim::Scenario sc = sim::loadScenario("stairs_4", std::string(POLYGMAP_SOURCE_DIR) + "/scenarios");
  Config cfg = sim::scenarioConfig(sc, loadConfig({defaultConfigPath()}));
  cfg.loop.max_steps = 1;  // the first plan is what is compared; one step keeps the test short
  const sim::Scene scene = sim::buildScene(sc);
  const std::string dir = ::testing::TempDir() + "/pipeline_replay_ds";
  std::filesystem::remove_all(dir);
  sim::ClimbOptions opt;
  opt.gait = "DS";
  opt.record_dir = dir;
  const sim::ClimbResult live = sim::runClimb(scene, Pose::fromXYZYaw(sc.start_x, sc.start_y, 0, sc.start_yaw), cfg, opt);
  ASSERT_TRUE(live.first_plan.ok) << live.first_plan.message();
  ASSERT_FALSE(live.first_plan.steps.empty());

  const io::Dataset data = io::readDataset(dir);
  ASSERT_FALSE(data.frames.empty());
  pipeline::Pipeline p(sim::pipelineParams(cfg));
  p.setInitialPose(data.base_groundtruth.front().pose);
  // Called back once per processed frame, with that frame's cycle timed by stage.
  long callbacks = 0, with_estimation = 0;
  sim::replayDataset(data, p, live.first_plan_stamp, [&](pipeline::Pipeline& q) {
    ++callbacks;
    const pipeline::FrameReport& f = q.lastFrame();
    if (!f.reason.empty()) return;
    const mapping::MapTimings& m = f.map.timings;
    EXPECT_LE(m.total, f.map_ms + 1e-9);  // addFrame inside the pipeline's map time
    const double parts = m.validate + m.associate + m.xy_offset + m.drift + m.merge + m.vote + m.outline + m.prune;
    EXPECT_NEAR(parts, m.total, 1e-6 + 1e-9 * m.total);
    EXPECT_GE(f.perception_ms, 0.0);
    EXPECT_GE(f.self_filter_ms, 0.0);
    if (f.estimation_ms > 0.0) ++with_estimation;
  });
  EXPECT_EQ(callbacks, p.stats().frames_processed + p.stats().frames_failed);
  EXPECT_GT(with_estimation, callbacks / 2);  // IMU (200 Hz+) and encoders between the 30 Hz frames
  const planning::Plan replayed = p.plan("DS", 2);
  ASSERT_TRUE(replayed.ok) << replayed.message();
  EXPECT_GT(p.lastPlanTimings().footholds, 0.0);
  EXPECT_GT(p.lastPlanTimings().planning, 0.0);
  ASSERT_EQ(replayed.steps.size(), live.first_plan.steps.size());
  for (size_t i = 0; i < replayed.steps.size(); ++i) {
    EXPECT_EQ(replayed.steps[i].footstep.side, live.first_plan.steps[i].footstep.side);
    EXPECT_NEAR((replayed.steps[i].footstep.position - live.first_plan.steps[i].footstep.position).norm(), 0.0, 1e-6);
    EXPECT_NEAR(replayed.steps[i].footstep.t_touchdown, live.first_plan.steps[i].footstep.t_touchdown, 1e-9);
  }
}

TEST(Pipeline, AStanceSupportJoinsTheSurfaceItContinuesOntoAtItsLevel) {
  using polygmap::test::rect;
  // The floor strip the camera saw before the first riser (x -0.2..0, 1.5 m wide), a tread, and
  // the support under the feet (x -0.6..-0.18, 0.4 m wide) 3 mm above the strip (estimation).
  std::vector<Polygon3> polys{rect(-0.2, 0.0, -0.75, 0.75, 0.0, 1), rect(0.0, 0.3, -0.75, 0.75, 0.15, 2)};
  const Polygon3 support = rect(-0.6, -0.18, -0.2, 0.2, 0.003, 0);
  pipeline::joinStanceSupports(polys, {support}, 0.02);
  ASSERT_EQ(polys.size(), 2u);  // joined, not added
  EXPECT_EQ(polys[0].id, 1);
  EXPECT_NEAR(polys[0].area, 0.2 * 1.5 + 0.4 * 0.4, 1e-6);  // the union (overlap 0.02 x 0.4 counted once)
  for (const auto& v : polys[0].vertices) EXPECT_NEAR(v.z(), 0.0, 1e-12);  // on the floor's plane
  EXPECT_NEAR(polys[1].area, 0.3 * 1.5, 1e-12);  // the tread untouched
  // A support a step below, or not touching anything: added as it is.
  std::vector<Polygon3> other{rect(-0.2, 0.0, -0.75, 0.75, 0.15, 1)};
  pipeline::joinStanceSupports(other, {support, rect(-2.0, -1.5, -0.2, 0.2, 0.0, 0)}, 0.02);
  ASSERT_EQ(other.size(), 3u);
  EXPECT_NEAR(other[0].area, 0.2 * 1.5, 1e-12);
}

}  // namespace
}  // namespace polygmap
