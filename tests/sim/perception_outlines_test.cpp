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

#include "polygmap/core/simple_polygon.hpp"
#include "polygmap/perception/plane_extractor.hpp"
#include "scenario_camera.hpp"

namespace polygmap::sim {
namespace {

using test::ScenarioCamera;

struct Count {
  int frames = 0, image = 0, image_crossing = 0, world = 0, world_crossing = 0, undone = 0;
};

Count checkScenario(const std::string& name) {
  ScenarioCamera cam(name);
  perception::PlaneExtractor ex(cam.cfg.perception, cam.K);
  Count n;
  perception::PerceptionResult r;
  for (const Eigen::Vector3d& b : cam.routeStops()) {
    const Pose T = cam.cameraAt(b);
    ex.extract(cam.frame(T), T, r);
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
