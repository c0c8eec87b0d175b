// The acceptance test for the depth camera: the `stairs_4` scenario rendered at 640x480
// (noise off) from a known pose, against the scene's analytic raycast(): depth within 2 mm on
// >= 99% of valid pixels, labels equal to the analytic hit's surface id on >= 99% of pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/core.hpp>

#include "sim/depth_noise.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/scenario.hpp"
#include "sim/scene.hpp"
#include "sim/sim_params.hpp"

namespace polygmap::sim {
namespace {

/// The optical frame on the torso: at position_in_base, looking along base x pitched down.
Pose cameraInBase(const DepthCameraParams& c) {
  const double p = c.pitch_down_deg * M_PI / 180.0;
  const Eigen::Vector3d z(std::cos(p), 0.0, -std::sin(p));  // optical axis in base_link
  const Eigen::Vector3d x(0.0, -1.0, 0.0);                   // image right = base -y
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return Pose(R, c.position_in_base);
}

struct Result {
  int valid = 0, within = 0, label_ok = 0, pixels = 0;
  std::vector<int> seen;  // pixels per surface id
};

Result compareWithRaycast(const Scene& scene, const Pose& T, const CameraIntrinsics& K, const DepthImage& depth,
                          const cv::Mat1i& labels, float min_r, float max_r) {
  Result r;
  r.seen.assign(64, 0);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d ray = K.ray(u, v);  // z = 1 in the optical frame
      const auto hit = raycast(scene, T.translation, T.R() * ray);
      const double zref = hit ? hit->distance / ray.norm() : 0.0;
      const bool ref_valid = hit && zref >= min_r && zref <= max_r;
      const int ref_label = ref_valid ? hit->surface_id : 0;
      ++r.pixels;
      if (labels(v, u) == ref_label) ++r.label_ok;
      if (labels(v, u) > 0 && labels(v, u) < 64) ++r.seen[labels(v, u)];
      const float z = depth.depth(v, u);
      if (!ref_valid && z == 0.0f) continue;
      ++r.valid;
      if (ref_valid && z > 0.0f && std::abs(z - zref) <= 0.002) ++r.within;
    }
  return r;
}

/// Renders scenario `name` from its start pose moved `ahead` m towards the stairs and compares.
Result renderScenario(const std::string& name, double scale, double ahead, bool restrict_labels, int& n_surfaces) {
  const Scenario sc = loadScenario(name, POLYGMAP_SOURCE_DIR "/scenarios");
  const Scene scene = buildScene(sc);
  n_surfaces = static_cast<int>(scene.surfaces.size());
  const SimParams sim;
  const CameraIntrinsics K = sim.camera.intrinsics.scaled(scale);
  MjcfOptions opt;
  opt.offwidth = K.width;
  opt.offheight = K.height;
  MujocoWorld world = MujocoWorld::fromXml(toMjcf(scene, opt));

  // The robot base 0.78 m above the floor; the default L515-like camera mount (0.42 m above the
  // base, pitched down 50 deg).
  const double yaw = sc.start_yaw;
  const Pose T_world_base =
      Pose::fromXYZYaw(sc.start_x + ahead * std::cos(yaw), sc.start_y + ahead * std::sin(yaw), 0.78, yaw);
  const Pose T = T_world_base * cameraInBase(sim.camera);
  const float min_r = static_cast<float>(sim.camera.min_range), max_r = static_cast<float>(sim.camera.max_range);

  DepthRenderer renderer;
  if (restrict_labels) renderer.setSurfaces(scene.surfaces);
  DepthImage depth;
  cv::Mat1i labels;
  renderer.render(world, T, K, min_r, max_r, depth, &labels);
  const Result r = compareWithRaycast(scene, T, K, depth, labels, min_r, max_r);
  std::printf("%s %dx%d: %d of %d valid pixels within 2 mm, %d of %d labels agree\n", name.c_str(), K.width, K.height,
              r.within, r.valid, r.label_ok, r.pixels);
  return r;
}

TEST(DepthCameraStairs4, RenderMatchesAnalyticRaycastAt640x480) {
  int n = 0;
  const Result r = renderScenario("stairs_4", 1.0, 0.35, true, n);
  EXPECT_EQ(r.pixels, 640 * 480);
  EXPECT_GT(r.valid, r.pixels / 2);
  EXPECT_GE(r.within, 0.99 * r.valid) << r.within << " of " << r.valid << " valid pixels within 2 mm";
  EXPECT_GE(r.label_ok, 0.99 * r.pixels) << r.label_ok << " of " << r.pixels << " labels agree";
  // Every ground-truth surface (floor, four treads, top) is in view.
  int surfaces_seen = 0;
  for (int id = 1; id < 64; ++id) surfaces_seen += r.seen[id] > 500;
  EXPECT_GE(n, 5);
  EXPECT_EQ(surfaces_seen, n);
}

// The other stair kinds at a small resolution: nosings (tread backs hidden under the next
// nosing), spiral wedges (mesh prisms) and a flight down after a landing.
class DepthCameraScenarios : public ::testing::TestWithParam<const char*> {};

TEST_P(DepthCameraScenarios, RenderMatchesAnalyticRaycastAt160x120) {
  int n = 0;
  const Result r = renderScenario(GetParam(), 0.25, 0.35, true, n);
  EXPECT_GT(r.valid, r.pixels / 3);
  EXPECT_GE(r.within, 0.99 * r.valid) << r.within << " of " << r.valid;
  EXPECT_GE(r.label_ok, 0.99 * r.pixels) << r.label_ok << " of " << r.pixels;
  int surfaces_seen = 0;
  for (int id = 1; id < 64; ++id) surfaces_seen += r.seen[id] > 20;
  EXPECT_GE(surfaces_seen, 3);
}

INSTANTIATE_TEST_SUITE_P(Stairs, DepthCameraScenarios,
                         ::testing::Values("nosing", "spiral", "up_and_down", "dark_treads", "open_risers"));

}  // namespace
}  // namespace polygmap::sim
