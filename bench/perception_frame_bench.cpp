// The whole perception stage on one 640x480 frame (pre-processing to world polygons), one
// thread, with the per-stage breakdown (medians over the run) printed as counters.
// Frame: an analytic box staircase (10 steps, as the `stairs_10` scene) seen from the robot's
// camera, with the sensor noise model; replaced by a simulated frame when the simulator lands.
#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

#include "../tests/perception/synthetic_stairs.hpp"
#include "polygmap/perception/plane_extractor.hpp"

using namespace polygmap;
using namespace polygmap::perception;

namespace {
const DepthImage& frame10() {
  static const DepthImage img = [] {
    testing::BoxStairs s;
    s.steps = 10;
    return testing::renderStairs(s, CameraIntrinsics{}, testing::lookingDown({0.0, 0.0, 1.2}, 50.0),
                                 testing::NoiseModel{}, 1);
  }();
  return img;
}

// The same frame with 60% of the pixels dropped at random (the dark_treads scenario's
// dropouts, here over the whole image: the dropout fill's worst case).
const DepthImage& frame10Dropouts() {
  static const DepthImage img = [] {
    DepthImage d = frame10();
    d.depth = d.depth.clone();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    for (int v = 0; v < d.depth.rows; ++v)
      for (int u = 0; u < d.depth.cols; ++u)
        if (U(rng) < 0.6) d.depth(v, u) = 0.0f;
    return d;
  }();
  return img;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

void runFrame(benchmark::State& st, double scale, const char* conductance, bool fill = true,
              const DepthImage& (*frame)() = frame10) {
  PerceptionParams p;
  p.processing_scale = scale;
  p.diffusion.conductance = conductance;
  p.fill.enabled = fill;
  PlaneExtractor ex(p, CameraIntrinsics{});
  const Pose T = testing::lookingDown({0.0, 0.0, 1.2}, 50.0);
  PerceptionResult r;
  ex.extract(frame(), T, r);  // warm up the buffers
  std::vector<double> tv, td, tn, tc, tp, tw;
  for (auto _ : st) {
    ex.extract(frame(), T, r);
    benchmark::DoNotOptimize(r.polygons.data());
    tv.push_back(r.timings.validity), td.push_back(r.timings.diffusion), tn.push_back(r.timings.normals);
    tc.push_back(r.timings.contours), tp.push_back(r.timings.planes), tw.push_back(r.timings.world);
  }
  st.counters["polygons"] = static_cast<double>(r.polygons.size());
  st.counters["validity_ms"] = median(tv);
  st.counters["diffusion_ms"] = median(td);
  st.counters["normals_ms"] = median(tn);
  st.counters["contours_ms"] = median(tc);
  st.counters["planes_ms"] = median(tp);
  st.counters["world_ms"] = median(tw);
}
}  // namespace

static void BM_Frame_Scale050_Exp(benchmark::State& st) { runFrame(st, 0.5, "exp"); }
static void BM_Frame_Scale050_Rational(benchmark::State& st) { runFrame(st, 0.5, "rational"); }
static void BM_Frame_Scale100_Exp(benchmark::State& st) { runFrame(st, 1.0, "exp"); }
// The dropout fill's cost: off on the plain frame, on with 60% dropouts.
static void BM_Frame_Scale050_Exp_NoFill(benchmark::State& st) { runFrame(st, 0.5, "exp", false); }
static void BM_Frame_Scale050_Exp_Dropouts60(benchmark::State& st) { runFrame(st, 0.5, "exp", true, frame10Dropouts); }
BENCHMARK(BM_Frame_Scale050_Exp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Frame_Scale050_Exp_NoFill)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Frame_Scale050_Exp_Dropouts60)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Frame_Scale050_Rational)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Frame_Scale100_Exp)->Unit(benchmark::kMillisecond);
int main(int argc, char** argv) {
  cv::setNumThreads(0);  // one thread: OpenCV's own parallel loops run sequentially
  // Stage counters in thread CPU time: the machine is shared, wall time includes preemption.
  PlaneExtractor::useThreadCpuClock(true);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
