// No perception outline crosses itself on the built-in scenarios: MuJoCo-rendered 640x480 frames
// with the scenario's sensor noise, from the robot's camera at the start and over every surface
// of the scenario's route and halfway between (the frames of a walk up, and down, the flight).
// Every region's image outline (kept or not) and every output polygon's XY ring (what the map's
// checkPolygon tests) is checked.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/config.hpp"
#include "polygmap/core/simple_polygon.hpp"
#include "polygmap/perception/plane_extractor.hpp"
#include "sim/depth_noise.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/scenario.hpp"
#include "sim/scene.hpp"

namespace polygmap::sim {
namespace {

struct Count {
  int frames = 0, image = 0, image_crossing = 0, world = 0, world_crossing = 0, undone = 0;
};

Count checkScenario(const std::string& name) {
  const Scenario scn = loadScenario(name, POLYGMAP_SOURCE_DIR "/scenarios");
  Config cfg;
  if (scn.config) applyConfigYaml(cfg, scn.config, scn.path);
  const Scene scene = buildScene(scn);
  const CameraIntrinsics K = cfg.sim.camera.intrinsics;
  MjcfOptions opt;
  opt.offwidth = K.width;
  opt.offheight = K.height;
  MujocoWorld world = MujocoWorld::fromXml(toMjcf(scene, opt));
  DepthRenderer renderer;
  renderer.setSurfaces(scene.surfaces);
  DepthNoiseModel noise(cfg.sim.depth_noise, static_cast<std::uint64_t>(scn.seed));
  perception::PlaneExtractor ex(cfg.perception, K);
  const float min_r = static_cast<float>(cfg.sim.camera.min_range), max_r = static_cast<float>(cfg.sim.camera.max_range);
  // The base over the start, then over each route surface's centroid and halfway between.
  std::vector<Eigen::Vector3d> stops{{scn.start_x, scn.start_y, 0.0}};
  for (size_t i = 1; i < scene.route.size(); ++i) {
    const Surface* s = scene.findSurface(scene.route[i]);
    if (!s || s->polygon.vertices.empty()) continue;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& v : s->polygon.vertices) c += v;
    c /= static_cast<double>(s->polygon.vertices.size());
    const Eigen::Vector3d& prev = stops.back();
    stops.push_back({0.5 * (prev.x() + c.x()), 0.5 * (prev.y() + c.y()), std::min(prev.z(), s->height)});
    stops.push_back({c.x(), c.y(), s->height});
  }
  Count n;
  perception::PerceptionResult r;
  for (const Eigen::Vector3d& b : stops) {
    const Pose T = Pose::fromXYZYaw(b.x(), b.y(), b.z() + 0.78, scn.start_yaw) * cameraMountInBase(cfg.sim.camera);
    DepthImage depth;
    cv::Mat1i labels;
    renderer.render(world, T, K, min_r, max_r, depth, &labels);
    noise.apply(depth, labels, scene.surfaces, min_r, max_r);
    ex.extract(depth, T, r);
    EXPECT_TRUE(r.reason.empty()) << name << ": " << r.reason;
    ++n.frames;
    for (const auto& reg : r.regions) {
      if (reg.polygon_px.size() < 3) continue;
      ++n.image;
      n.undone += reg.moves_undone;
      const bool simple = isSimplePolygon(reg.polygon_px.size(), [&](size_t k) {
        return Eigen::Vector2d(reg.polygon_px[k].x, reg.polygon_px[k].y);
      });
      n.image_crossing += !simple;
      EXPECT_TRUE(simple) << name << ": region of " << reg.area_px << " px (" << reg.status << ")";
    }
    for (const Polygon3& P : r.polygons) {
      ++n.world;
      const bool simple = isSimplePolygon(P.vertices.size(), [&](size_t k) { return Eigen::Vector2d(P.vertices[k].head<2>()); });
      n.world_crossing += !simple;
      EXPECT_TRUE(simple) << name << ": polygon of " << P.area << " m2";
    }
  }
  std::printf("%s: %d frames, %d region outlines (%d crossing), %d polygons (%d crossing), %d moves undone\n",
              name.c_str(), n.frames, n.image, n.image_crossing, n.world, n.world_crossing, n.undone);
  return n;
}

TEST(PerceptionOutlines, NoOutlineCrossesItselfOnAnyScenario) {
  Count total;
  for (const char* s : {"stairs_4", "stairs_10", "spiral", "nosing", "dark_treads", "up_and_down", "open_risers"}) {
    const Count c = checkScenario(s);
    EXPECT_GE(c.frames, 5) << s;
    EXPECT_GE(c.world, c.frames) << s << ": the frames show walkable surfaces";
    total.image += c.image, total.world += c.world, total.undone += c.undone;
    total.image_crossing += c.image_crossing, total.world_crossing += c.world_crossing;
  }
  EXPECT_EQ(total.image_crossing, 0);
  EXPECT_EQ(total.world_crossing, 0);
  EXPECT_GT(total.undone, 0);  // folding moves happen on these frames, and are undone
}

}  // namespace
}  // namespace polygmap::sim
