// The whole perception stage on one 640x480 frame (pre-processing to world polygons), on one
// thread and (the /threads:2 variants) with a worker, with the per-stage breakdown (medians over
// the run) printed as counters.
// Frames: BM_Frame_Stairs10Sim, the `stairs_10` scenario rendered by the simulator (MuJoCo) from
// the robot's camera at the start pose with the scenario's sensor noise (Gaussian, quantisation,
// flying pixels) — the frame the target is about, and what the closed loop sees;
// BM_Frame_Stairs10Walk, the frames of a walk up that flight (median and worst frame); the
// BM_Frame_Real*, the real frames of tests/data/real (a Kinect-class tunnel, two TUM desk
// frames); the others, an analytic box staircase (10 steps, noise model of tests/perception) for
// the variants (scale, conductance, fill, 60% dropouts).
//
//   ./build/bench/perception_frame_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../tests/perception/synthetic_stairs.hpp"
#include "polygmap/perception/plane_extractor.hpp"
#if POLYGMAP_BENCH_SIM_FRAME
#include "../tests/sim/scenario_camera.hpp"
#endif

using namespace polygmap;
using namespace polygmap::perception;

namespace {
const DepthImage& frame10() {
  static const DepthImage img = testing::tenStepsFrame();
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

// Per-stage times of the frames run, reported as their medians.
struct StageSamples {
  std::vector<double> validity, diffusion, normals, contours, planes, world;
  void add(const StageTimings& t) {
    validity.push_back(t.validity), diffusion.push_back(t.diffusion), normals.push_back(t.normals);
    contours.push_back(t.contours), planes.push_back(t.planes), world.push_back(t.world);
  }
  void report(benchmark::State& st) const {
    st.counters["validity_ms"] = median(validity);
    st.counters["diffusion_ms"] = median(diffusion);
    st.counters["normals_ms"] = median(normals);
    st.counters["contours_ms"] = median(contours);
    st.counters["planes_ms"] = median(planes);
    st.counters["world_ms"] = median(world);
  }
};

// One frame, extracted over and over; the stage medians as counters. With threads > 1 (the
// worker pool) the stages are timed in wall time (the benchmark too: UseRealTime), else in the
// calling thread's CPU time.
void measure(benchmark::State& st, PerceptionParams p, const CameraIntrinsics& K, const DepthImage& frame,
             const Pose& T, int threads = 1) {
  p.threads = threads;
  PlaneExtractor::useThreadCpuClock(threads == 1);
  PlaneExtractor ex(p, K);
  PerceptionResult r;
  ex.extract(frame, T, r);  // warm up the buffers
  StageSamples stages;
  for (auto _ : st) {
    ex.extract(frame, T, r);
    benchmark::DoNotOptimize(r.polygons.data());
    stages.add(r.timings);
  }
  st.counters["polygons"] = static_cast<double>(r.polygons.size());
  stages.report(st);
}

void runFrame(benchmark::State& st, double scale, const char* conductance, bool fill = true,
              const DepthImage& (*frame)() = frame10) {
  PerceptionParams p;
  p.processing_scale = scale;
  p.diffusion.conductance = conductance;
  p.fill.enabled = fill;
  measure(st, p, CameraIntrinsics{}, frame(), testing::tenStepsCamera(), 1);
}
}  // namespace

#if POLYGMAP_BENCH_SIM_FRAME
// The frames of a walk up stairs_10: the start pose, then the base over each surface of the
// scenario's route in turn (its polygon's centroid, 0.78 m above it) and halfway between
// consecutive ones (at the lower height), each rendered with the scenario's noise. One
// iteration = the next frame of the walk; counters: the median over all frames and the worst
// frame (the largest of the per-frame medians) -- the "never above 3 ms".
struct SimWalk {
  std::vector<DepthImage> depth;
  std::vector<Pose> T;
  CameraIntrinsics K;
  PerceptionParams params;  // the defaults with the scenario's overrides (none for perception today)
};
const SimWalk& stairs10Walk() {
  static const SimWalk w = [] {
    using namespace polygmap::sim;
    test::ScenarioCamera cam("stairs_10");
    SimWalk out;
    out.K = cam.K;
    out.params = cam.cfg.perception;
    for (const Eigen::Vector3d& b : cam.routeStops()) {
      out.T.push_back(cam.cameraAt(b));
      out.depth.push_back(cam.frame(out.T.back()));
    }
    return out;
  }();
  return w;
}

static void BM_Frame_Stairs10Walk(benchmark::State& st) {
  const SimWalk& w = stairs10Walk();
  const size_t n = w.depth.size();
  PerceptionParams p = w.params;
  p.threads = 1;
  PlaneExtractor::useThreadCpuClock(true);
  PlaneExtractor ex(p, w.K);
  PerceptionResult r;
  for (size_t i = 0; i < n; ++i) ex.extract(w.depth[i], w.T[i], r);  // warm up the buffers
  std::vector<std::vector<double>> per_frame(n);
  std::vector<double> all;
  StageSamples stages;
  size_t i = 0;
  for (auto _ : st) {
    ex.extract(w.depth[i], w.T[i], r);
    benchmark::DoNotOptimize(r.polygons.data());
    per_frame[i].push_back(r.timings.total);
    all.push_back(r.timings.total);
    stages.add(r.timings);
    i = (i + 1) % n;
  }
  stages.report(st);
  double worst = 0.0;
  for (auto& v : per_frame)
    if (!v.empty()) worst = std::max(worst, median(v));
  st.counters["frames"] = static_cast<double>(n);
  st.counters["frame_median_ms"] = median(all);
  st.counters["worst_frame_ms"] = worst;
}
BENCHMARK(BM_Frame_Stairs10Walk)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The default configuration (config/default.yaml's perception section) on the walk's first
// frame, the robot at its start pose (as tests/sim/perception_accuracy_test renders it). The
// argument: threads (1: the calling thread alone, 2: with one worker).
static void BM_Frame_Stairs10Sim(benchmark::State& st) {
  const SimWalk& w = stairs10Walk();
  measure(st, w.params, w.K, w.depth.front(), w.T.front(), static_cast<int>(st.range(0)));
}
BENCHMARK(BM_Frame_Stairs10Sim)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
#endif

// Real frames (tests/data/real, see its README): Kinect-class sensors, walls and furniture in
// view, seen as a new user runs them (default configuration, no pose: a level camera at the origin,
// as `polygmap segment` assumes without ground truth).
struct RealFrame {
  DepthImage depth;
  CameraIntrinsics K;
};
RealFrame loadReal(const char* file, double metres_per_unit, double fx, double fy, double cx, double cy) {
  RealFrame f;
  const cv::Mat raw = cv::imread(std::string(POLYGMAP_SOURCE_DIR "/tests/data/real/") + file, cv::IMREAD_UNCHANGED);
  if (raw.empty()) {
    std::fprintf(stderr, "perception_frame_bench: cannot read tests/data/real/%s\n", file);
    std::exit(2);
  }
  f.depth = DepthImage::fromRaw16(raw, metres_per_unit);
  f.K.width = raw.cols, f.K.height = raw.rows, f.K.fx = fx, f.K.fy = fy, f.K.cx = cx, f.K.cy = cy;
  return f;
}
Pose levelCamera() {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Pose(R, Eigen::Vector3d::Zero());
}
const RealFrame& realTunnel() {
  static const RealFrame f = loadReal("cape_tunnel/depth_0.png", 0.001, 575.927, 576.408, 315.150, 230.586);
  return f;
}
const RealFrame& realDesk1() {
  static const RealFrame f = loadReal("tum_fr2_desk/1_depth.png", 1.0 / 5000.0, 520.9, 521.0, 325.1, 249.7);
  return f;
}
const RealFrame& realDesk2() {
  static const RealFrame f = loadReal("tum_fr2_desk/2_depth.png", 1.0 / 5000.0, 520.9, 521.0, 325.1, 249.7);
  return f;
}
void runReal(benchmark::State& st, const RealFrame& f) {
  measure(st, PerceptionParams{}, f.K, f.depth, levelCamera(), static_cast<int>(st.range(0)));
}
static void BM_Frame_RealTunnel(benchmark::State& st) { runReal(st, realTunnel()); }
static void BM_Frame_RealDesk1(benchmark::State& st) { runReal(st, realDesk1()); }
static void BM_Frame_RealDesk2(benchmark::State& st) { runReal(st, realDesk2()); }
BENCHMARK(BM_Frame_RealTunnel)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Frame_RealDesk1)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Frame_RealDesk2)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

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
  // Stage counters of one thread in its CPU time (the machine is shared, wall time includes
  // preemption); of several (pooled) in wall time (see measure).
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
