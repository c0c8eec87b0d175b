// Scene generation and the analytic ray caster (the reference the rendered depth is checked
// against): time to build a scenario's scene with its ground truth, and to ray-cast a full
// 640x480 depth image from the robot's start pose.

#include <benchmark/benchmark.h>

#include "polygmap/core/camera.hpp"
#include "sim/scenario.hpp"
#include "sim/scene.hpp"

namespace {

using namespace polygmap;

const std::string kDir = std::string(POLYGMAP_SOURCE_DIR) + "/scenarios";

void BM_BuildScene(benchmark::State& state, const char* name) {
  const sim::Scenario sc = sim::loadScenario(name, kDir);
  for (auto _ : state) benchmark::DoNotOptimize(sim::buildScene(sc));
}
BENCHMARK_CAPTURE(BM_BuildScene, stairs_4, "stairs_4")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BuildScene, spiral, "spiral")->Unit(benchmark::kMillisecond);

void BM_RaycastImage(benchmark::State& state, const char* name) {
  const sim::Scenario sc = sim::loadScenario(name, kDir);
  const sim::Scene scene = sim::buildScene(sc);
  CameraIntrinsics K;  // 640x480, fx = fy = 460
  // A torso camera 1.2 m above the floor at the start, 50 deg below the horizon.
  const Pose T_world_base = Pose::fromXYZYaw(sc.start_x, sc.start_y, 1.2, sc.start_yaw);
  const Eigen::Matrix3d R_base_opt = (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
  const Eigen::Matrix3d R_pitch = Eigen::AngleAxisd(50.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Pose T_world_cam = T_world_base * Pose(R_pitch * R_base_opt, Eigen::Vector3d::Zero());
  size_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (int v = 0; v < K.height; ++v) {
      for (int u = 0; u < K.width; ++u) {
        const auto h = sim::raycast(scene, T_world_cam.translation, T_world_cam.rotation * K.ray(u, v), 10.0);
        hits += h.has_value();
      }
    }
    benchmark::DoNotOptimize(hits);
  }
  state.counters["hit_fraction"] = static_cast<double>(hits) / (K.width * K.height);
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(K.width * K.height), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_CAPTURE(BM_RaycastImage, stairs_4, "stairs_4")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RaycastImage, spiral, "spiral")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
