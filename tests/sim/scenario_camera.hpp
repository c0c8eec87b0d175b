#pragma once
// Shared by the perception tests and benches on simulated frames: a built-in scenario seen by the
// simulated depth camera (MuJoCo-rendered frames with the scenario's sensor noise), and the
// camera stops of a walk along its route.

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/config.hpp"
#include "sim/depth_noise.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/scenario.hpp"
#include "sim/scene.hpp"

namespace polygmap::sim::test {

/// The scenario `name` (scenarios/<name>.yaml), its configuration (the defaults with the
/// scenario's overrides), its scene and the camera that renders it.
struct ScenarioCamera {
  Scenario scn;
  Config cfg;
  Scene scene;
  CameraIntrinsics K;
  MujocoWorld world;
  DepthRenderer renderer;
  DepthNoiseModel noise;

  explicit ScenarioCamera(const std::string& name)
      : scn(loadScenario(name, POLYGMAP_SOURCE_DIR "/scenarios")),
        cfg(configOf(scn)),
        scene(buildScene(scn)),
        K(cfg.sim.camera.intrinsics),
        world(MujocoWorld::fromXml(toMjcf(scene, mjcfOptions(K)))),
        noise(cfg.sim.depth_noise, static_cast<std::uint64_t>(scn.seed)) {
    renderer.setSurfaces(scene.surfaces);
  }

  /// A noisy metric depth frame from the camera at T_world_cam (world frame).
  DepthImage frame(const Pose& T_world_cam) {
    const auto min_r = static_cast<float>(cfg.sim.camera.min_range), max_r = static_cast<float>(cfg.sim.camera.max_range);
    DepthImage depth;
    cv::Mat1i labels;
    renderer.render(world, T_world_cam, K, min_r, max_r, depth, &labels);
    noise.apply(depth, labels, scene.surfaces, min_r, max_r);
    return depth;
  }

  /// The base's footprint points of a walk along the route (world, z the surface under it):
  /// the start, then halfway to each route surface's centroid and the centroid (the frames of a
  /// walk up, and down, the flight).
  std::vector<Eigen::Vector3d> routeStops() const {
    std::vector<Eigen::Vector3d> stops{{scn.start_x, scn.start_y, 0.0}};
    for (size_t i = 1; i < scene.route.size(); ++i) {  // route[0] is the floor the robot starts on
      const Surface* s = scene.findSurface(scene.route[i]);
      if (!s || s->polygon.vertices.empty()) continue;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto& v : s->polygon.vertices) c += v;
      c /= static_cast<double>(s->polygon.vertices.size());
      const Eigen::Vector3d prev = stops.back();
      stops.push_back({0.5 * (prev.x() + c.x()), 0.5 * (prev.y() + c.y()), std::min(prev.z(), s->height)});
      stops.push_back({c.x(), c.y(), s->height});
    }
    return stops;
  }

  /// The camera pose with the base standing at `stop` (routeStops), facing the start's heading.
  Pose cameraAt(const Eigen::Vector3d& stop) const {
    return Pose::fromXYZYaw(stop.x(), stop.y(), stop.z() + 0.78, scn.start_yaw) * cameraMountInBase(cfg.sim.camera);
  }

 private:
  static Config configOf(const Scenario& s) {
    Config c;
    if (s.config) applyConfigYaml(c, s.config, s.path);
    return c;
  }
  static MjcfOptions mjcfOptions(const CameraIntrinsics& K) {
    MjcfOptions o;
    o.offwidth = K.width;
    o.offheight = K.height;
    return o;
  }
};

}  // namespace polygmap::sim::test
