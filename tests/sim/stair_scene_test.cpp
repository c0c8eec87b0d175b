// The stair generator's ground truth against the analytic geometry of the spec.

#include "sim/stair_scene.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "polygmap/core/error.hpp"
#include "scene_test_util.hpp"

namespace polygmap::sim {
namespace {

using test::boundsXY;
using test::isSimple;
using test::surfaceNamed;
using test::xyOf;

constexpr double kTol = 2e-9;  // the clipper's nanometre grid

StairSpec paperStairs() {
  StairSpec s;
  s.steps = 4;
  s.rise = 0.13;
  s.run = 0.28;
  s.width = 1.0;
  return s;
}

void expectTread(const Scene& sc, const std::string& name, double height, double x0, double x1, double y0, double y1) {
  const Surface* s = surfaceNamed(sc, name);
  ASSERT_NE(s, nullptr) << name;
  EXPECT_NEAR(s->height, height, 1e-12) << name;
  for (const auto& v : s->polygon.vertices) EXPECT_NEAR(v.z(), height, 1e-12) << name;
  const auto b = boundsXY(s->polygon);
  EXPECT_NEAR(b.lo.x(), x0, kTol) << name;
  EXPECT_NEAR(b.hi.x(), x1, kTol) << name;
  EXPECT_NEAR(b.lo.y(), y0, kTol) << name;
  EXPECT_NEAR(b.hi.y(), y1, kTol) << name;
  EXPECT_NEAR(s->polygon.area, (x1 - x0) * (y1 - y0), 1e-8) << name;  // a full rectangle
  EXPECT_GT(signedAreaXY(s->polygon.vertices), 0.0) << name << " is not CCW";
  EXPECT_TRUE(isSimple(xyOf(s->polygon))) << name;
  EXPECT_EQ(s->polygon.id, s->id);
}

TEST(StairScene, ClosedRisersTreadsAtSpecifiedHeightsAndExtents) {
  const Scene sc = buildStairScene(paperStairs());
  ASSERT_EQ(sc.surfaces.size(), 6u);  // floor, 4 treads, floor_end
  for (int k = 1; k <= 4; ++k) expectTread(sc, "tread_" + std::to_string(k), 0.13 * k, 0.28 * (k - 1), 0.28 * k, -0.5, 0.5);
  // One solid box per step plus the two floor boxes; no prisms.
  EXPECT_EQ(sc.boxes.size(), 6u);
  EXPECT_TRUE(sc.prisms.empty());
  // The route: floor, treads 1..4 (ids 1..5).
  EXPECT_EQ(sc.route, (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(sc.findSurface(sc.route[1])->name, "tread_1");
  // The floor in front: [-2.5, 0.56] x [-3, 3] with the stair footprint [0, 0.56] x [-0.5, 0.5] cut out.
  const Surface* floor = surfaceNamed(sc, "floor");
  ASSERT_NE(floor, nullptr);
  EXPECT_EQ(floor->id, 1);
  EXPECT_DOUBLE_EQ(floor->height, 0.0);
  EXPECT_NEAR(floor->polygon.area, 3.06 * 6.0 - 0.56 * 1.0, 1e-8);
  EXPECT_TRUE(isSimple(xyOf(floor->polygon)));
  EXPECT_TRUE(pointInPolygon(xyOf(floor->polygon), {-0.8, 0.0}));
  EXPECT_FALSE(pointInPolygon(xyOf(floor->polygon), {0.3, 0.0}));
  const Surface* end = surfaceNamed(sc, "floor_end");
  ASSERT_NE(end, nullptr);
  EXPECT_NEAR(end->polygon.area, (1.12 + 2.5 - 0.56) * 6.0 - 0.56 * 1.0, 1e-8);
}

TEST(StairScene, NosingHidesTheBackOfTheTreadBelow) {
  StairSpec spec = paperStairs();
  spec.steps = 5;
  spec.rise = 0.15;
  spec.nosing = 0.03;
  spec.tread_thickness = 0.04;
  const Scene sc = buildStairScene(spec);
  for (int k = 1; k <= 5; ++k) {
    const double x0 = 0.28 * (k - 1) - 0.03;
    const double x1 = k < 5 ? 0.28 * k - 0.03 : 0.28 * k;  // the top tread keeps its back edge
    expectTread(sc, "tread_" + std::to_string(k), 0.15 * k, x0, x1, -0.5, 0.5);
  }
  // Each step is a column under a protruding 0.04 m slab.
  int columns = 0, slabs = 0;
  for (const auto& b : sc.boxes) {
    if (b.name.find("_column") != std::string::npos) {
      ++columns;
      EXPECT_EQ(b.surface_id, 0);
    } else if (b.name.rfind("tread_", 0) == 0) {
      ++slabs;
      EXPECT_NEAR(2 * b.half_size.z(), 0.04, 1e-12);
      EXPECT_NEAR(2 * b.half_size.x(), 0.28 + 0.03, 1e-12);
    }
  }
  EXPECT_EQ(columns, 5);
  EXPECT_EQ(slabs, 5);
  // The floor's cut-out starts under the first nosing.
  EXPECT_FALSE(pointInPolygon(xyOf(surfaceNamed(sc, "floor")->polygon), {-0.015, 0.0}));
  EXPECT_TRUE(pointInPolygon(xyOf(surfaceNamed(sc, "floor")->polygon), {-0.045, 0.0}));
}

TEST(StairScene, OpenRisersAreThinSlabsOnly) {
  StairSpec spec = paperStairs();
  spec.open_risers = true;
  spec.nosing = 0.02;
  spec.tread_thickness = 0.03;
  const Scene sc = buildStairScene(spec);
  int slabs = 0;
  for (const auto& b : sc.boxes) {
    if (b.surface_id > 0 && b.name.rfind("tread_", 0) == 0) {
      ++slabs;
      EXPECT_NEAR(2 * b.half_size.z(), 0.03, 1e-12) << b.name;
    }
  }
  EXPECT_EQ(slabs, 4);
  EXPECT_EQ(sc.boxes.size(), 6u);  // nothing but the slabs and the floor
  for (int k = 1; k <= 4; ++k) {
    expectTread(sc, "tread_" + std::to_string(k), 0.13 * k, 0.28 * (k - 1) - 0.02, k < 4 ? 0.28 * k - 0.02 : 1.12, -0.5, 0.5);
  }
  // A horizontal ray at half the first riser's height passes under every slab.
  EXPECT_FALSE(raycast(sc, {-1.0, 0.0, 0.065}, {1.0, 0.0, 0.0}).has_value());
}

TEST(StairScene, LandingAndDescendingFlightWithNosing) {
  StairSpec spec = paperStairs();
  spec.landing_depth = 1.0;
  spec.down_steps = 4;
  spec.down_rise = 0.13;
  spec.down_run = 0.28;
  spec.nosing = 0.03;
  const Scene sc = buildStairScene(spec);
  // Up: treads 1..3, then the landing (step 4) at 0.52 from x = 0.84 to 1.84; its slab also
  // overhangs the first descending tread.
  for (int k = 1; k <= 3; ++k) expectTread(sc, "tread_" + std::to_string(k), 0.13 * k, 0.28 * (k - 1) - 0.03, 0.28 * k - 0.03, -0.5, 0.5);
  expectTread(sc, "landing", 0.52, 0.84 - 0.03, 1.84 + 0.03, -0.5, 0.5);
  // Down: down_j at 0.52 - 0.13 j, its front under the upper slab's nosing, its own nosing over
  // the next lower step; the 4th riser lands on the floor.
  for (int j = 1; j <= 3; ++j) {
    expectTread(sc, "down_" + std::to_string(j), 0.52 - 0.13 * j, 1.84 + 0.28 * (j - 1) + 0.03, 1.84 + 0.28 * j + 0.03, -0.5, 0.5);
  }
  EXPECT_EQ(surfaceNamed(sc, "down_4"), nullptr);
  std::vector<std::string> route;
  for (int id : sc.route) route.push_back(sc.findSurface(id)->name);
  EXPECT_EQ(route, (std::vector<std::string>{"floor", "tread_1", "tread_2", "tread_3", "landing", "down_1", "down_2", "down_3",
                                             "floor_end"}));
  // floor_end starts where the last descending slab's nosing ends.
  const auto end = xyOf(surfaceNamed(sc, "floor_end")->polygon);
  EXPECT_TRUE(pointInPolygon(end, {1.84 + 0.84 + 0.03 + 0.01, 0.0}));
  EXPECT_FALSE(pointInPolygon(end, {1.84 + 0.84 + 0.03 - 0.01, 0.0}));
}

TEST(StairScene, DescentEndingAboveTheFloorKeepsItsLastTread) {
  StairSpec spec = paperStairs();
  spec.landing_depth = 0.6;
  spec.down_steps = 2;
  spec.down_rise = 0.1;
  spec.down_run = 0.3;
  const Scene sc = buildStairScene(spec);
  expectTread(sc, "down_2", 0.52 - 0.2, 0.84 + 0.6 + 0.3, 0.84 + 0.6 + 0.6, -0.5, 0.5);
  EXPECT_EQ(sc.findSurface(sc.route.back())->name, "down_2");
}

TEST(StairScene, SpiralWedgesAtSpecifiedHeightsAndAngles) {
  StairSpec spec;
  spec.steps = 12;
  spec.rise = 0.16;
  spec.spiral_angle_deg = 25.0;
  spec.inner_radius = 0.2;
  spec.width = 0.8;
  spec.arc_segment_deg = 5.0;
  const Scene sc = buildStairScene(spec);
  EXPECT_EQ(sc.prisms.size(), 13u);  // 12 solid wedges and the central column
  const Eigen::Vector2d c(0.0, 0.6);
  const double a = 25.0 * M_PI / 180.0;
  // The wedge polygon: 5 outer segments of 5 deg, inner chord.
  const double area = 5 * 0.5 * 1.0 * std::sin(a / 5) - 0.5 * 0.04 * std::sin(a);
  for (int k = 1; k <= 12; ++k) {
    const Surface* s = surfaceNamed(sc, "tread_" + std::to_string(k));
    ASSERT_NE(s, nullptr) << k;
    EXPECT_NEAR(s->height, 0.16 * k, 1e-12);
    EXPECT_NEAR(s->polygon.area, area, 1e-8) << k;
    EXPECT_TRUE(isSimple(xyOf(s->polygon))) << k;
    EXPECT_GT(signedAreaXY(s->polygon.vertices), 0.0);
    const double a0 = -M_PI / 2 + (k - 1) * a, a1 = a0 + a;
    for (const auto& v : s->polygon.vertices) {
      const Eigen::Vector2d d = v.head<2>() - c;
      EXPECT_LE(d.norm(), 1.0 + 1e-8);
      EXPECT_GE(d.norm(), 0.2 * std::cos(a / 2) - 1e-8);
      double ang = std::atan2(d.y(), d.x());
      while (ang < a0 - 1e-6) ang += 2 * M_PI;
      EXPECT_LE(ang, a1 + 1e-6) << k;
    }
    // The mid point of the walking line lies on it.
    const double am = 0.5 * (a0 + a1);
    EXPECT_TRUE(pointInPolygon(xyOf(s->polygon), c + 0.6 * Eigen::Vector2d(std::cos(am), std::sin(am))));
  }
  // The first riser is the segment x = 0, y in [-0.4, 0.4]: tread 1 starts there.
  const auto b1 = boundsXY(surfaceNamed(sc, "tread_1")->polygon);
  EXPECT_NEAR(b1.lo.x(), 0.0, kTol);
  EXPECT_NEAR(b1.lo.y(), -0.4, kTol);
  for (const char* f : {"floor", "floor_end"}) EXPECT_TRUE(isSimple(xyOf(surfaceNamed(sc, f)->polygon))) << f;
}

TEST(StairScene, SpiralTurningRightWithNosingAndOpenRisers) {
  StairSpec spec;
  spec.steps = 12;
  spec.rise = 0.15;
  spec.spiral_angle_deg = -24.0;
  spec.inner_radius = 0.25;
  spec.width = 0.9;
  spec.nosing = 0.03;
  spec.open_risers = true;
  const Scene sc = buildStairScene(spec);
  // 12 tread slabs, 12 nosing slabs (sharing their tread's surface id) and the column.
  ASSERT_EQ(sc.prisms.size(), 25u);
  for (const auto& p : sc.prisms) {
    if (p.name.find("_nosing") == std::string::npos) continue;
    const std::string tread = p.name.substr(0, p.name.find("_nosing"));
    EXPECT_EQ(p.surface_id, surfaceNamed(sc, tread)->id) << p.name;
    EXPECT_NEAR(p.z_top - p.z_bottom, spec.tread_thickness, 1e-12);
  }
  // Turning right, the axis is on the right (y < 0), and tread 12 (the top) is a whole wedge.
  for (int k = 1; k <= 12; ++k) {
    const Surface* s = surfaceNamed(sc, "tread_" + std::to_string(k));
    ASSERT_NE(s, nullptr);
    EXPECT_NEAR(s->height, 0.15 * k, 1e-12);
    EXPECT_TRUE(isSimple(xyOf(s->polygon))) << k;
    for (const auto& v : s->polygon.vertices) EXPECT_LE((v.head<2>() - Eigen::Vector2d(0, -0.7)).norm(), 1.15 + 1e-8);
  }
  // The nosing (0.03 m at the walking line) of tread k+1 hides part of tread k.
  EXPECT_LT(surfaceNamed(sc, "tread_3")->polygon.area, surfaceNamed(sc, "tread_12")->polygon.area - 1e-4);
}

TEST(StairScene, PlacedAndRotatedInTheWorld) {
  StairSpec spec = paperStairs();
  spec.x = 1.0;
  spec.y = 2.0;
  spec.z = 0.5;
  spec.yaw_deg = 90.0;
  const Scene sc = buildStairScene(spec);
  // Climbing along +y: tread 2 spans y in [2.28, 2.56], x in [0.5, 1.5], at z = 0.5 + 0.26.
  const Surface* t2 = surfaceNamed(sc, "tread_2");
  ASSERT_NE(t2, nullptr);
  EXPECT_NEAR(t2->height, 0.76, 1e-12);
  const auto b = boundsXY(t2->polygon);
  EXPECT_NEAR(b.lo.x(), 0.5, kTol);
  EXPECT_NEAR(b.hi.x(), 1.5, kTol);
  EXPECT_NEAR(b.lo.y(), 2.28, kTol);
  EXPECT_NEAR(b.hi.y(), 2.56, kTol);
  EXPECT_NEAR(surfaceNamed(sc, "floor")->height, 0.5, 1e-12);
}

TEST(StairScene, WithoutFloorTheStepsStartAtIdOne) {
  StairSpec spec = paperStairs();
  spec.floor = false;
  const Scene sc = buildStairScene(spec);
  ASSERT_EQ(sc.surfaces.size(), 4u);
  EXPECT_EQ(sc.route, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(sc.findSurface(1)->name, "tread_1");
  expectTread(sc, "tread_4", 0.52, 0.84, 1.12, -0.5, 0.5);
}

TEST(StairScene, PerTreadMaterials) {
  StairSpec spec = paperStairs();
  spec.tread_materials = {SurfaceMaterial::Dark, SurfaceMaterial::Glossy};
  spec.tread_material = SurfaceMaterial::Matte;
  const Scene sc = buildStairScene(spec);
  EXPECT_EQ(surfaceNamed(sc, "tread_1")->material, SurfaceMaterial::Dark);
  EXPECT_EQ(surfaceNamed(sc, "tread_2")->material, SurfaceMaterial::Glossy);
  EXPECT_EQ(surfaceNamed(sc, "tread_3")->material, SurfaceMaterial::Matte);
  for (const auto& b : sc.boxes) {
    if (b.name == "tread_1") {
      EXPECT_EQ(b.material, SurfaceMaterial::Dark);
    }
  }
}

TEST(StairScene, InvalidSpecsAreRefusedWithTheReason) {
  auto reason = [](StairSpec s) {
    try {
      buildStairScene(s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  StairSpec s = paperStairs();
  s.nosing = 0.3;
  EXPECT_EQ(reason(s), "stairs: nosing: must be in [0, run)");
  s = paperStairs();
  s.rise = std::nan("");
  EXPECT_EQ(reason(s), "stairs: every dimension must be finite");
  s = paperStairs();
  s.down_steps = 5;  // 5 x 0.13 below a 0.52 m landing
  EXPECT_NE(reason(s).find("below the floor"), std::string::npos);
  s = paperStairs();
  s.steps = 15;
  s.spiral_angle_deg = 25.0;  // 375 deg: overlapping turns
  EXPECT_NE(reason(s).find("< 360"), std::string::npos);
  s = paperStairs();
  s.steps = 0;
  EXPECT_EQ(reason(s), "stairs: steps: must be in [1, 200]");
}

}  // namespace
}  // namespace polygmap::sim
