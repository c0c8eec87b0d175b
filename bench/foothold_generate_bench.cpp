// Foothold generation at g_res = 1 cm, g_range = 0.8 m (161 x 161 cells), robot at the foot of
// a 10-step stair (0.30 m run, 0.10 m rise, 1 m wide) on a floor.
#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

#include "polygmap/foothold/foothold_generator.hpp"

using namespace polygmap;
using namespace polygmap::foothold;

namespace {

Polygon3 rect(double x0, double y0, double x1, double y1, double z) {
  Polygon3 p;
  p.vertices = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
  p.offset = z;
  return p;
}

void BM_FootholdGenerate(benchmark::State& state) {
  cv::setNumThreads(0);  // one thread, as the other benches: OpenCV's parallel loops run sequentially
  FootholdParams params;
  params.yaw_tolerance_deg = static_cast<double>(state.range(0));
  const FootholdGenerator gen(params, FootGeometry{});
  std::vector<Polygon3> map{rect(-5, -5, 0.3, 5, 0.0)};
  for (int k = 0; k < 10; ++k) map.push_back(rect(0.3 + 0.3 * k, -0.5, 0.6 + 0.3 * k, 0.5, 0.1 * (k + 1)));
  const Pose base = Pose::fromXYZYaw(0.05, 0.02, 0.8, 0.05);
  size_t found = 0;
  for (auto _ : state) {
    auto res = gen.generate(map, base, 0.0);
    found += res.found();
    benchmark::DoNotOptimize(res);
  }
  state.counters["found"] = static_cast<double>(found) / static_cast<double>(state.iterations());
}

}  // namespace

// Argument: foot yaw tolerance, deg (0 = the default, one rectangular erosion per layer).
BENCHMARK(BM_FootholdGenerate)->Arg(0)->Arg(5)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
