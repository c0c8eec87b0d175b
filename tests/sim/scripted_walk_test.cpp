#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "polygmap/core/error.hpp"
#include "polygmap/core/polygon.hpp"
#include "sim/scenario.hpp"
#include "sim/scripted_walk.hpp"
#include "sim/stair_scene.hpp"

using namespace polygmap;
using namespace polygmap::sim;

namespace {

/// A scenario's scene and start pose: the shipped scenario file when it exists, else an
/// equivalent StairSpec built here.
struct TestWorld {
  Scene scene;
  Pose start;
  WalkParams walk;
};

TestWorld world(const std::string& name) {
  TestWorld w;
  const std::string dir = std::string(POLYGMAP_SOURCE_DIR) + "/scenarios";
  if (std::filesystem::exists(dir + "/" + name + ".yaml")) {
    const Scenario sc = loadScenario(name, dir);
    w.scene = buildScene(sc);
    w.start = Pose::fromXYZYaw(sc.start_x, sc.start_y, 0.0, sc.start_yaw);
    w.walk = scenarioConfig(sc, Config()).sim.walk;
    // The shipped spiral's start (-0.8, 0) lies inside the column of its top tread (a 308 deg
    // spiral comes round over the floor in front of the first riser; see
    // ScenarioStartsOnTheFloor): start the walk tests beside it instead.
    if (name == "spiral" && w.start.translation.y() == 0.0) w.start = Pose::fromXYZYaw(-0.8, -0.45, 0.0, 0.0);
    return w;
  }
  StairSpec s;
  if (name == "stairs_10") {
    s.steps = 10;
    s.rise = 0.10;
    s.run = 0.30;
  } else if (name == "nosing") {
    s.nosing = 0.03;
  } else if (name == "spiral") {
    s.steps = 12;
    s.rise = 0.15;
    s.spiral_angle_deg = 22.5;
    s.inner_radius = 0.15;
  } else if (name == "up_and_down") {
    s.landing_depth = 1.0;
    s.down_steps = 4;
  }
  w.scene = buildStairScene(s);
  w.start = Pose::fromXYZYaw(-0.8, 0.0, 0.0, 0.0);
  return w;
}

std::vector<Eigen::Vector2d> xy(const Polygon3& p) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& v : p.vertices) out.emplace_back(v.x(), v.y());
  return out;
}

/// True when p is strictly inside one of the scene's solids (1e-7 m tolerance).
bool insideSolid(const Scene& scene, const Eigen::Vector3d& p, std::string& which) {
  constexpr double eps = 1e-7;
  for (const auto& b : scene.boxes) {
    const Eigen::Vector3d l = b.pose.inverse() * p;
    if ((l.cwiseAbs() - b.half_size).maxCoeff() < -eps) {
      which = b.name;
      return true;
    }
  }
  for (const auto& pr : scene.prisms) {
    if (p.z() <= pr.z_bottom + eps || p.z() >= pr.z_top - eps) continue;
    bool in = true;
    for (size_t i = 0; i < pr.footprint.size() && in; ++i) {
      const Eigen::Vector2d a = pr.footprint[i], e = pr.footprint[(i + 1) % pr.footprint.size()] - a;
      const Eigen::Vector2d d = p.head<2>() - a;
      in = e.x() * d.y() - e.y() * d.x() > eps * e.norm();
    }
    if (in) {
      which = pr.name;
      return true;
    }
  }
  return false;
}

/// The sole's corners and edge midpoints in the world.
std::vector<Eigen::Vector3d> solePoints(const Pose& T_world_sole, const FootGeometry& f) {
  const auto c = f.corners();
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : c) out.push_back(T_world_sole * p);
  out.push_back(T_world_sole * (0.5 * (c[0] + c[1])));
  out.push_back(T_world_sole * (0.5 * (c[2] + c[3])));
  out.push_back(T_world_sole * (0.5 * (c[0] + c[2])));
  out.push_back(T_world_sole * (0.5 * (c[1] + c[3])));
  return out;
}

struct Case {
  std::string scenario;
  std::string gait;
};

class WalkOnScenario : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(WalkOnScenario, EveryFootstepLiesFullyOnItsTread) {
  TestWorld w = world(GetParam().scenario);
  w.walk.gait = GetParam().gait;
  const HumanoidDimensions dims;
  const ScriptedWalk walk(w.scene, w.start, w.walk, dims);
  ASSERT_FALSE(walk.footsteps().empty());
  std::map<int, int> steps_on;
  for (const auto& f : walk.footsteps()) {
    const Surface* s = w.scene.findSurface(f.tread_id);
    ASSERT_NE(s, nullptr) << f.tread_id;
    EXPECT_NEAR(f.position.z(), s->height, 1e-12);
    const Pose T = Pose::fromXYZYaw(f.position.x(), f.position.y(), f.position.z(), f.yaw);
    const auto poly = xy(s->polygon);
    for (const auto& p : solePoints(T, dims.foot))
      EXPECT_TRUE(pointInPolygon(poly, p.head<2>())) << s->name << " corner (" << p.x() << ", " << p.y() << ")";
    ++steps_on[f.tread_id];
  }
  // Every surface of the route is stepped on: twice per tread for DS, once or more for SS.
  for (size_t i = 1; i < w.scene.route.size(); ++i) {
    const int id = w.scene.route[i];
    EXPECT_GE(steps_on[id], GetParam().gait == "DS" ? 2 : 1) << w.scene.findSurface(id)->name;
  }
  // The walk ends with both feet on the route's last surface.
  const RobotState end = walk.at(walk.duration());
  const Surface* last = w.scene.findSurface(w.scene.route.back());
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(end.T_world_sole[i].translation.z(), last->height, 1e-12);
}

TEST_P(WalkOnScenario, SolesNeverPenetrateAndSwingsClearTheEdges) {
  TestWorld w = world(GetParam().scenario);
  w.walk.gait = GetParam().gait;
  const HumanoidDimensions dims;
  const ScriptedWalk walk(w.scene, w.start, w.walk, dims);
  for (double t = 0.0; t <= walk.duration(); t += 0.005) {
    const RobotState st = walk.at(t);
    EXPECT_TRUE(st.in_contact[0] || st.in_contact[1]) << t;
    for (int i = 0; i < 2; ++i)
      for (const auto& p : solePoints(st.T_world_sole[i], dims.foot)) {
        std::string solid;
        ASSERT_FALSE(insideSolid(w.scene, p, solid)) << "t=" << t << " side " << i << " inside " << solid;
      }
  }
  // Apex at least swing_clearance above the higher of start and end.
  Eigen::Vector3d prev[2] = {walk.initialStance().position[0], walk.initialStance().position[1]};
  for (const auto& f : walk.footsteps()) {
    const int i = static_cast<int>(f.side);
    double top = -1e9;
    for (double t = f.t_liftoff; t <= f.t_touchdown; t += 0.002) top = std::max(top, walk.at(t).T_world_sole[i].translation.z());
    EXPECT_GE(top, std::max(prev[i].z(), f.position.z()) + w.walk.swing_clearance - 1e-6);
    EXPECT_FALSE(walk.at(0.5 * (f.t_liftoff + f.t_touchdown)).in_contact[i]);
    EXPECT_TRUE(walk.at(0.5 * (f.t_liftoff + f.t_touchdown)).in_contact[1 - i]);
    prev[i] = f.position;
  }
}

TEST_P(WalkOnScenario, FlatStepsAreShortEnough) {
  TestWorld w = world(GetParam().scenario);
  w.walk.gait = GetParam().gait;
  const ScriptedWalk walk(w.scene, w.start, w.walk);
  Eigen::Vector3d prev[2] = {walk.initialStance().position[0], walk.initialStance().position[1]};
  for (const auto& f : walk.footsteps()) {
    const int i = static_cast<int>(f.side);
    const Surface* s = w.scene.findSurface(f.tread_id);
    if (s->name.rfind("floor", 0) == 0 && std::abs(prev[i].z() - f.position.z()) < 1e-12) {
      EXPECT_LE((f.position - prev[i]).norm(), w.walk.max_flat_step + 1e-9);
    }
    prev[i] = f.position;
  }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, WalkOnScenario,
                         ::testing::Values(Case{"stairs_4", "DS"}, Case{"stairs_4", "SS"}, Case{"stairs_10", "DS"},
                                           Case{"stairs_10", "SS"}, Case{"spiral", "DS"}, Case{"spiral", "SS"},
                                           Case{"nosing", "DS"}, Case{"nosing", "SS"}, Case{"up_and_down", "DS"},
                                           Case{"up_and_down", "SS"}),
                         [](const auto& info) { return info.param.scenario + "_" + info.param.gait; });

TEST(ScriptedWalk, ScenarioStartsOnTheFloor) {
  // Both feet of the scenario's start pose must stand on the route's first surface.
  const std::string dir = std::string(POLYGMAP_SOURCE_DIR) + "/scenarios";
  const HumanoidDimensions dims;
  for (const std::string& name : listScenarios(dir)) {
    const Scenario sc = loadScenario(name, dir);
    if (!sc.mjcf_path.empty()) continue;
    const Scene scene = buildScene(sc);
    const ScriptedWalk walk(scene, Pose::fromXYZYaw(sc.start_x, sc.start_y, 0.0, sc.start_yaw), WalkParams(), dims);
    const auto poly = xy(scene.findSurface(scene.route.front())->polygon);
    for (int i = 0; i < 2; ++i) {
      const Pose T(Eigen::Quaterniond(Eigen::AngleAxisd(walk.initialStance().yaw[i], Eigen::Vector3d::UnitZ())),
                   walk.initialStance().position[i]);
      for (const auto& p : solePoints(T, dims.foot)) {
        std::string solid;
        EXPECT_TRUE(pointInPolygon(poly, p.head<2>()) && !insideSolid(scene, p + 1e-6 * Eigen::Vector3d::UnitZ(), solid))
            << name << ": start foot point (" << p.x() << ", " << p.y() << ") is not on the floor " << solid;
      }
    }
  }
}

TEST(ScriptedWalk, TurnsAndWalksFromAnOffsetStart) {
  // Start 2 m before the stairs, 0.6 m to the side, facing 46 deg away: the approach turns in
  // steps of <= 0.4 rad and still lands every foot fully on its tread.
  const TestWorld w = world("stairs_10");
  const HumanoidDimensions dims;
  const ScriptedWalk walk(w.scene, Pose::fromXYZYaw(-2.0, 0.6, 0.0, 0.8), w.walk, dims);
  double prev_yaw[2] = {0.8, 0.8};
  for (const auto& f : walk.footsteps()) {
    const Surface* s = w.scene.findSurface(f.tread_id);
    ASSERT_NE(s, nullptr);
    const Pose T = Pose::fromXYZYaw(f.position.x(), f.position.y(), f.position.z(), f.yaw);
    for (const auto& p : solePoints(T, dims.foot)) EXPECT_TRUE(pointInPolygon(xy(s->polygon), p.head<2>())) << s->name;
    const int i = static_cast<int>(f.side);
    EXPECT_LE(std::abs(wrapAngle(f.yaw - prev_yaw[i])), 0.4 + 1e-9);
    prev_yaw[i] = f.yaw;
  }
  EXPECT_NEAR(walk.footsteps().back().yaw, 0.0, 1e-9);
}

TEST(ScriptedWalk, JointAnglesReproduceTheSolePosesAndBaseHeight) {
  const TestWorld w = world("stairs_4");
  const ScriptedWalk walk(w.scene, w.start, w.walk);
  const HumanoidKinematics& k = walk.kinematics();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, walk.duration());
  for (int n = 0; n < 500; ++n) {
    const RobotState st = walk.at(u(rng));
    for (Side s : {Side::Left, Side::Right}) {
      const int i = static_cast<int>(s);
      const Pose want = st.T_world_base.inverse() * st.T_world_sole[i];
      const Pose got = k.soleInBase(s, st.q.segment<6>(6 * i));
      EXPECT_LT((want.translation - got.translation).norm(), 1e-9);
      EXPECT_LT((want.R() - got.R()).norm(), 1e-9);
    }
  }
  // At mid double support the base is base_height above the soles' mean height.
  for (const auto& f : walk.footsteps()) {
    const RobotState st = walk.at(f.t_touchdown + 0.5 * w.walk.double_support);
    const double mean = 0.5 * (st.T_world_sole[0].translation.z() + st.T_world_sole[1].translation.z());
    EXPECT_NEAR(st.T_world_base.translation.z() - mean, w.walk.base_height, 1e-9);
  }
}

TEST(ScriptedWalk, DerivativesMatchCentralDifferences) {
  const TestWorld w = world("spiral");
  const ScriptedWalk walk(w.scene, w.start, w.walk);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.01, walk.duration() - 0.01);
  const double h = 1e-4;
  double ev = 0, ea = 0, ew = 0, ewb = 0, eal = 0, edq = 0, evs = 0, amax = 0;
  for (int n = 0; n < 400; ++n) {
    const double t = u(rng);
    const RobotState m = walk.at(t - h), c = walk.at(t), p = walk.at(t + h);
    ev = std::max(ev, ((p.T_world_base.translation - m.T_world_base.translation) / (2 * h) - c.v_world).norm());
    ea = std::max(ea, ((p.T_world_base.translation - 2 * c.T_world_base.translation + m.T_world_base.translation) / (h * h) - c.a_world).norm());
    amax = std::max(amax, c.a_world.norm());
    const Eigen::Vector3d w_fd = so3Log(p.T_world_base.R() * m.T_world_base.R().transpose()) / (2 * h);
    ew = std::max(ew, (w_fd - c.omega_world).norm());
    const Eigen::Vector3d wb_fd = so3Log(m.T_world_base.R().transpose() * p.T_world_base.R()) / (2 * h);
    ewb = std::max(ewb, (wb_fd - c.omega_body).norm());
    eal = std::max(eal, ((p.omega_world - m.omega_world) / (2 * h) - c.alpha_world).norm());
    edq = std::max(edq, ((p.q - m.q) / (2 * h) - c.dq).cwiseAbs().maxCoeff());
    for (int i = 0; i < 2; ++i)
      evs = std::max(evs, ((p.T_world_sole[i].translation - m.T_world_sole[i].translation) / (2 * h) - c.v_sole_world[i]).norm());
  }
  EXPECT_LT(ev, 1e-6);
  EXPECT_LT(ea, 1e-3);
  EXPECT_GT(amax, 0.05);  // the base really accelerates
  EXPECT_LT(ew, 1e-6);
  EXPECT_LT(ewb, 1e-6);
  EXPECT_LT(eal, 1e-5);
  EXPECT_LT(edq, 1e-4);
  EXPECT_LT(evs, 1e-5);
}

TEST(ScriptedWalk, TimingFollowsTheParams) {
  const TestWorld w = world("stairs_4");
  const ScriptedWalk walk(w.scene, w.start, w.walk);
  double t = 1.0;
  for (const auto& f : walk.footsteps()) {
    EXPECT_NEAR(f.t_liftoff, t + w.walk.double_support, 1e-9);
    EXPECT_NEAR(f.t_touchdown - f.t_liftoff, w.walk.step_duration, 1e-9);
    t = f.t_touchdown;
  }
  EXPECT_NEAR(walk.duration(), t + w.walk.double_support + 1.0, 1e-9);
  // At rest at the start and the end.
  for (double s : {0.0, 0.5, walk.duration() - 0.2, walk.duration() + 3.0}) {
    const RobotState st = walk.at(s);
    EXPECT_LT(st.v_world.norm(), 1e-12);
    EXPECT_LT(st.dq.norm(), 1e-9);
    EXPECT_TRUE(st.in_contact[0] && st.in_contact[1]);
  }
}

TEST(ScriptedWalk, BadInputThrowsInputError) {
  const TestWorld w = world("stairs_4");
  WalkParams p = w.walk;
  EXPECT_THROW(ScriptedWalk(w.scene.surfaces, {}, w.start, p), InputError);
  EXPECT_THROW(ScriptedWalk(w.scene.surfaces, {1, 999}, w.start, p), InputError);
  p.base_height = 0.99;  // longer than the legs
  EXPECT_THROW(ScriptedWalk(w.scene, w.start, p), InputError);
  p = w.walk;
  p.gait = "hop";
  EXPECT_THROW(ScriptedWalk(w.scene, w.start, p), InputError);
  std::vector<Surface> broken = w.scene.surfaces;
  broken[2].polygon.vertices[1].x() = std::nan("");
  EXPECT_THROW(ScriptedWalk(broken, w.scene.route, w.start, w.walk), InputError);
  Pose bad = w.start;
  bad.translation.x() = std::nan("");
  EXPECT_THROW(ScriptedWalk(w.scene, bad, w.walk), InputError);
}
