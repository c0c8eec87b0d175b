// Scenario files: the shipped ones load and build with a consistent ground truth; bad files
// give one-line errors naming the file and the key.

#include "sim/scenario.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <polyclipping/clipper.hpp>

#include "polygmap/core/error.hpp"
#include "scene_test_util.hpp"
#include "sim/mujoco_world.hpp"

namespace polygmap::sim {
namespace {

using test::isSimple;
using test::surfaceNamed;
using test::xyOf;

const std::string kDir = std::string(POLYGMAP_SOURCE_DIR) + "/scenarios";

std::string tempScenario(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / ("polygmap_scenario_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string p = (dir / name).string();
  std::ofstream(p) << text;
  return p;
}

std::string errorOf(const std::string& file) {
  try {
    loadScenario(file, kDir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

double overlapArea(const Polygon3& a, const Polygon3& b) {
  auto path = [](const Polygon3& p) {
    ClipperLib::Path out;
    for (const auto& v : p.vertices) out.emplace_back(std::llround(v.x() * 1e7), std::llround(v.y() * 1e7));
    return out;
  };
  ClipperLib::Clipper c;
  c.AddPath(path(a), ClipperLib::ptSubject, true);
  c.AddPath(path(b), ClipperLib::ptClip, true);
  ClipperLib::Paths sol;
  c.Execute(ClipperLib::ctIntersection, sol, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  double area = 0;
  for (const auto& s : sol) area += std::abs(ClipperLib::Area(s));
  return area * 1e-14;
}

TEST(Scenario, EveryShippedScenarioLoadsAndBuildsAConsistentGroundTruth) {
  const auto names = listScenarios(kDir);
  for (const char* required : {"stairs_4", "stairs_10", "spiral", "nosing", "dark_treads", "up_and_down"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  }
  std::mt19937 rng(3);
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    const Scenario sc = loadScenario(name, kDir);
    EXPECT_EQ(sc.name, name);
    EXPECT_FALSE(sc.description.empty());
    const Scene scene = buildScene(sc);
    ASSERT_GE(scene.surfaces.size(), 3u);
    ASSERT_GE(scene.route.size(), 3u);
    // Its MJCF loads in MuJoCo with one geom per solid.
    const MujocoWorld world = MujocoWorld::fromXml(toMjcf(scene));
    EXPECT_EQ(world.model()->ngeom, static_cast<int>(scene.boxes.size() + scene.prisms.size()));
    // The robot starts on the floor 0.6-1.0 m before the first riser, facing it.
    const Surface* floor = scene.findSurface(scene.route.front());
    ASSERT_NE(floor, nullptr);
    EXPECT_EQ(floor->name, "floor");
    EXPECT_TRUE(pointInPolygon(xyOf(floor->polygon), {sc.start_x, sc.start_y}));
    const double yaw = sc.stairs.yaw_deg * M_PI / 180.0;
    const double ahead = (sc.stairs.x - sc.start_x) * std::cos(yaw) + (sc.stairs.y - sc.start_y) * std::sin(yaw);
    EXPECT_GE(ahead, 0.6);
    EXPECT_LE(ahead, 1.0);
    EXPECT_NEAR(wrapAngle(sc.start_yaw - yaw), 0.0, 1e-9);
    // Route heights climb from the floor by one rise per step.
    EXPECT_NEAR(scene.findSurface(scene.route[1])->height - floor->height, sc.stairs.rise, 1e-12);
    // Every surface: simple, CCW, horizontal; no two overlap in xy.
    for (size_t i = 0; i < scene.surfaces.size(); ++i) {
      const Surface& s = scene.surfaces[i];
      EXPECT_TRUE(isSimple(xyOf(s.polygon))) << s.name;
      EXPECT_GT(signedAreaXY(s.polygon.vertices), 0.0) << s.name;
      EXPECT_TRUE(s.polygon.validate().empty()) << s.name << ": " << s.polygon.validate();
      for (size_t j = i + 1; j < scene.surfaces.size(); ++j) {
        EXPECT_LT(overlapArea(s.polygon, scene.surfaces[j].polygon), 1e-8) << s.name << " / " << scene.surfaces[j].name;
      }
    }
    // Open to the sky: a vertical ray onto random points of each surface hits that surface at
    // its height.
    for (const auto& s : scene.surfaces) {
      const auto xy = xyOf(s.polygon);
      Eigen::Vector2d lo = xy[0], hi = xy[0];
      for (const auto& q : xy) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
      std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y());
      int tested = 0;
      for (int n = 0; n < 2000 && tested < 20; ++n) {
        const Eigen::Vector2d q(ux(rng), uy(rng));
        if (!pointInPolygon(xy, q)) continue;
        ++tested;
        const auto hit = raycast(scene, {q.x(), q.y(), 20.0}, {0, 0, -1});
        ASSERT_TRUE(hit.has_value()) << s.name;
        EXPECT_EQ(hit->surface_id, s.id) << s.name << " at " << q.transpose();
        EXPECT_NEAR(20.0 - hit->distance, s.height, 1e-9) << s.name;
      }
      EXPECT_GT(tested, 0) << s.name;
    }
  }
}

TEST(Scenario, ShippedValuesMatchTheIssue) {
  const Scenario s4 = loadScenario("stairs_4", kDir);
  EXPECT_EQ(s4.stairs.steps, 4);
  EXPECT_DOUBLE_EQ(s4.stairs.rise, 0.13);
  EXPECT_DOUBLE_EQ(s4.stairs.run, 0.28);
  const Scenario s10 = loadScenario("stairs_10", kDir);
  EXPECT_EQ(s10.stairs.steps, 10);
  EXPECT_DOUBLE_EQ(s10.stairs.rise, 0.10);
  EXPECT_DOUBLE_EQ(s10.stairs.run, 0.30);
  const Scenario sp = loadScenario("spiral", kDir);
  EXPECT_GE(sp.stairs.steps, 12);
  EXPECT_NE(sp.stairs.spiral_angle_deg, 0.0);
  EXPECT_DOUBLE_EQ(loadScenario("nosing", kDir).stairs.nosing, 0.03);
  const Scene dark = buildScene(loadScenario("dark_treads", kDir));
  for (const auto& s : dark.surfaces) {
    EXPECT_EQ(s.material, s.name.rfind("tread_", 0) == 0 ? SurfaceMaterial::Dark : SurfaceMaterial::Matte) << s.name;
  }
  const Scene ud = buildScene(loadScenario("up_and_down", kDir));
  EXPECT_NE(surfaceNamed(ud, "landing"), nullptr);
  EXPECT_EQ(ud.findSurface(ud.route.back())->name, "floor_end");
}

TEST(Scenario, ConfigOverridesAndSeed) {
  const Scenario sc = loadScenario("dark_treads", kDir);
  Config base;
  base.sim.depth_noise.sigma_a = 0.002;
  base.sim.depth_noise.dark_dropout_prob = 0.1;
  const Config cfg = scenarioConfig(sc, base);
  EXPECT_DOUBLE_EQ(cfg.sim.depth_noise.dark_dropout_prob, 0.6);  // overridden
  EXPECT_DOUBLE_EQ(cfg.sim.depth_noise.sigma_a, 0.002);          // untouched
  EXPECT_EQ(cfg.sim.seed, 7);
  // A path works as well as a name; the scene may also be a user MJCF file next to it.
  const std::string xml = tempScenario("box.xml",
                                       "<mujoco><worldbody><geom name=\"f\" type=\"box\" size=\"3 3 0.1\" pos=\"0 0 -0.1\"/>"
                                       "<geom name=\"s\" type=\"box\" size=\"0.2 0.5 0.1\" pos=\"0.2 0 0.1\"/></worldbody></mujoco>");
  const std::string file = tempScenario("user.yaml", "scene: {mjcf: box.xml}\nstart: {x: -0.8, yaw_deg: 0}\nseed: 3\n"
                                                     "config:\n  sim:\n    seed: 9\n    depth_noise: {enabled: false}\n");
  const Scenario user = loadScenario(file, kDir);
  EXPECT_EQ(user.name, "user");
  EXPECT_EQ(user.mjcf_path, xml);
  EXPECT_EQ(user.seed, 3);  // the top-level seed wins over config.sim.seed
  EXPECT_FALSE(scenarioConfig(user, Config()).sim.depth_noise.enabled);
  const Scene scene = buildScene(user);
  EXPECT_EQ(scene.surfaces.size(), 2u);
  EXPECT_NEAR(scene.findSurface(scene.route.back())->height, 0.2, 1e-9);
}

TEST(Scenario, BadFilesGiveOneLineErrorsNamingFileAndKey) {
  struct Case {
    const char* text;
    const char* expect;  // substring after "<file>: "
  };
  const Case cases[] = {
      {"scene: {steps: 4}\nbogus: 1\n", "bogus: unknown key"},
      {"scene: {steps: 4, rise: abc}\n", "scene.rise: expected a number, got 'abc'"},
      {"scene: {steps: 4, rise: 5}\n", "scene.rise: "},
      {"scene: {steps: 4.5}\n", "scene.steps: expected an integer"},
      {"scene: {stepz: 4}\n", "scene.stepz: unknown key"},
      {"scene: {nosing: 0.3}\n", "scene: nosing: must be in [0, run)"},
      {"scene: {tread_materials: [matte, shiny]}\n", "scene.tread_materials[1]: expected matte, dark or glossy"},
      {"scene: {tread_material: velvet}\n", "scene.tread_material"},
      {"scene: {steps: 4}\nstart: {x: -0.8, z: 1}\n", "start.z: unknown key"},
      {"scene: {steps: 4}\nseed: -3\n", "seed: -3 out of range"},
      {"scene: {steps: 4}\nconfig: {sim: {depth_noise: {sigma_a: -1}}}\n", "config: sim.depth_noise.sigma_a"},
      {"scene: {steps: 4}\nconfig: {sim: {nope: 1}}\n", "config: sim.nope: unknown key"},
      {"start: {x: 0}\n", "scene: missing"},
      {"scene: [1, 2\n", "invalid YAML"},
      {"scene: {mjcf: a.xml, steps: 3}\n", "scene.steps: unknown key next to scene.mjcf"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string file = tempScenario("bad_" + std::to_string(i++) + ".yaml", c.text);
    const std::string msg = errorOf(file);
    EXPECT_EQ(msg.rfind(file + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << "got: " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  // An unknown name lists what exists.
  const std::string msg = errorOf("no_such_scenario");
  EXPECT_NE(msg.find("no_such_scenario: no such scenario"), std::string::npos) << msg;
  EXPECT_NE(msg.find("stairs_4"), std::string::npos) << msg;
  // A user MJCF scene that MuJoCo refuses: the error names the MJCF file.
  const std::string xml = tempScenario("broken.xml", "<mujoco><worldbody><geom type=\"box\"</mujoco>");
  const Scenario sc = loadScenario(tempScenario("broken_ref.yaml", "scene: {mjcf: broken.xml}\n"), kDir);
  try {
    buildScene(sc);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(xml + ": ", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace polygmap::sim
