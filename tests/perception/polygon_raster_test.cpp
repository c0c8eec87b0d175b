// PolygonSimplifier and PolygonFiller against the OpenCV 4.6 calls they replace, compared
// bitwise: cv::approxPolyDP(contour, out, epsilon, true) point for point, cv::fillPoly(..., LINE_8,
// 0, offset) pixel for pixel (whole parent image, so writes outside a ROI would show). Plus: a
// warm second call allocates nothing (the C allocator is interposed in this executable, as in
// frame_allocations_test.cpp), and neither is slower than the OpenCV call.
#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "allocation_counter.hpp"
#include "polygmap/perception/polygon_raster.hpp"

namespace polygmap::perception {
namespace {

using Poly = std::vector<cv::Point>;

using testing::AllocationCounter;

std::string str(const Poly& p) {
  std::ostringstream s;
  s << p.size() << " points:";
  for (const cv::Point& q : p) s << " (" << q.x << "," << q.y << ")";
  return s.str();
}

// The pipeline's chain-corner reduction (contour_extractor's chainCorners), written again here so
// the test does not depend on it: runs of equal steps reduced to their ends.
Poly chainCorners(const Poly& chain) {
  Poly corners;
  const size_t n = chain.size();
  for (size_t i = 0; n >= 3 && i < n; ++i) {
    const cv::Point p = chain[(i + n - 1) % n], q = chain[i], r = chain[(i + 1) % n];
    if (q - p != r - q) corners.push_back(q);
  }
  if (corners.size() < 3) corners = chain;
  return corners;
}

/// A contour of a random binary image, with that image's size.
struct Sample {
  Poly contour;
  cv::Size image;
};

// Contours (RETR_TREE, CHAIN_APPROX_NONE) of random 0/255 images up to 320x240: rectangles,
// ellipses, polygons, or closed noise, in turn; at most `per_image` contours of each.
std::vector<Sample> randomContours(int images, uint32_t seed, size_t per_image = 12) {
  std::mt19937 rng(seed);
  auto uni = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  cv::theRNG() = cv::RNG(seed);  // cv::randu's: the corpus must not depend on the tests run before
  std::vector<Sample> out;
  for (int k = 0; k < images; ++k) {
    const cv::Size size(uni(40, 320), uni(30, 240));
    cv::Mat1b img(size, uint8_t{0});
    const int shapes = uni(1, 6);
    switch (k % 4) {
      case 0:
        for (int s = 0; s < shapes; ++s) {
          const cv::Point a(uni(-10, size.width + 10), uni(-10, size.height + 10));
          const cv::Point b(uni(-10, size.width + 10), uni(-10, size.height + 10));
          cv::rectangle(img, a, b, cv::Scalar(uni(0, 1) * 255), uni(0, 2) ? cv::FILLED : uni(1, 4));
        }
        break;
      case 1:
        for (int s = 0; s < shapes; ++s) {
          cv::ellipse(img, cv::Point(uni(0, size.width), uni(0, size.height)), cv::Size(uni(2, 120), uni(2, 90)),
                      uni(0, 359), 0, 360, cv::Scalar(uni(0, 3) ? 255 : 0), uni(0, 2) ? cv::FILLED : uni(1, 5));
        }
        break;
      case 2:
        for (int s = 0; s < shapes; ++s) {
          Poly p(static_cast<size_t>(uni(3, 9)));
          for (cv::Point& q : p) q = {uni(-20, size.width + 20), uni(-20, size.height + 20)};
          const cv::Point* pts = p.data();
          const int n = static_cast<int>(p.size());
          cv::fillPoly(img, &pts, &n, 1, cv::Scalar(uni(0, 3) ? 255 : 0), cv::LINE_8);
        }
        break;
      default: {
        cv::Mat1f noise(size);
        cv::randu(noise, 0.0f, 1.0f);
        img = noise < static_cast<float>(uni(20, 70)) / 100.0f;
        cv::morphologyEx(img, img, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
        cv::medianBlur(img, img, 2 * uni(1, 2) + 1);
      }
    }
    std::vector<Poly> contours;
    std::vector<cv::Vec4i> hierarchy;
    cv::findContours(img, contours, hierarchy, cv::RETR_TREE, cv::CHAIN_APPROX_NONE);
    std::shuffle(contours.begin(), contours.end(), rng);
    if (contours.size() > per_image) contours.resize(per_image);
    for (Poly& c : contours) out.push_back({std::move(c), size});
  }
  return out;
}

// The pipeline's epsilons for a contour (2 % of the perimeter, halved down to 1 px), then 0.5 and 0.
std::vector<double> pipelineEpsilons(const Poly& c) {
  std::vector<double> eps;
  double e = 0.02 * cv::arcLength(c, true);
  eps.push_back(e);
  while (e > 1.0) {
    e = std::max(1.0, 0.5 * e);
    eps.push_back(e);
  }
  eps.push_back(0.5);
  eps.push_back(0.0);
  return eps;
}

// --------------------------------------------------------------------------------------------
// PolygonSimplifier

// Compares one call; returns a description of the difference, empty when equal.
std::string approxDiff(PolygonSimplifier& simplifier, const Poly& contour, double eps) {
  Poly expected, got{{-7, -7}};  // stale content must be overwritten
  cv::approxPolyDP(contour, expected, eps, true);
  simplifier.approximate(contour, eps, got);
  if (got == expected) return {};
  std::ostringstream s;
  s << "eps " << eps << ", contour " << str(contour) << "\n  OpenCV " << str(expected) << "\n  ours   " << str(got);
  return s.str();
}

TEST(PolygonSimplifier, HandMadeContoursMatchOpenCV) {
  const std::vector<Poly> cases = {
      {{5, 7}},
      {{5, 7}, {5, 7}},
      {{0, 0}, {3, 4}},
      {{0, 0}, {10, 0}, {5, 1}},
      {{0, 0}, {10, 0}, {10, 10}, {0, 10}},                                      // a square's corners
      {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}, {3, 3}, {2, 2}, {1, 1}},          // a diagonal, there and back
      {{2, 2}, {2, 2}, {2, 2}, {9, 4}, {9, 4}, {2, 2}},                          // repeated points
      {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {4, 1}, {4, 2}, {4, 3}, {3, 3}, {2, 3}, {1, 3}, {0, 3}, {0, 2}, {0, 1}},
      {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {2, 0}, {1, 0}},                          // collinear, there and back
      {{0, 0}, {0, 0}, {0, 0}, {0, 0}},                                          // one point, repeated
      {{-1000000, 5}, {1000000, -5}, {3, 999999}, {-999999, -999999}},           // large coordinates
  };
  Poly square;  // a 10x10 square's 8-connected chain, as findContours gives it
  for (int x = 0; x < 10; ++x) square.push_back({x, 0});
  for (int y = 0; y < 10; ++y) square.push_back({10, y});
  for (int x = 10; x > 0; --x) square.push_back({x, 10});
  for (int y = 10; y > 0; --y) square.push_back({0, y});
  std::vector<Poly> all = cases;
  all.push_back(square);
  PolygonSimplifier simplifier;
  for (const Poly& c : all) {
    for (double eps : {0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 10.0, 1e6}) {
      const std::string d = approxDiff(simplifier, c, eps);
      EXPECT_TRUE(d.empty()) << d;
    }
  }
}

TEST(PolygonSimplifier, EmptyContourAndInvalidEpsilonThrowLikeOpenCV) {
  PolygonSimplifier simplifier;
  Poly empty, out;
  EXPECT_THROW(cv::approxPolyDP(empty, out, 1.0, true), cv::Exception);
  EXPECT_THROW(simplifier.approximate(empty, 1.0, out), cv::Exception);
  const Poly tri{{0, 0}, {5, 0}, {0, 5}};
  for (double eps : {-1.0, 1e30, std::nan("")}) {
    EXPECT_THROW(cv::approxPolyDP(tri, out, eps, true), cv::Exception) << eps;
    EXPECT_THROW(simplifier.approximate(tri, eps, out), cv::Exception) << eps;
  }
}

TEST(PolygonSimplifier, RandomImageContoursMatchOpenCVAtEveryPipelineEpsilon) {
  const std::vector<Sample> samples = randomContours(120, 11);
  ASSERT_GE(samples.size(), 300u);
  PolygonSimplifier simplifier;
  int calls = 0, mismatches = 0;
  size_t longest = 0;
  std::string first;
  for (const Sample& s : samples) {
    longest = std::max(longest, s.contour.size());
    for (double eps : pipelineEpsilons(s.contour)) {
      ++calls;
      const std::string d = approxDiff(simplifier, s.contour, eps);
      if (!d.empty() && mismatches++ == 0) first = d;
    }
  }
  EXPECT_EQ(mismatches, 0) << "of " << calls << " calls; first: " << first;
  EXPECT_GE(longest, 500u);  // the corpus reaches the pipeline's contour lengths
  std::printf("approxPolyDP: %zu contours (longest %zu points), %d calls compared\n", samples.size(), longest, calls);
}

TEST(PolygonSimplifier, RandomPointListsMatchOpenCV) {
  std::mt19937 rng(5);
  auto uni = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  PolygonSimplifier simplifier;
  int calls = 0, mismatches = 0;
  std::string first;
  for (int t = 0; t < 3000; ++t) {
    const int range = std::vector<int>{3, 20, 200, 100000}[static_cast<size_t>(t % 4)];
    Poly p(static_cast<size_t>(uni(1, 60)));
    for (cv::Point& q : p) q = {uni(-range, range), uni(-range, range)};
    if (t % 3 == 0) {  // repeats: some points copied over others
      for (int r = uni(1, 10); r > 0; --r) p[static_cast<size_t>(uni(0, static_cast<int>(p.size()) - 1))] = p[0];
    }
    const double any = std::uniform_real_distribution<double>(0, range)(rng);
    for (double eps : {0.0, 0.5, 1.0, 0.01 * range, 0.1 * range, 0.5 * range, any}) {
      ++calls;
      const std::string d = approxDiff(simplifier, p, eps);
      if (!d.empty() && mismatches++ == 0) first = d;
    }
  }
  EXPECT_EQ(mismatches, 0) << "of " << calls << " calls; first: " << first;
}

TEST(PolygonSimplifier, ContourMayViewTheOutputVector) {
  const std::vector<Sample> samples = randomContours(8, 3);
  PolygonSimplifier simplifier;
  for (const Sample& s : samples) {
    Poly expected;
    cv::approxPolyDP(s.contour, expected, 2.0, true);
    Poly inout = s.contour;
    simplifier.approximate(inout, 2.0, inout);
    EXPECT_EQ(inout, expected);
  }
}

// --------------------------------------------------------------------------------------------
// PolygonFiller

/// One comparison: a parent image of `parent` size (zeros or random), the polygon filled into
/// its `roi` by OpenCV and by PolygonFiller; the whole parents must agree and, outside the ROI,
/// equal the original.
struct FillCase {
  cv::Size parent;
  cv::Rect roi;
  Poly polygon;
  cv::Point offset;
  uint8_t value = 255;
  bool prefill = false;
};

std::string fillDiff(PolygonFiller& filler, const FillCase& c, uint32_t seed) {
  cv::Mat1b original(c.parent, uint8_t{0});
  if (c.prefill) {
    cv::RNG rng(seed);
    rng.fill(original, cv::RNG::UNIFORM, 0, 256);
  }
  cv::Mat1b expected = original.clone(), got = original.clone();
  cv::Mat1b expected_roi = expected(c.roi), got_roi = got(c.roi);
  const cv::Point* pts = c.polygon.data();
  const int n = static_cast<int>(c.polygon.size());
  cv::fillPoly(expected_roi, &pts, &n, 1, cv::Scalar(c.value), cv::LINE_8, 0, c.offset);
  filler.fill(got_roi, c.polygon, c.value, c.offset);
  cv::Mat1b outside(c.parent, uint8_t{255});
  outside(c.roi).setTo(0);
  const int differ = cv::countNonZero(expected != got);
  const int ours_outside = cv::countNonZero((got != original) & outside);
  const int theirs_outside = cv::countNonZero((expected != original) & outside);
  if (differ == 0 && ours_outside == 0 && theirs_outside == 0) return {};
  std::ostringstream s;
  s << differ << " pixels differ, " << ours_outside << " (ours) / " << theirs_outside
    << " (OpenCV) changed outside the ROI; parent " << c.parent << ", roi " << c.roi << ", offset " << c.offset
    << ", prefill " << c.prefill << ", polygon " << str(c.polygon);
  return s.str();
}

// Runs the cases, expecting no difference; reports the first.
void expectSameFills(const std::vector<FillCase>& cases) {
  PolygonFiller filler;
  int mismatches = 0;
  std::string first;
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string d = fillDiff(filler, cases[i], static_cast<uint32_t>(i));
    if (!d.empty() && mismatches++ == 0) first = d;
  }
  EXPECT_EQ(mismatches, 0) << "of " << cases.size() << " fills; first: " << first;
}

TEST(PolygonFiller, ChainCornersOfRandomContoursMatchOpenCV) {
  const std::vector<Sample> samples = randomContours(120, 21);
  ASSERT_GE(samples.size(), 300u);
  std::mt19937 rng(2);
  auto uni = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  std::vector<FillCase> cases;
  for (const Sample& s : samples) {
    const Poly corners = chainCorners(s.contour);
    const cv::Rect full({0, 0}, s.image);
    // The contour image itself, as the label image is painted (zeros, then pre-painted labels).
    cases.push_back({s.image, full, corners, {}, 255, false});
    cases.push_back({s.image, full, corners, {}, static_cast<uint8_t>(uni(1, 254)), true});
    // A ROI around the contour in a larger parent, offset -roi.tl() as the region split does; the
    // margins are sometimes negative, cutting vertices off.
    const cv::Rect box = cv::boundingRect(s.contour);
    const int l = uni(-4, 6), t = uni(-4, 6), r = uni(-4, 6), b = uni(-4, 6);
    cv::Rect roi(box.x - l, box.y - t, std::max(1, box.width + l + r), std::max(1, box.height + t + b));
    const cv::Point shift(-std::min(0, roi.x) + uni(0, 5), -std::min(0, roi.y) + uni(0, 5));
    const cv::Rect in_parent = roi + shift;  // the same ROI, moved so it fits the parent
    const cv::Size parent(in_parent.br().x + uni(0, 5), in_parent.br().y + uni(0, 5));
    // Vertices in parent coordinates = contour + shift; in ROI coordinates = that - in_parent.tl().
    Poly shifted = corners;
    for (cv::Point& p : shifted) p += shift;
    cases.push_back({parent, in_parent, shifted, -in_parent.tl(), 255, uni(0, 1) == 1});
    // Negative offsets into the whole image: the polygon pushed over the top-left border.
    cases.push_back({s.image, full, corners, {-uni(0, s.image.width / 2), -uni(0, s.image.height / 2)}, 200, true});
  }
  expectSameFills(cases);
}

TEST(PolygonFiller, RandomGeneralPolygonsMatchOpenCV) {
  std::mt19937 rng(3);
  auto uni = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  std::vector<FillCase> cases;
  for (int t = 0; t < 4000; ++t) {
    const cv::Size image(uni(1, 320), uni(1, 240));
    Poly p(static_cast<size_t>(uni(3, 12)));
    const int spill = (t % 3) * std::max(image.width, image.height) / 2;  // 0: all inside
    for (cv::Point& q : p) q = {uni(-spill, image.width - 1 + spill), uni(-spill, image.height - 1 + spill)};
    FillCase c{image, cv::Rect({0, 0}, image), p, {}, static_cast<uint8_t>(uni(1, 255)), uni(0, 1) == 1};
    if (t % 4 == 1) c.offset = {-uni(0, image.width), -uni(0, image.height)};
    if (t % 5 == 2) {  // into a ROI of a larger parent
      const cv::Point tl(uni(0, 20), uni(0, 20));
      c.parent = cv::Size(image.width + tl.x + uni(0, 20), image.height + tl.y + uni(0, 20));
      c.roi = cv::Rect(tl, image);
    }
    cases.push_back(std::move(c));
  }
  expectSameFills(cases);
}

TEST(PolygonFiller, DegeneratePolygonsMatchOpenCV) {
  const std::vector<Poly> polygons = {
      {{5, 5}},                                   // one vertex: one pixel
      {{-3, 5}},                                  // ... outside
      {{2, 3}, {17, 11}},                         // two vertices: a line, twice
      {{2, 11}, {17, 3}},
      {{-10, -4}, {25, 30}},                      // ... crossing the image
      {{4, 4}, {4, 4}, {4, 4}},                   // one vertex repeated
      {{1, 1}, {1, 1}, {12, 1}, {12, 1}, {12, 9}, {1, 9}, {1, 9}},  // repeated vertices
      {{0, 0}, {10, 10}, {20, 20}},               // collinear: zero area
      {{3, 2}, {15, 2}, {9, 2}},                  // horizontal only
      {{3, 2}, {3, 15}, {3, 7}},                  // vertical only
      {{0, 0}, {15, 15}, {15, 0}, {0, 15}},       // a bow tie
      {{2, 2}, {18, 2}, {18, 18}, {2, 18}, {2, 2}, {10, 10}},  // a spike back to a vertex
      {{-100000, -100000}, {100000, -99999}, {7, 100000}},     // far outside, covering the image
      {{-100000, 5}, {100000, 6}, {100000, 12}, {-100000, 11}},  // long thin band
      {{0, 0}, {19, 0}, {19, 14}, {0, 14}},       // the image border itself
      {{-1, -1}, {20, -1}, {20, 15}, {-1, 15}},   // just outside the border
  };
  std::vector<FillCase> cases;
  const cv::Size image(20, 15);
  for (const Poly& p : polygons) {
    for (const cv::Point offset : {cv::Point(0, 0), cv::Point(-3, -2), cv::Point(-20, -15)}) {
      for (bool prefill : {false, true}) {
        cases.push_back({image, cv::Rect({0, 0}, image), p, offset, 255, prefill});
        cases.push_back({cv::Size(30, 25), cv::Rect(4, 6, 20, 15), p, offset, 77, prefill});
      }
    }
  }
  expectSameFills(cases);
}

TEST(PolygonFiller, EmptyPolygonOrImagePaintsNothing) {
  // (cv::fillPoly is not called with no vertices: it reads before the vertex array.)
  PolygonFiller filler;
  cv::Mat1b image(10, 10, uint8_t{3});
  filler.fill(image, Poly{}, 255);
  EXPECT_EQ(cv::countNonZero(image != 3), 0);
  cv::Mat1b none;
  filler.fill(none, Poly{{0, 0}, {5, 0}, {0, 5}}, 255);
  EXPECT_TRUE(none.empty());
}

// --------------------------------------------------------------------------------------------
// Warm calls allocate nothing

TEST(PolygonRaster, WarmCallsAllocateNothing) {
  const std::vector<Sample> samples = randomContours(24, 7);
  ASSERT_FALSE(samples.empty());
  const Sample& longest = *std::max_element(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) {
    return a.contour.size() < b.contour.size();
  });
  std::vector<Poly> corners;
  for (const Sample& s : samples) corners.push_back(chainCorners(s.contour));
  cv::Mat1b image(cv::Size(320, 240), uint8_t{0});
  cv::Mat1b roi = image(cv::Rect(10, 10, 200, 150));

  PolygonSimplifier simplifier;
  PolygonFiller filler;
  Poly out;
  out.reserve(longest.contour.size());  // the caller's output capacity (no output is longer)
  // Warm-up, as documented: one call each on the longest input (the chain has more vertices than
  // any chain-corner polygon), into the tallest image.
  simplifier.approximate(longest.contour, 0.0, out);
  filler.fill(image, longest.contour, 1);
  const cv::Point* data = out.data();
  const size_t capacity = out.capacity();
  std::vector<std::vector<double>> eps;  // (computing them allocates)
  for (const Sample& s : samples) eps.push_back(pipelineEpsilons(s.contour));

  long simplify_allocations = 0, fill_allocations = 0, opencv_allocations = 0;
  size_t calls = 0;
  {
    AllocationCounter counter;
    for (size_t i = 0; i < samples.size(); ++i) {
      for (double e : eps[i]) {
        simplifier.approximate(samples[i].contour, e, out);
        ++calls;
      }
    }
    simplify_allocations = counter.count();
  }
  EXPECT_EQ(out.data(), data);  // the output vector kept its storage
  EXPECT_EQ(out.capacity(), capacity);
  {
    AllocationCounter counter;
    for (size_t i = 0; i < samples.size(); ++i) {
      filler.fill(image, corners[i], 200);
      filler.fill(roi, corners[i], 100, {-10, -10});
      filler.fill(image, samples[i].contour, 50);
    }
    fill_allocations = counter.count();
  }
  {
    // The counter sees allocations: the OpenCV calls replaced make some.
    AllocationCounter counter;
    Poly cv_out;
    cv_out.reserve(longest.contour.size());
    cv::approxPolyDP(longest.contour, cv_out, 2.0, true);
    const cv::Point* pts = corners[0].data();
    const int n = static_cast<int>(corners[0].size());
    cv::fillPoly(image, &pts, &n, 1, cv::Scalar(9), cv::LINE_8);
    opencv_allocations = counter.count();
  }
  EXPECT_EQ(simplify_allocations, 0) << "in " << calls << " approximate() calls";
  EXPECT_EQ(fill_allocations, 0) << "in " << 3 * samples.size() << " fill() calls";
  EXPECT_GT(opencv_allocations, 0);
}

TEST(PolygonRaster, ColdCallsSizeTheirBuffersOnce) {
  // The first call on a longer input grows the buffers; the same call again does not.
  const std::vector<Sample> samples = randomContours(12, 9);
  PolygonSimplifier simplifier;
  PolygonFiller filler;
  cv::Mat1b image(cv::Size(320, 240), uint8_t{0});
  Poly out;
  ASSERT_FALSE(samples.empty());
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    long first = 0, second = 0;
    {
      AllocationCounter counter;
      simplifier.approximate(s.contour, 1.0, out);
      filler.fill(image, s.contour, 255);
      first = counter.count();
    }
    {
      AllocationCounter counter;
      simplifier.approximate(s.contour, 1.0, out);
      filler.fill(image, s.contour, 255);
      second = counter.count();
    }
    if (i == 0) {
      EXPECT_GT(first, 0);  // cold: the buffers are sized
    }
    EXPECT_EQ(second, 0) << s.contour.size() << " points";
  }
}

}  // namespace
}  // namespace polygmap::perception
