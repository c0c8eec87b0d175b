// Anisotropic diffusion alone: full resolution (640x480, 60 iterations) and the processing scale
// 0.5 (320x240, 15 iterations), both conductances.
#include <random>

#include <benchmark/benchmark.h>

#include "polygmap/perception/depth_filter.hpp"

using namespace polygmap::perception;

static void BM_Diffusion(benchmark::State& st) {
  const int W = static_cast<int>(st.range(0)), H = W * 3 / 4, iters = static_cast<int>(st.range(1));
  const bool exp = st.range(2) != 0;
  cv::Mat1f src(H, W);
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0.f, 0.002f);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) src(v, u) = 1.0f + 0.001f * v + (u > W / 2 ? 0.1f : 0.f) + noise(rng);
  cv::Mat1b valid(H, W, uint8_t(255));
  DiffusionParams p;
  p.conductance = exp ? "exp" : "rational";
  AnisotropicDiffusion diff(p);
  cv::Mat1f work(H, W);
  for (auto _ : st) {
    src.copyTo(work);
    diff.apply(work, valid, iters);
    benchmark::DoNotOptimize(work.data);
  }
  st.counters["Mpx_iter/s"] = benchmark::Counter(double(W) * H * iters, benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
}
BENCHMARK(BM_Diffusion)->Args({640, 60, 1})->Args({640, 60, 0})->Args({320, 15, 1})->Args({320, 15, 0})->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
