// The perception's own kernels against what they replace, bit for bit: CannyEdges against
// cv::Canny (3-channel, aperture 3, L1), NormalMap::computeColour against compute + toColour, the
// contour stage's dropout filling against the box-filter definition, and the frame's bounded
// point sample against the fit on every pixel.
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "polygmap/perception/canny.hpp"
#include "polygmap/perception/normal_map.hpp"
#include "polygmap/perception/plane_extractor.hpp"
#include "synthetic_stairs.hpp"

namespace polygmap::perception {
namespace {

void expectSameAsOpenCv(const cv::Mat3b& img, double t1, double t2) {
  cv::Mat1b ref, ours;
  cv::Canny(img, ref, t1, t2);
  CannyEdges canny;
  canny.apply(img, t1, t2, ours);
  canny.apply(img, t1, t2, ours);  // warm buffers give the same result
  ASSERT_EQ(ref.size(), ours.size());
  EXPECT_EQ(cv::countNonZero(ref != ours), 0) << "edge pixels: OpenCV " << cv::countNonZero(ref) << ", ours "
                                              << cv::countNonZero(ours);
}

TEST(Canny, MatchesOpenCvOnRandomImages) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 6; ++trial) {
    const int W = 17 + 37 * trial, H = 11 + 23 * trial;
    cv::Mat3b img(H, W);
    // Smooth blobs plus noise: many edges of every orientation, ties and weak chains.
    cv::randu(img, 0, 255);
    cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0 + trial % 3);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        if (rng() % 7 == 0) img(y, x)[rng() % 3] = static_cast<uint8_t>(rng() % 256);
    expectSameAsOpenCv(img, 50, 100);
    expectSameAsOpenCv(img, 10, 30);
    expectSameAsOpenCv(img, 100, 40);  // swapped thresholds
  }
}

TEST(Canny, MatchesOpenCvOnANormalImageOfStairs) {
  const CameraIntrinsics K;
  const Pose T = testing::tenStepsCamera();
  const DepthImage frame = testing::tenStepsFrame(K);
  PerceptionParams p;
  PlaneExtractor ex(p, K);
  (void)ex.extract(frame, T);
  expectSameAsOpenCv(ex.normalColour(), 50, 100);
}

TEST(ContourExtractor, InvalidNormalsAreFilledAsTheBoxFilterDefines) {
  // The definition: an invalid pixel takes saturate_cast<uint8_t>(sum / n) of the valid colours in
  // its 5x5 window (zero outside the image), a hole when n = 0. Invalid fractions on both sides
  // of the switch between the per-pixel and the all-windows sums (4 %), scattered and in blobs.
  std::mt19937 rng(5);
  for (const double invalid : {0.005, 0.03, 0.05, 0.2, 0.6}) {
    for (const bool blobs : {false, true}) {
      const int W = 173, H = 97;
      cv::Mat3b colour(H, W);
      cv::randu(colour, 0, 255);
      cv::GaussianBlur(colour, colour, cv::Size(0, 0), 2.0);
      cv::Mat1b valid(H, W, uint8_t(255));
      std::uniform_real_distribution<double> U(0.0, 1.0);
      if (blobs) {
        while (cv::countNonZero(valid) > (1.0 - invalid) * W * H) {
          cv::circle(valid, cv::Point(static_cast<int>(U(rng) * W), static_cast<int>(U(rng) * H)),
                     1 + static_cast<int>(U(rng) * 6), cv::Scalar(0), cv::FILLED);
        }
      } else {
        for (int y = 0; y < H; ++y)
          for (int x = 0; x < W; ++x)
            if (U(rng) < invalid) valid(y, x) = 0;
      }
      cv::Mat1i n;
      cv::Mat3i sum;
      cv::Mat3b masked;
      colour.copyTo(masked);
      masked.setTo(cv::Scalar::all(0), valid == 0);
      cv::boxFilter(valid / 255, n, CV_32S, cv::Size(5, 5), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
      cv::boxFilter(masked, sum, CV_32S, cv::Size(5, 5), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
      ContourExtractor ex(ContourParams{});
      std::vector<ImageRegion> regions;
      ex.extract(colour, valid, regions);
      int mismatches = 0, filled = 0, holes = 0;
      for (int y = 0; y < H; ++y) {
        for (int x = 0; x < W; ++x) {
          cv::Vec3b want = colour(y, x);
          bool hole = false;
          if (!valid(y, x)) {
            if (n(y, x) == 0) {
              hole = true;
            } else {
              const float inv = 1.0f / static_cast<float>(n(y, x));
              for (int k = 0; k < 3; ++k) want[k] = cv::saturate_cast<uint8_t>(static_cast<float>(sum(y, x)[k]) * inv);
              ++filled;
            }
          }
          holes += hole;
          mismatches += ex.filledColour()(y, x) != want || (ex.holes()(y, x) != 0) != hole;
        }
      }
      EXPECT_EQ(mismatches, 0) << invalid << (blobs ? " in blobs" : " scattered");
      EXPECT_GT(filled + holes, 0);
      // In bands on worker threads: the same images and regions.
      WorkerPool pool(3);
      ContourExtractor pooled(ContourParams{});
      std::vector<ImageRegion> pooled_regions;
      pooled.extract(colour, valid, pooled_regions, &pool);
      EXPECT_EQ(cv::countNonZero(pooled.filledColour().reshape(1) != ex.filledColour().reshape(1)), 0);
      EXPECT_EQ(cv::countNonZero(pooled.holes() != ex.holes()), 0);
      EXPECT_EQ(cv::countNonZero(pooled.edges() != ex.edges()), 0);
      ASSERT_EQ(pooled_regions.size(), regions.size());
      for (size_t i = 0; i < regions.size(); ++i) EXPECT_EQ(pooled_regions[i].refined, regions[i].refined);
    }
  }
}

TEST(NormalMap, ColourInOnePassEqualsComputeThenToColour) {
  const CameraIntrinsics K;
  testing::BoxStairs s;
  const DepthImage frame = testing::renderStairs(s, K, testing::lookingDown({0.0, 0.0, 1.2}, 50.0),
                                                 testing::NoiseModel{}, 2);
  cv::Mat1b valid(frame.depth.size());
  cv::Mat1f depth = frame.depth.clone();
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      valid(v, u) = depth(v, u) > 0.25f ? 255 : 0;
      if (!valid(v, u)) depth(v, u) = 0.0f;
    }
  cv::Mat3f normals;
  cv::Mat1b nv1, nv2;
  cv::Mat3b c1, c2;
  const int n1 = NormalMap::compute(depth, valid, K, normals, nv1);
  NormalMap::toColour(normals, c1);
  const int n2 = NormalMap::computeColour(depth, valid, K, c2, nv2);
  EXPECT_EQ(n1, n2);
  EXPECT_GT(n1, depth.total() / 2);
  EXPECT_EQ(cv::countNonZero(nv1 != nv2), 0);
  cv::Mat diff;
  cv::absdiff(c1, c2, diff);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0);
}

// A bounded subsample per polygon (ransac.max_points) against every pixel at point_stride 1:
// the plane moves by far less than the accuracy criteria (5 mm, 2 deg).
TEST(PlaneStage, BoundedSampleMovesThePlanesNegligibly) {
  testing::BoxStairs s;
  const CameraIntrinsics K;
  const Pose T = testing::lookingDown({0.0, 0.0, 1.2}, 50.0);
  const DepthImage frame = testing::renderStairs(s, K, T, testing::NoiseModel{}, 4);
  PerceptionParams all;
  all.ransac.point_stride = 1;
  all.ransac.max_points = 100000000;
  PerceptionParams bounded;  // defaults
  const PerceptionResult ra = PlaneExtractor(all, K).extract(frame, T);
  const PerceptionResult rb = PlaneExtractor(bounded, K).extract(frame, T);
  ASSERT_EQ(ra.polygons.size(), rb.polygons.size());
  ASSERT_GE(ra.polygons.size(), 3u);
  double max_dh = 0.0, max_dn = 0.0;
  for (size_t i = 0; i < ra.polygons.size(); ++i) {
    const Polygon3& a = ra.polygons[i];
    const Polygon3& b = rb.polygons[i];
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& v : a.vertices) c += v;
    c /= static_cast<double>(a.vertices.size());
    max_dh = std::max(max_dh, std::abs(a.heightAt(c.x(), c.y()) - b.heightAt(c.x(), c.y())));
    max_dn = std::max(max_dn, std::acos(std::clamp(a.normal.dot(b.normal), -1.0, 1.0)) * 180.0 / M_PI);
  }
  std::printf("bounded sample vs all pixels: max height change %.3f mm, max normal change %.3f deg\n", max_dh * 1e3,
              max_dn);
  EXPECT_LT(max_dh, 0.5e-3);
  EXPECT_LT(max_dn, 0.2);
}

}  // namespace
}  // namespace polygmap::perception
