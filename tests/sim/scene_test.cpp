// Ray casting, MJCF export (loaded by MuJoCo) and user-MJCF import of scenes.

#include "sim/scene.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "polygmap/core/error.hpp"
#include "scene_test_util.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/stair_scene.hpp"

namespace polygmap::sim {
namespace {

using test::boundsXY;
using test::surfaceNamed;
using test::xyOf;

StairSpec paperStairs() {
  StairSpec s;
  s.steps = 4;
  s.rise = 0.13;
  s.run = 0.28;
  s.width = 1.0;
  return s;
}

std::string tempFile(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / ("polygmap_scene_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string p = (dir / name).string();
  std::ofstream(p) << text;
  return p;
}

TEST(Raycast, VerticalRayOntoTreadKHitsAtKTimesRise) {
  const Scene sc = buildStairScene(paperStairs());
  for (int k = 1; k <= 4; ++k) {
    const double x = 0.28 * (k - 0.5);
    const auto hit = raycast(sc, {x, 0.1, 3.0}, {0.0, 0.0, -2.0});  // direction need not be unit
    ASSERT_TRUE(hit.has_value());
    EXPECT_NEAR(3.0 - hit->distance, 0.13 * k, 1e-12);
    EXPECT_EQ(sc.findSurface(hit->surface_id)->name, "tread_" + std::to_string(k));
    EXPECT_NEAR(hit->normal.z(), 1.0, 1e-12);
  }
  // On the floor in front.
  const auto floor = raycast(sc, {-1.0, 0.0, 2.0}, {0.0, 0.0, -1.0});
  ASSERT_TRUE(floor.has_value());
  EXPECT_NEAR(floor->distance, 2.0, 1e-12);
  EXPECT_EQ(floor->surface_id, 1);
}

TEST(Raycast, RayIntoARiserHasNoSurface) {
  const Scene sc = buildStairScene(paperStairs());
  // Horizontal ray at the height of the third riser, towards it.
  const auto hit = raycast(sc, {-1.0, 0.2, 0.3}, {1.0, 0.0, 0.0});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 1.0 + 0.56, 1e-12);  // third riser at x = 2 * run
  EXPECT_EQ(hit->surface_id, 0);
  EXPECT_NEAR(hit->normal.x(), -1.0, 1e-12);
  // An oblique ray from a camera-like pose: hit point from the analytic plane intersection.
  const Eigen::Vector3d o(-0.8, 0.0, 1.2), d(1.0, 0.05, -1.0);
  const auto h2 = raycast(sc, o, d);
  ASSERT_TRUE(h2.has_value());
  const Eigen::Vector3d p = o + h2->distance * d.normalized();
  // Along this ray z = 1.2 - (x + 0.8): it passes over the first riser (z = 0.4 at x = 0) and
  // meets tread 1's top (z = 0.13) at x = 0.27, just before tread 2's riser at x = 0.28.
  EXPECT_NEAR(p.z(), 0.13, 1e-12);
  EXPECT_NEAR(p.x(), 0.27, 1e-12);
  EXPECT_EQ(sc.findSurface(h2->surface_id)->name, "tread_1");
}

TEST(Raycast, TreadTopUnderTheNextNosingIsNotWalkableSurface) {
  StairSpec spec = paperStairs();
  spec.nosing = 0.05;
  spec.tread_thickness = 0.04;
  const Scene sc = buildStairScene(spec);
  // Aim at (run - nosing / 2, 0, rise): on tread 1's top but under tread 2's nosing slab, coming
  // in nearly horizontally between the two.
  const Eigen::Vector3d target(0.28 - 0.025, 0.0, 0.13), d(1.0, 0.0, -0.1);
  const Eigen::Vector3d o = target - 0.2 * d;
  const auto hit = raycast(sc, o, d);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 0.2 * d.norm(), 1e-12);
  EXPECT_NEAR(hit->normal.z(), 1.0, 1e-12);
  EXPECT_EQ(hit->surface_id, 0);
  // A bit further forward the same tread is open to the sky.
  const auto open = raycast(sc, {0.2, 0.0, 1.0}, {0.0, 0.0, -1.0});
  ASSERT_TRUE(open.has_value());
  EXPECT_EQ(sc.findSurface(open->surface_id)->name, "tread_1");
}

TEST(Raycast, PrismWedgesAndColumn) {
  StairSpec spec;
  spec.steps = 12;
  spec.rise = 0.16;
  spec.spiral_angle_deg = 25.0;
  spec.inner_radius = 0.2;
  spec.width = 0.8;
  const Scene sc = buildStairScene(spec);
  const Eigen::Vector2d c(0.0, 0.6);
  const double a = 25.0 * M_PI / 180.0;
  for (int k : {1, 5, 12}) {
    const double am = -M_PI / 2 + (k - 0.5) * a;
    const Eigen::Vector2d q = c + 0.6 * Eigen::Vector2d(std::cos(am), std::sin(am));
    const auto hit = raycast(sc, {q.x(), q.y(), 5.0}, {0.0, 0.0, -1.0});
    ASSERT_TRUE(hit.has_value());
    EXPECT_NEAR(5.0 - hit->distance, 0.16 * k, 1e-12);
    EXPECT_EQ(sc.findSurface(hit->surface_id)->name, "tread_" + std::to_string(k));
  }
  // The column's top (at the top tread's height) is not walkable.
  const auto top = raycast(sc, {0.0, 0.6, 5.0}, {0.0, 0.0, -1.0});
  ASSERT_TRUE(top.has_value());
  EXPECT_NEAR(5.0 - top->distance, 12 * 0.16, 1e-12);
  EXPECT_EQ(top->surface_id, 0);
  // Side of the first wedge: a horizontal ray at z = 0.1 along +x at y = 0 meets the first riser
  // (the radial segment x = 0) head on.
  const auto side = raycast(sc, {-1.0, 0.0, 0.1}, {1.0, 0.0, 0.0});
  ASSERT_TRUE(side.has_value());
  EXPECT_NEAR(side->distance, 1.0, 1e-12);
  EXPECT_NEAR(side->normal.x(), -1.0, 1e-12);
  EXPECT_EQ(side->surface_id, 0);
}

TEST(Raycast, TiltedBoxAndDegenerateInput) {
  Scene sc;
  SceneBox b;
  b.name = "ramp";
  b.half_size = {0.5, 0.5, 0.1};
  const double tilt = 20.0 * M_PI / 180.0;
  b.pose = Pose(Eigen::Matrix3d(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY())), Eigen::Vector3d::Zero());
  b.surface_id = 1;
  sc.boxes.push_back(b);
  computeSurfaces(sc);
  ASSERT_EQ(sc.surfaces.size(), 1u);
  // The top face plane passes through R * (0, 0, 0.1): at x = 0 its height is 0.1 / cos(tilt).
  const auto hit = raycast(sc, {0.0, 0.0, 2.0}, {0.0, 0.0, -1.0});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(2.0 - hit->distance, 0.1 / std::cos(tilt), 1e-12);
  EXPECT_EQ(hit->surface_id, 1);
  EXPECT_NEAR(hit->normal.dot(sc.surfaces[0].polygon.normal), 1.0, 1e-12);
  EXPECT_NEAR(sc.surfaces[0].polygon.heightAt(0.0, 0.0), 0.1 / std::cos(tilt), 1e-9);
  EXPECT_NEAR(sc.surfaces[0].polygon.area, 1.0, 1e-8);
  // Tilted beyond 25 deg the face is not walkable: computeSurfaces drops it.
  sc.boxes[0].pose = Pose(Eigen::Matrix3d(Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d::UnitY())), Eigen::Vector3d::Zero());
  computeSurfaces(sc);
  EXPECT_TRUE(sc.surfaces.empty());
  EXPECT_EQ(sc.boxes[0].surface_id, 0);
  // Bad input: no hit, no crash.
  EXPECT_FALSE(raycast(sc, {0, 0, 2}, {0, 0, 0}).has_value());
  EXPECT_FALSE(raycast(sc, {0, 0, std::nan("")}, {0, 0, -1}).has_value());
  EXPECT_FALSE(raycast(sc, {0, 0, 0}, {0, 0, -1}).has_value());  // inside the box
  EXPECT_FALSE(raycast(sc, {0, 0, 2}, {0, 0, -1}, 1.5).has_value());  // beyond max_distance
}

TEST(Mjcf, LoadsInMujocoWithTheScenesGeoms) {
  StairSpec spec = paperStairs();
  spec.nosing = 0.03;
  spec.tread_materials = {SurfaceMaterial::Dark, SurfaceMaterial::Glossy};
  const Scene sc = buildStairScene(spec);
  MjcfOptions opt;
  opt.offwidth = 320;
  opt.offheight = 240;
  opt.robot_bodies = "    <body name=\"robot_base\" mocap=\"true\" pos=\"-0.8 0 0.8\"><geom name=\"robot_torso\" type=\"sphere\" size=\"0.1\"/></body>";
  const std::string xml = toMjcf(sc, opt);
  MujocoWorld world = MujocoWorld::fromXml(xml);
  const mjModel* m = world.model();
  const mjData* d = world.data();
  EXPECT_EQ(m->vis.global.offwidth, 320);
  EXPECT_EQ(m->vis.global.offheight, 240);
  EXPECT_NEAR(m->vis.map.znear * m->stat.extent, 0.05, 1e-6);
  EXPECT_NEAR(m->vis.map.zfar * m->stat.extent, 15.0, 1e-5);
  EXPECT_EQ(m->nmocap, 1);
  ASSERT_EQ(m->ngeom, static_cast<int>(sc.boxes.size()) + 1);
  EXPECT_EQ(m->nmat, 3);
  for (size_t i = 0; i < sc.boxes.size(); ++i) {
    const auto& b = sc.boxes[i];
    const int g = static_cast<int>(i);
    ASSERT_EQ(m->geom_type[g], mjGEOM_BOX);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(d->geom_xpos[3 * g + a], b.pose.translation[a], 1e-9) << b.name;
      EXPECT_NEAR(m->geom_size[3 * g + a], b.half_size[a], 1e-9) << b.name;
    }
    const std::string name = mj_id2name(m, mjOBJ_GEOM, g);
    if (b.surface_id > 0) {
      EXPECT_EQ(name.rfind("surface_" + std::to_string(b.surface_id) + "_", 0), 0u) << name;
    } else {
      EXPECT_NE(name.rfind("surface_", 0), 0u) << name;
    }
    const std::string mat = mj_id2name(m, mjOBJ_MATERIAL, m->geom_matid[g]);
    EXPECT_EQ(mat, std::string("material_") + toString(b.material));
  }
  // Dark is near-black, glossy is specular.
  const int dark = mj_name2id(m, mjOBJ_MATERIAL, "material_dark"), glossy = mj_name2id(m, mjOBJ_MATERIAL, "material_glossy");
  EXPECT_LT(m->mat_rgba[4 * dark], 0.05f);
  EXPECT_GT(m->mat_specular[glossy], 0.9f);
}

TEST(Mjcf, PrismsBecomeMeshesAtTheirPlace) {
  StairSpec spec;
  spec.steps = 12;
  spec.rise = 0.15;
  spec.spiral_angle_deg = 24.0;
  spec.inner_radius = 0.25;
  spec.width = 0.9;
  spec.nosing = 0.02;
  const Scene sc = buildStairScene(spec);
  MujocoWorld world = MujocoWorld::fromXml(toMjcf(sc));
  const mjModel* m = world.model();
  const mjData* d = world.data();
  ASSERT_EQ(m->ngeom, static_cast<int>(sc.boxes.size() + sc.prisms.size()));
  ASSERT_EQ(m->nmesh, static_cast<int>(sc.prisms.size()));
  for (size_t i = 0; i < sc.prisms.size(); ++i) {
    const auto& p = sc.prisms[i];
    const int g = static_cast<int>(sc.boxes.size() + i);
    ASSERT_EQ(m->geom_type[g], mjGEOM_MESH);
    const int mesh = m->geom_dataid[g];
    EXPECT_EQ(m->mesh_vertnum[mesh], static_cast<int>(2 * p.footprint.size())) << p.name;
    // MuJoCo re-centres the mesh on its inertial frame: transform its vertices back to the world.
    Eigen::Matrix3d R;
    const mjtNum* x = d->geom_xmat + 9 * g;
    R << x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8];
    const Eigen::Vector3d t(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
    double zmin = 1e9, zmax = -1e9;
    for (int v = 0; v < m->mesh_vertnum[mesh]; ++v) {
      const float* f = m->mesh_vert + 3 * (m->mesh_vertadr[mesh] + v);
      const Eigen::Vector3d w = R * Eigen::Vector3d(f[0], f[1], f[2]) + t;
      zmin = std::min(zmin, w.z());
      zmax = std::max(zmax, w.z());
      double best = 1e9;  // distance to the nearest footprint vertex
      for (const auto& q : p.footprint) best = std::min(best, (w.head<2>() - q).norm());
      EXPECT_LT(best, 1e-5) << p.name;
    }
    EXPECT_NEAR(zmin, p.z_bottom, 1e-5) << p.name;
    EXPECT_NEAR(zmax, p.z_top, 1e-5) << p.name;
  }
}

TEST(Mjcf, DegenerateSolidsAreRefused) {
  Scene sc = buildStairScene(paperStairs());
  sc.boxes[0].half_size.x() = std::nan("");
  EXPECT_THROW(toMjcf(sc), InputError);
  EXPECT_THROW(computeSurfaces(sc), InputError);
  Scene pr;
  pr.prisms.push_back({"flat", {{0, 0}, {1, 0}, {0, 1}}, 0.2, 0.2, SurfaceMaterial::Matte, 1});
  EXPECT_THROW(toMjcf(pr), InputError);
  MjcfOptions o;
  o.znear = 0.0;
  EXPECT_THROW(toMjcf(buildStairScene(paperStairs()), o), InputError);
}

TEST(MjcfImport, HandWrittenBoxSceneGivesItsUpwardFaces) {
  const std::string xml = R"(<mujoco model="user">
  <compiler angle="radian"/>
  <asset><material name="dark_rubber" rgba="0.05 0.05 0.05 1"/></asset>
  <worldbody>
    <geom name="ground" type="box" pos="0 0 -0.05" size="2 2 0.05"/>
    <geom name="step1" type="box" pos="1 0 0.1" size="0.25 0.5 0.1" material="dark_rubber"/>
    <body name="upper" pos="1.5 0 0">
      <geom name="step2" type="box" pos="0 0 0.2" size="0.25 0.5 0.2"/>
    </body>
    <geom name="ball" type="sphere" pos="-1 -1 0.3" size="0.1"/>
    <geom name="sideways" type="box" pos="-1 1 0.15" euler="1.5707963267948966 0 0" size="0.2 0.15 0.3"/>
  </worldbody>
</mujoco>)";
  const Scene sc = sceneFromMjcfFile(tempFile("user_scene.xml", xml));
  ASSERT_EQ(sc.boxes.size(), 4u);  // the sphere is ignored
  ASSERT_EQ(sc.surfaces.size(), 4u);
  const Surface* s1 = surfaceNamed(sc, "step1");
  const Surface* s2 = surfaceNamed(sc, "step2");
  const Surface* side = surfaceNamed(sc, "sideways");
  const Surface* ground = surfaceNamed(sc, "ground");
  ASSERT_TRUE(s1 && s2 && side && ground);
  EXPECT_NEAR(s1->height, 0.2, 1e-9);
  EXPECT_NEAR(s2->height, 0.4, 1e-9);  // world pose from the body's offset
  EXPECT_EQ(s1->material, SurfaceMaterial::Dark);
  const auto b2 = boundsXY(s2->polygon);
  EXPECT_NEAR(b2.lo.x(), 1.25, 1e-9);
  EXPECT_NEAR(b2.hi.x(), 1.75, 1e-9);
  EXPECT_NEAR(s1->polygon.area, 0.5, 1e-8);
  // Rotated 90 deg about x, the box's local y axis points up: its top is 0.15 + 0.15 high and
  // 0.4 x 0.6 wide.
  EXPECT_NEAR(side->height, 0.3, 1e-9);
  EXPECT_NEAR(side->polygon.area, 0.4 * 0.6, 1e-8);
  // The ground with the steps and the sideways box cut out (holes, bridged into one polygon).
  EXPECT_NEAR(ground->height, 0.0, 1e-9);
  EXPECT_NEAR(ground->polygon.area, 16.0 - 1.0 - 0.24, 1e-7);
  EXPECT_NEAR(signedAreaXY(ground->polygon.vertices), ground->polygon.area, 1e-7);
  EXPECT_TRUE(pointInPolygon(xyOf(ground->polygon), {0.0, 0.0}));
  EXPECT_FALSE(pointInPolygon(xyOf(ground->polygon), {1.0, 0.0}));
  EXPECT_FALSE(pointInPolygon(xyOf(ground->polygon), {-1.0, 1.0}));
  // Route by height.
  ASSERT_EQ(sc.route.size(), 4u);
  EXPECT_EQ(sc.route.front(), ground->id);
  EXPECT_EQ(sc.route.back(), s2->id);
  // Raycast agrees with the imported ground truth.
  const auto hit = raycast(sc, {1.5, 0.2, 2.0}, {0, 0, -1});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 1.6, 1e-9);
  EXPECT_EQ(hit->surface_id, s2->id);
}

TEST(MjcfImport, PlanesBecomeFloorSurfaces) {
  const std::string xml = R"(<mujoco>
  <worldbody>
    <geom name="glossy_floor" type="plane" pos="0 0 0.1" size="3 2 0.1"/>
    <geom name="step" type="box" pos="0 0 0.2" size="0.5 0.5 0.1"/>
  </worldbody>
</mujoco>)";
  const Scene sc = sceneFromMjcfFile(tempFile("plane_scene.xml", xml));
  const Surface* floor = surfaceNamed(sc, "glossy_floor");
  ASSERT_NE(floor, nullptr);
  EXPECT_NEAR(floor->height, 0.1, 1e-12);
  EXPECT_EQ(floor->material, SurfaceMaterial::Glossy);
  EXPECT_NEAR(floor->polygon.area, 6.0 * 4.0 - 1.0, 1e-7);
  const auto hit = raycast(sc, {2.0, 1.0, 1.0}, {0, 0, -1});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 0.9, 1e-12);
  EXPECT_EQ(hit->surface_id, floor->id);
}

TEST(MjcfImport, MalformedOrMissingFileIsOneLineErrorNamingTheFile) {
  const std::string bad = tempFile("broken.xml", "<mujoco>\n  <worldbody>\n    <geom type=\"box\" size=\"1 1\"\n</mujoco>\n");
  try {
    sceneFromMjcfFile(bad);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(bad + ": ", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  const std::string wrong = tempFile("wrong.xml", "<mujoco><worldbody><geom type=\"box\" size=\"a b c\"/></worldbody></mujoco>");
  EXPECT_THROW(sceneFromMjcfFile(wrong), InputError);
  try {
    sceneFromMjcfFile("/nonexistent/scene.xml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/scene.xml: ", 0), 0u) << e.what();
  }
}

TEST(FloorScene, OneWalkableSurfaceAtZeroOfTheGivenSize) {
  const Scene sc = floorScene(3.0, 1.5);
  ASSERT_EQ(sc.surfaces.size(), 1u);
  EXPECT_EQ(sc.route, std::vector<int>{1});
  EXPECT_NEAR(sc.surfaces[0].polygon.area, 4.0 * 3.0 * 1.5, 1e-9);
  EXPECT_NEAR(sc.surfaces[0].polygon.heightAt(2.5, -1.0), 0.0, 1e-12);
  const auto hit = raycast(sc, {1.0, 0.5, 1.0}, {0.0, 0.0, -1.0});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 1.0, 1e-12);
  EXPECT_FALSE(raycast(sc, {3.5, 0.0, 1.0}, {0.0, 0.0, -1.0}).has_value());  // beyond its end
}

}  // namespace
}  // namespace polygmap::sim
