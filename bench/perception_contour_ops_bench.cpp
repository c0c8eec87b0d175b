// The contour stage's allocation-free replacements against the OpenCV calls they reproduce bit for
// bit (tests/perception/{rect_morphology,contour_tracer,polygon_raster}_test.cpp), on the images a
// frame gives them: the analytic 10-step staircase of perception_frame_bench, processed at the
// default scale 0.5 (320x240). Pairs: closing of the Canny edges (7x7, the scaled closing_kernel),
// contours with hierarchy of the closed edges, Douglas-Peucker of the region contours at the
// pipeline's epsilon, fill of their chain corners.
//
//   ./build/bench/perception_contour_ops_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "../tests/perception/synthetic_stairs.hpp"
#include "polygmap/perception/canny.hpp"
#include "polygmap/perception/contour_extractor.hpp"
#include "polygmap/perception/contour_tracer.hpp"
#include "polygmap/perception/plane_extractor.hpp"
#include "polygmap/perception/polygon_raster.hpp"
#include "polygmap/perception/rect_morphology.hpp"

using namespace polygmap;
using namespace polygmap::perception;

namespace {
struct Inputs {
  cv::Mat1b canny, closed;
  std::vector<std::vector<cv::Point>> regions;  // the contours of regions (holes of the edge image), >= 50 points
  std::vector<std::vector<cv::Point>> corners;  // their chain corners
  std::vector<double> epsilon;                  // 0.02 x perimeter
  int kernel = 0;
};

const Inputs& inputs() {
  static const Inputs in = [] {
    const CameraIntrinsics K;
    const Pose T = testing::tenStepsCamera();
    const DepthImage frame = testing::tenStepsFrame(K);
    PerceptionParams p;
    PlaneExtractor ex(p, K);
    ex.extract(frame, T);
    Inputs out;
    CannyEdges().apply(ex.normalColour(), p.contours.thresh1, p.contours.thresh2, out.canny);
    out.closed = ex.edges().clone();
    out.kernel = ContourExtractor(p.contours).closingKernelFor(out.closed.size());
    std::vector<std::vector<cv::Point>> all;
    std::vector<cv::Vec4i> h;
    cv::findContours(out.closed, all, h, cv::RETR_TREE, cv::CHAIN_APPROX_NONE);
    for (size_t i = 0; i < all.size(); ++i) {
      if (h[i][3] < 0 || all[i].size() < 50) continue;
      out.regions.push_back(all[i]);
      out.corners.emplace_back();
      chainCorners(all[i], out.corners.back());
      out.epsilon.push_back(p.contours.approx_epsilon * cv::arcLength(all[i], true));
    }
    return out;
  }();
  return in;
}

void BM_Closing_OpenCv(benchmark::State& st) {
  const Inputs& in = inputs();
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(in.kernel, in.kernel));
  cv::Mat1b out;
  for (auto _ : st) {
    cv::morphologyEx(in.canny, out, cv::MORPH_CLOSE, k, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
                     cv::morphologyDefaultBorderValue());
    benchmark::DoNotOptimize(out.data);
  }
}
void BM_Closing_RectMorphology(benchmark::State& st) {
  const Inputs& in = inputs();
  RectMorphology m;
  cv::Mat1b out;
  for (auto _ : st) {
    m.close(in.canny, out, in.kernel, RectMorphology::Border::Ignore);
    benchmark::DoNotOptimize(out.data);
  }
}

void BM_Contours_OpenCv(benchmark::State& st) {
  const Inputs& in = inputs();
  std::vector<std::vector<cv::Point>> c;
  std::vector<cv::Vec4i> h;
  for (auto _ : st) {
    cv::findContours(in.closed, c, h, cv::RETR_TREE, cv::CHAIN_APPROX_NONE);
    benchmark::DoNotOptimize(c.data());
  }
  st.counters["contours"] = static_cast<double>(c.size());
}
void BM_Contours_Tracer(benchmark::State& st) {
  const Inputs& in = inputs();
  ContourTracer tracer;
  ContourSet c;
  for (auto _ : st) {
    tracer.trace(in.closed, ContourRetrieval::Tree, c);
    benchmark::DoNotOptimize(c.points.data());
  }
  st.counters["contours"] = static_cast<double>(c.size());
}

void BM_Simplify_OpenCv(benchmark::State& st) {
  const Inputs& in = inputs();
  std::vector<cv::Point> out;
  for (auto _ : st) {
    for (size_t i = 0; i < in.regions.size(); ++i) {
      cv::approxPolyDP(in.regions[i], out, in.epsilon[i], true);
      benchmark::DoNotOptimize(out.data());
    }
  }
  st.counters["contours"] = static_cast<double>(in.regions.size());
}
void BM_Simplify_PolygonSimplifier(benchmark::State& st) {
  const Inputs& in = inputs();
  PolygonSimplifier dp;
  std::vector<cv::Point> out;
  for (auto _ : st) {
    for (size_t i = 0; i < in.regions.size(); ++i) {
      dp.approximate(in.regions[i], in.epsilon[i], out);
      benchmark::DoNotOptimize(out.data());
    }
  }
  st.counters["contours"] = static_cast<double>(in.regions.size());
}

void BM_Fill_OpenCv(benchmark::State& st) {
  const Inputs& in = inputs();
  cv::Mat1b img(in.closed.size(), uchar(0));
  for (auto _ : st) {
    for (size_t i = 0; i < in.corners.size(); ++i) {
      const cv::Point* pts = in.corners[i].data();
      const int n = static_cast<int>(in.corners[i].size());
      cv::fillPoly(img, &pts, &n, 1, cv::Scalar(static_cast<double>(i + 1)), cv::LINE_8);
    }
    benchmark::DoNotOptimize(img.data);
  }
}
void BM_Fill_PolygonFiller(benchmark::State& st) {
  const Inputs& in = inputs();
  PolygonFiller filler;
  cv::Mat1b img(in.closed.size(), uchar(0));
  for (auto _ : st) {
    for (size_t i = 0; i < in.corners.size(); ++i) filler.fill(img, in.corners[i], static_cast<uint8_t>(i + 1));
    benchmark::DoNotOptimize(img.data);
  }
}
}  // namespace

BENCHMARK(BM_Closing_OpenCv)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Closing_RectMorphology)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Contours_OpenCv)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Contours_Tracer)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Simplify_OpenCv)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Simplify_PolygonSimplifier)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Fill_OpenCv)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Fill_PolygonFiller)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
