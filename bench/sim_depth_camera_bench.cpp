// Frames per second of the simulated depth camera (MuJoCo offscreen on EGL surfaceless Mesa):
// render + read back + linearise, with the label image, and with the sensor model on top.
//
//   ./build/sim_depth_camera_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// The scene is a 4-step staircase like the `stairs_4` scenario (0.13 m rise, 0.28 m run, 1 m
// wide) on a floor, with two mocap feet, seen from a torso-mounted camera 1.2 m up, pitched down
// 50 deg. Wall-clock time (Mesa's llvmpipe rasterises on worker threads).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "sim/depth_noise.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/mujoco_world.hpp"

namespace {

using namespace polygmap;
using namespace polygmap::sim;

std::string stairsXml() {
  std::string xml =
      "<mujoco model=\"bench_stairs\"><statistic extent=\"1\" center=\"0 0 0\"/>"
      "<visual><global offwidth=\"640\" offheight=\"480\"/></visual><worldbody>\n"
      "<geom name=\"surface_1_floor\" type=\"box\" pos=\"1 0 -0.05\" size=\"3 3 0.05\"/>\n";
  for (int i = 0; i < 4; ++i) {
    const double h = 0.13 * (i + 1), x = 0.5 + 0.28 * i + 0.14;
    char buf[256];
    std::snprintf(buf, sizeof(buf), "<geom name=\"surface_%d_tread\" type=\"box\" pos=\"%.4f 0 %.4f\" size=\"0.14 0.5 %.4f\"/>\n",
                  i + 2, x, 0.5 * h, 0.5 * h);
    xml += buf;
  }
  xml +=
      "<body name=\"left_foot\" mocap=\"true\" pos=\"0.05 0.09 0.03\"><geom type=\"box\" size=\"0.13 0.048 0.03\"/></body>\n"
      "<body name=\"right_foot\" mocap=\"true\" pos=\"-0.05 -0.09 0.03\"><geom type=\"box\" size=\"0.13 0.048 0.03\"/></body>\n"
      "</worldbody></mujoco>";
  return xml;
}

struct Setup {
  MujocoWorld world = MujocoWorld::fromXml(stairsXml());
  DepthRenderer renderer;
  std::vector<Surface> surfaces;  // floor and treads; treads 2 and 4 (ids 3, 5) dark, tread 3 (id 4) glossy (dropouts)
  Setup() {
    for (int id = 1; id <= 5; ++id) {
      Surface sf;
      sf.id = id;
      sf.material = (id == 3 || id == 5) ? SurfaceMaterial::Dark : id == 4 ? SurfaceMaterial::Glossy : SurfaceMaterial::Matte;
      surfaces.push_back(sf);
    }
  }
};

Setup& setup() {
  static Setup s;
  return s;
}

/// Camera 1.2 m above the floor at x = 0.1, looking along +x pitched down 50 deg.
Pose cameraPose() {
  const double pitch = 50.0 * M_PI / 180.0;
  const Eigen::Vector3d z(std::cos(pitch), 0.0, -std::sin(pitch));  // optical axis
  const Eigen::Vector3d x(0.0, -1.0, 0.0);                           // image right = world -y
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return Pose(R, Eigen::Vector3d(0.1, 0.0, 1.2));
}

CameraIntrinsics intrinsics(int width) { return CameraIntrinsics().scaled(width / 640.0); }

void BM_DepthOnly(benchmark::State& state) {
  Setup& s = setup();
  const CameraIntrinsics K = intrinsics(static_cast<int>(state.range(0)));
  DepthImage depth;
  for (auto _ : state) {
    s.renderer.render(s.world, cameraPose(), K, 0.25f, 4.0f, depth, nullptr);
    benchmark::DoNotOptimize(depth.depth.data);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_DepthAndLabels(benchmark::State& state) {
  Setup& s = setup();
  const CameraIntrinsics K = intrinsics(static_cast<int>(state.range(0)));
  DepthImage depth;
  cv::Mat1i labels;
  for (auto _ : state) {
    s.renderer.render(s.world, cameraPose(), K, 0.25f, 4.0f, depth, &labels);
    benchmark::DoNotOptimize(labels.data);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

/// What `sim record` does per frame: jitter, render with labels, then the full sensor model.
void BM_DepthLabelsNoise(benchmark::State& state) {
  Setup& s = setup();
  const CameraIntrinsics K = intrinsics(static_cast<int>(state.range(0)));
  DepthNoiseModel noise(DepthNoiseParams(), 1);
  DepthImage depth;
  cv::Mat1i labels;
  for (auto _ : state) {
    s.renderer.render(s.world, cameraPose() * noise.jitter(), K, 0.25f, 4.0f, depth, &labels);
    noise.apply(depth, labels, s.surfaces, 0.25f, 4.0f);
    benchmark::DoNotOptimize(depth.depth.data);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

/// The sensor model alone (no rendering), on a rendered frame.
void BM_NoiseOnly(benchmark::State& state) {
  Setup& s = setup();
  const CameraIntrinsics K = intrinsics(static_cast<int>(state.range(0)));
  DepthNoiseModel noise(DepthNoiseParams(), 1);
  DepthImage exact, depth;
  cv::Mat1i labels;
  s.renderer.render(s.world, cameraPose(), K, 0.25f, 4.0f, exact, &labels);
  for (auto _ : state) {
    exact.depth.copyTo(depth.depth);
    noise.apply(depth, labels, s.surfaces, 0.25f, 4.0f);
    benchmark::DoNotOptimize(depth.depth.data);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_DepthOnly)->Arg(640)->Arg(320)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DepthAndLabels)->Arg(640)->Arg(320)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DepthLabelsNoise)->Arg(640)->Arg(320)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NoiseOnly)->Arg(640)->Arg(320)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
