// The self-filter on a 640x480 frame from the default camera mount (0.10 m ahead of and 0.42 m
// above base_link, pitched 50 deg down, fx = fy = 460): the floor 0.77 m below the base with the
// legs standing (q = 0) and mid-stride (one knee bent, the foot lifted and ahead). Measured as the
// pipeline runs it: copy the frame, then cut the legs out (the copy alone is BM_FrameCopy). The
// frame holds the floor only (no leg surfaces drawn): the cost is testing the pixels inside the
// legs' projected rectangles, whether they are removed or not.
#include <cmath>

#include <benchmark/benchmark.h>

#include "polygmap/perception/self_filter.hpp"
#include "sim/sim_params.hpp"

using namespace polygmap;
using namespace polygmap::perception;

namespace {

// The simulator's default depth camera and its mount (header-only parameters, as the config
// loader uses them).
CameraIntrinsics camera() { return sim::DepthCameraParams().intrinsics; }
Pose mount() { return sim::cameraMountInBase(sim::DepthCameraParams()); }

// Depth of the floor plane z_base = -0.77 along each pixel's optical axis (0 where not seen).
cv::Mat1f floorFrame(const CameraIntrinsics& K, const Pose& T_base_cam) {
  cv::Mat1f d(K.height, K.width, 0.0f);
  const Eigen::Matrix3d R = T_base_cam.R();
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d ray((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const double dz = (R * ray).z();
      if (dz < -1e-6) d(v, u) = static_cast<float>((-0.77 - T_base_cam.translation.z()) / dz);
    }
  }
  return d;
}

void run(benchmark::State& st, const LegJointVector& q) {
  const CameraIntrinsics K = camera();
  const Pose T = mount();
  const cv::Mat1f frame = floorFrame(K, T);
  const HumanoidKinematics kin;
  const SelfFilter filter(K, 0.25f, 4.0f);
  cv::Mat1f work;
  for (auto _ : st) {
    frame.copyTo(work);
    benchmark::DoNotOptimize(filter.apply(work, legShapeInCamera(kin, q, T, 0.03)));
    benchmark::DoNotOptimize(work.data);
  }
}

}  // namespace

static void BM_SelfFilter_Standing(benchmark::State& st) { run(st, LegJointVector::Zero()); }
BENCHMARK(BM_SelfFilter_Standing)->Unit(benchmark::kMicrosecond);

static void BM_SelfFilter_MidStride(benchmark::State& st) {
  LegJointVector q = LegJointVector::Zero();
  q.segment<6>(0) << 0.0, 0.0, -0.7, 1.1, -0.4, 0.0;  // left leg swinging forward, knee bent
  q.segment<6>(6) << 0.0, 0.0, 0.2, 0.1, -0.3, 0.0;   // right leg back
  run(st, q);
}
BENCHMARK(BM_SelfFilter_MidStride)->Unit(benchmark::kMicrosecond);

static void BM_FrameCopy(benchmark::State& st) {
  const cv::Mat1f frame = floorFrame(camera(), mount());
  cv::Mat1f work;
  for (auto _ : st) {
    frame.copyTo(work);
    benchmark::DoNotOptimize(work.data);
  }
}
BENCHMARK(BM_FrameCopy)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
