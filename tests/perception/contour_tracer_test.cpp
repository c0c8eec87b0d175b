// ContourTracer against cv::findContours (CHAIN_APPROX_NONE, RETR_TREE and RETR_EXTERNAL) of the
// OpenCV this links: the same number of contours, each with the same points in the same order
// from the same start point, and the same hierarchy, on hand-made cases, a few thousand random
// images (drawn shapes, noise, closed noise, edge images with hundreds of borders so that the
// 8-bit border labels wrap), the perception stage's edge images of real frames, ROIs and
// offsets. Then the reuse of the storage: a warm trace
// allocates nothing (allocation_counter.hpp interposes the C allocator to count).
#include <cstdint>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "allocation_counter.hpp"
#include "polygmap/core/depth_image.hpp"
#include "polygmap/perception/contour_tracer.hpp"
#include "polygmap/perception/plane_extractor.hpp"

namespace polygmap::perception {
namespace {

int cvMode(ContourRetrieval mode) { return mode == ContourRetrieval::Tree ? cv::RETR_TREE : cv::RETR_EXTERNAL; }
const char* modeName(ContourRetrieval mode) { return mode == ContourRetrieval::Tree ? "TREE" : "EXTERNAL"; }

// Compares a traced set with cv::findContours of the same image, element by element.
::testing::AssertionResult sameAsOpenCV(const cv::Mat1b& image, ContourRetrieval mode, cv::Point offset,
                                        const ContourSet& got) {
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(image, contours, hierarchy, cvMode(mode), cv::CHAIN_APPROX_NONE, offset);
  std::ostringstream where;
  where << modeName(mode) << ' ' << image.cols << 'x' << image.rows << " offset " << offset << ": ";
  if (got.size() != contours.size())
    return ::testing::AssertionFailure() << where.str() << got.size() << " contours, OpenCV " << contours.size();
  if (mode == ContourRetrieval::Tree || !contours.empty()) {
    if (hierarchy.size() != contours.size())
      return ::testing::AssertionFailure() << where.str() << "OpenCV hierarchy size " << hierarchy.size();
  }
  for (size_t i = 0; i < contours.size(); ++i) {
    const auto pts = got[i];
    if (pts.size() != contours[i].size())
      return ::testing::AssertionFailure() << where.str() << "contour " << i << " has " << pts.size()
                                           << " points, OpenCV " << contours[i].size();
    for (size_t k = 0; k < pts.size(); ++k)
      if (pts[k] != contours[i][k])
        return ::testing::AssertionFailure() << where.str() << "contour " << i << " point " << k << ' ' << pts[k]
                                             << ", OpenCV " << contours[i][k];
    if (got.hierarchy(i) != hierarchy[i])
      return ::testing::AssertionFailure() << where.str() << "contour " << i << " hierarchy " << got.hierarchy(i)
                                           << ", OpenCV " << hierarchy[i];
  }
  return ::testing::AssertionSuccess();
}

// Traces in both modes with one tracer and set (so reuse is exercised too) and compares; also
// checks that the input is left alone.
::testing::AssertionResult matches(const cv::Mat1b& image, cv::Point offset = {0, 0}) {
  static ContourTracer tracer;
  static ContourSet set;
  const cv::Mat1b before = image.clone();
  for (ContourRetrieval mode : {ContourRetrieval::Tree, ContourRetrieval::External}) {
    tracer.trace(image, mode, offset, set);
    if (cv::norm(image, before, cv::NORM_INF) != 0) return ::testing::AssertionFailure() << "input modified";
    auto r = sameAsOpenCV(image, mode, offset, set);
    if (!r) return r;
  }
  return ::testing::AssertionSuccess();
}

cv::Mat1b blank(int rows, int cols) { return cv::Mat1b::zeros(rows, cols); }

TEST(ContourTracer, EmptyAndAllZeroImagesHaveNoContours) {
  ContourTracer tracer;
  ContourSet set;
  set.points.resize(3);  // stale content is replaced
  set.contours.resize(2);
  tracer.trace(cv::Mat1b(), ContourRetrieval::Tree, {0, 0}, set);
  EXPECT_TRUE(set.empty());
  EXPECT_TRUE(set.points.empty());
  tracer.trace(cv::Mat1b(0, 5), ContourRetrieval::External, {0, 0}, set);
  EXPECT_TRUE(set.empty());
  for (cv::Size s : {cv::Size(1, 1), cv::Size(1, 7), cv::Size(9, 1), cv::Size(40, 30)}) {
    tracer.trace(blank(s.height, s.width), ContourRetrieval::Tree, {0, 0}, set);
    EXPECT_TRUE(set.empty()) << s;
    EXPECT_TRUE(matches(blank(s.height, s.width)));
  }
}

TEST(ContourTracer, AllSetImages) {
  for (cv::Size s : {cv::Size(1, 1), cv::Size(2, 1), cv::Size(1, 2), cv::Size(2, 2), cv::Size(1, 9), cv::Size(9, 1),
                     cv::Size(5, 7), cv::Size(64, 48)})
    EXPECT_TRUE(matches(cv::Mat1b(s, uint8_t(255)))) << s;
}

TEST(ContourTracer, SinglePixelsAnywhere) {
  const int W = 7, H = 5;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {  // every corner, edge and interior position
      cv::Mat1b img = blank(H, W);
      img(y, x) = 255;
      EXPECT_TRUE(matches(img)) << x << ',' << y;
    }
  ContourTracer tracer;
  ContourSet set;
  cv::Mat1b img = blank(H, W);
  img(2, 3) = 255;
  tracer.trace(img, ContourRetrieval::Tree, {10, 20}, set);
  ASSERT_EQ(set.size(), 1u);
  ASSERT_EQ(set[0].size(), 1u);
  EXPECT_EQ(set[0][0], cv::Point(13, 22));  // image coordinates plus offset
  EXPECT_EQ(set.hierarchy(0), cv::Vec4i(-1, -1, -1, -1));
}

TEST(ContourTracer, OnePixelLines) {
  cv::Mat1b h = blank(9, 12), v = blank(9, 12), d = blank(9, 12), a = blank(9, 12), full = blank(5, 12);
  cv::line(h, {1, 4}, {10, 4}, 255);
  cv::line(v, {5, 0}, {5, 8}, 255);
  cv::line(d, {0, 0}, {8, 8}, 255);
  cv::line(a, {11, 1}, {3, 8}, 255);
  cv::line(full, {0, 2}, {11, 2}, 255);  // touching both sides
  for (const cv::Mat1b& img : {h, v, d, a, full}) EXPECT_TRUE(matches(img));
}

TEST(ContourTracer, RingAndNestedRings) {
  cv::Mat1b ring = blank(12, 12);
  cv::rectangle(ring, cv::Rect(2, 2, 8, 8), 255, 1);
  EXPECT_TRUE(matches(ring));
  cv::Mat1b thick = blank(20, 24);
  cv::circle(thick, {12, 10}, 7, 255, 3);
  EXPECT_TRUE(matches(thick));

  // Three rings one inside the other, and a blob in the innermost: 7 borders, 7 tree levels.
  cv::Mat1b nested = blank(30, 30);
  cv::rectangle(nested, cv::Rect(1, 1, 28, 28), 255, 2);
  cv::rectangle(nested, cv::Rect(6, 6, 18, 18), 255, 2);
  cv::rectangle(nested, cv::Rect(11, 11, 8, 8), 255, 1);
  nested(15, 15) = 255;
  EXPECT_TRUE(matches(nested));
  ContourTracer tracer;
  ContourSet set;
  tracer.trace(nested, ContourRetrieval::Tree, {0, 0}, set);
  ASSERT_EQ(set.size(), 7u);
  int depth = 0;
  for (int p = set.hierarchy(6)[3]; p >= 0; p = set.hierarchy(p)[3]) ++depth;
  EXPECT_EQ(depth, 6);  // the blob: inside 3 holes of 3 rings
  tracer.trace(nested, ContourRetrieval::External, {0, 0}, set);
  EXPECT_EQ(set.size(), 1u);
}

TEST(ContourTracer, DiagonalContactsAndBorders) {
  cv::Mat1b blobs = blank(10, 10);  // two squares touching at a corner: one 8-connected object
  blobs(cv::Rect(1, 1, 3, 3)) = 255;
  blobs(cv::Rect(4, 4, 3, 3)) = 255;
  EXPECT_TRUE(matches(blobs));

  cv::Mat1b holes(10, 12, uint8_t(255));  // two holes touching at a corner: two 4-connected holes
  holes(cv::Rect(2, 2, 3, 3)) = 0;
  holes(cv::Rect(5, 5, 3, 3)) = 0;
  holes(1, 9) = 0;
  holes(2, 10) = 0;
  EXPECT_TRUE(matches(holes));

  cv::Mat1b checker = blank(8, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) checker(y, x) = (x + y) % 2 ? 255 : 0;
  EXPECT_TRUE(matches(checker));
  EXPECT_TRUE(matches(cv::Mat1b(255 - checker)));

  cv::Mat1b edges = blank(15, 20);  // objects on the image border and in the corners
  edges(cv::Rect(0, 0, 4, 3)) = 255;
  edges(cv::Rect(16, 12, 4, 3)) = 255;
  edges(cv::Rect(8, 0, 3, 15)) = 255;
  edges(cv::Rect(0, 7, 20, 2)) = 255;
  edges(0, 19) = 255;
  edges(14, 0) = 255;
  EXPECT_TRUE(matches(edges));
  cv::Mat1b frame(15, 20, uint8_t(255));  // a hole in an object filling the image
  frame(cv::Rect(1, 1, 18, 13)) = 0;
  EXPECT_TRUE(matches(frame));
}

TEST(ContourTracer, AnyNonZeroValueIsAnObject) {
  cv::Mat1b img = blank(12, 14);
  img(cv::Rect(1, 1, 5, 5)) = 1;
  img(cv::Rect(2, 2, 2, 2)) = 0;
  img(cv::Rect(7, 3, 5, 6)) = 7;
  img(cv::Rect(8, 4, 2, 2)) = 128;
  img(cv::Rect(3, 8, 3, 3)) = 254;
  EXPECT_TRUE(matches(img));
  ContourTracer tracer;
  ContourSet a, b;
  tracer.trace(img, ContourRetrieval::Tree, {0, 0}, a);
  tracer.trace(cv::Mat1b(img != 0), ContourRetrieval::Tree, {0, 0}, b);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.points, b.points);
}

cv::Mat1b randomShapes(std::mt19937& rng, int W, int H) {
  cv::Mat1b img = blank(H, W);
  std::uniform_int_distribution<int> n(0, 12), xs(-W / 4, W + W / 4), ys(-H / 4, H + H / 4), kind(0, 3),
      colour(0, 2), thick(-1, 3), axis(0, std::max(W, H) / 2), angle(0, 359);
  for (int i = n(rng); i > 0; --i) {
    const uint8_t c = colour(rng) ? 255 : 0;  // draw and erase, for holes and notches
    const int t = thick(rng) == 0 ? -1 : std::max(1, thick(rng));
    const cv::Point p(xs(rng), ys(rng)), q(xs(rng), ys(rng));
    switch (kind(rng)) {
      case 0: cv::rectangle(img, p, q, c, t); break;
      case 1: cv::ellipse(img, p, cv::Size(axis(rng), axis(rng)), angle(rng), 0, 360, c, t); break;
      case 2: cv::line(img, p, q, c, std::max(1, t)); break;
      default: cv::circle(img, p, axis(rng) / 2, c, t); break;
    }
  }
  return img;
}

cv::Mat1b randomNoise(std::mt19937& rng, int W, int H, double density) {
  cv::Mat1b img(H, W);
  std::bernoulli_distribution on(density);
  for (auto& v : img) v = on(rng) ? 255 : 0;
  return img;
}

TEST(ContourTracer, RandomShapes) {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> w(1, 80), h(1, 60), off(-50, 50);
  for (int i = 0; i < 400; ++i) {
    const cv::Mat1b img = randomShapes(rng, w(rng), h(rng));
    const cv::Point offset = i % 4 ? cv::Point(0, 0) : cv::Point(off(rng), off(rng));
    ASSERT_TRUE(matches(img, offset)) << "image " << i;
  }
}

TEST(ContourTracer, RandomNoise) {
  std::mt19937 rng(99);
  std::uniform_int_distribution<int> w(1, 80), h(1, 60);
  for (int i = 0; i < 400; ++i) {
    const double density = 0.1 + 0.8 * (i % 9) / 8.0;
    ASSERT_TRUE(matches(randomNoise(rng, w(rng), h(rng), density))) << "image " << i << " density " << density;
  }
}

TEST(ContourTracer, ClosedNoise) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> w(1, 80), h(1, 60), k(2, 5);
  for (int i = 0; i < 300; ++i) {
    const double density = 0.1 + 0.8 * (i % 9) / 8.0;
    cv::Mat1b img = randomNoise(rng, w(rng), h(rng), density), closed;
    const int ks = k(rng);
    cv::morphologyEx(img, closed, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {ks, ks}));
    ASSERT_TRUE(matches(closed)) << "image " << i;
  }
}

// Frame-sized images with hundreds to thousands of borders: the 8-bit border labels wrap many
// times, so parents are found among borders sharing a label (OpenCV's rectangle and re-trace
// test), and the frame-sized edge image the perception stage traces.
TEST(ContourTracer, CrowdedFrameSizedImages) {
  std::mt19937 rng(42);
  int most = 0;
  for (int i = 0; i < 24; ++i) {
    cv::Mat1b img;
    if (i % 3 == 0) {
      img = randomNoise(rng, 320, 240, 0.15 + 0.1 * (i % 8));
    } else {
      cv::Mat1b shapes = blank(240, 320);
      for (int j = 0; j < 6; ++j) shapes |= randomShapes(rng, 320, 240);
      cv::Canny(shapes, img, 50, 150);
      if (i % 3 == 2)
        cv::morphologyEx(img, img, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
      img |= randomNoise(rng, 320, 240, 0.02);  // specks in the regions: many nested borders
    }
    ContourTracer tracer;
    ContourSet set;
    tracer.trace(img, ContourRetrieval::Tree, {0, 0}, set);
    most = std::max(most, static_cast<int>(set.size()));
    ASSERT_TRUE(matches(img)) << "image " << i;
  }
  EXPECT_GT(most, 1000);  // the labels did wrap
}

// Nested rings, 60 deep, then 300 small rings: long label lists whose boxes all hold the pixel.
TEST(ContourTracer, DeepNestingAcrossLabelWrap) {
  cv::Mat1b img = blank(250, 250);
  for (int k = 0; k < 60; ++k) cv::rectangle(img, cv::Rect(2 * k, 2 * k, 250 - 4 * k, 250 - 4 * k), 255, 1);
  EXPECT_TRUE(matches(img));
  cv::Mat1b rings = blank(200, 300);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 30; ++x)
      if ((x * 7 + y * 3) % 5) cv::rectangle(rings, cv::Rect(x * 10 + 1, y * 10 + 1, 8 - x % 3, 8 - y % 4), 255, 1);
  EXPECT_TRUE(matches(rings));
}

// The images the perception stage traces: the closed edge images (320x240) of the real TUM
// frames, whole and as ROIs.
TEST(ContourTracer, PerceptionEdgeImagesOfRealFrames) {
  CameraIntrinsics K;
  K.fx = 520.9, K.fy = 521.0, K.cx = 325.1, K.cy = 249.7;
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  for (const char* f : {"tum_fr2_desk/1_depth.png", "tum_fr2_desk/2_depth.png"}) {
    const cv::Mat raw = cv::imread(std::string(POLYGMAP_SOURCE_DIR) + "/tests/data/real/" + f, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(raw.empty()) << f;
    K.width = raw.cols, K.height = raw.rows;
    PerceptionParams params;
    params.max_tilt_deg = 90.0;
    PlaneExtractor extractor(params, K);
    extractor.extract(DepthImage::fromRaw16(raw, 1.0 / 5000.0), Pose(R, Eigen::Vector3d::Zero()));
    const cv::Mat1b edges = extractor.edges().clone();
    ASSERT_FALSE(edges.empty());
    EXPECT_TRUE(matches(edges)) << f;
    EXPECT_TRUE(matches(cv::Mat1b(255 - edges))) << f;  // the regions as objects
    for (int y = 0; y + 40 <= edges.rows; y += 37)
      for (int x = 0; x + 60 <= edges.cols; x += 53) {
        const cv::Rect roi(x, y, 60, 40);
        ASSERT_TRUE(matches(edges(roi), roi.tl())) << f << ' ' << roi;
      }
  }
}

TEST(ContourTracer, RoiOfLargerImageAndOffset) {
  std::mt19937 rng(5);
  for (int i = 0; i < 60; ++i) {
    cv::Mat1b parent = randomNoise(rng, 90, 70, 0.5);
    parent |= randomShapes(rng, 90, 70);
    std::uniform_int_distribution<int> x0(1, 40), y0(1, 30), w(1, 45), h(1, 35), off(-30, 30);
    const cv::Rect roi(x0(rng), y0(rng), w(rng), h(rng));
    // Non-zero all around the ROI, which must be ignored.
    cv::rectangle(parent, cv::Rect(roi.x - 1, roi.y - 1, roi.width + 2, roi.height + 2), 255, 1);
    const cv::Mat1b sub = parent(roi);
    ASSERT_FALSE(sub.isContinuous() && roi.height > 1);
    ASSERT_TRUE(matches(sub, cv::Point(off(rng), off(rng)))) << "roi " << roi;
    ASSERT_TRUE(matches(sub, roi.tl())) << "roi " << roi;  // the usual use: back to parent coordinates
  }
  // A ROI whose inside is empty but whose surroundings are all set: nothing.
  cv::Mat1b parent(20, 20, uint8_t(255));
  parent(cv::Rect(5, 5, 10, 10)) = 0;
  ContourTracer tracer;
  ContourSet set;
  tracer.trace(parent(cv::Rect(5, 5, 10, 10)), ContourRetrieval::Tree, {5, 5}, set);
  EXPECT_TRUE(set.empty());
}

// The second trace of an image, into the same set, reuses every buffer: same data pointers and
// capacities, and no heap allocation (which the first, cold, trace does make);
// so does a smaller image after a larger.
TEST(ContourTracer, WarmTraceAllocatesNothing) {
  std::mt19937 rng(3);
  cv::Mat1b shapes = blank(240, 320), edges;
  for (int j = 0; j < 6; ++j) shapes |= randomShapes(rng, 320, 240);
  cv::Canny(shapes, edges, 50, 150);
  const cv::Mat1b small = edges(cv::Rect(40, 30, 100, 80)).clone();

  for (ContourRetrieval mode : {ContourRetrieval::Tree, ContourRetrieval::External}) {
    ContourTracer tracer;
    ContourSet set;
    {
      testing::AllocationCounter cold;
      tracer.trace(edges, mode, {0, 0}, set);
      cold.stop();
      EXPECT_GT(cold.count(), 0) << "the counter sees the cold trace's allocations";
    }
    ASSERT_GT(set.size(), 10u);
    const cv::Point* points = set.points.data();
    const TracedContour* contours = set.contours.data();
    const size_t point_capacity = set.points.capacity(), contour_capacity = set.contours.capacity();
    const size_t count = set.size();

    {
      testing::AllocationCounter warm;
      tracer.trace(edges, mode, {0, 0}, set);
      warm.stop();
      EXPECT_EQ(warm.count(), 0) << modeName(mode);
    }
    EXPECT_EQ(set.size(), count);
    EXPECT_EQ(set.points.data(), points);
    EXPECT_EQ(set.contours.data(), contours);
    EXPECT_EQ(set.points.capacity(), point_capacity);
    EXPECT_EQ(set.contours.capacity(), contour_capacity);
    EXPECT_TRUE(sameAsOpenCV(edges, mode, {0, 0}, set));

    {
      testing::AllocationCounter smaller;
      tracer.trace(small, mode, {40, 30}, set);
      smaller.stop();
      EXPECT_EQ(smaller.count(), 0) << modeName(mode);
    }
    EXPECT_EQ(set.points.data(), points);
    EXPECT_TRUE(sameAsOpenCV(small, mode, {40, 30}, set));
  }
}

}  // namespace
}  // namespace polygmap::perception
