// DropoutFiller against analytic depth: random dropouts on a tilted plane are filled with the
// plane's depth; a large hole, a gap across a depth step and the image's holes when disabled
// stay as they are; bad parameters and sizes are errors.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "polygmap/core/error.hpp"
#include "polygmap/perception/depth_filter.hpp"

namespace polygmap::perception {
namespace {

constexpr double kF = 230.0, kCx = 160.0, kCy = 120.0;  // 320x240 pinhole (the processing image)

// Depth of the plane n . X = d along the ray of pixel (u, v).
float planeDepth(int u, int v, const double n[3], double d) {
  const double x = (u - kCx) / kF, y = (v - kCy) / kF;
  return static_cast<float>(d / (n[0] * x + n[1] * y + n[2]));
}

struct Image {
  cv::Mat1f depth;
  cv::Mat1b valid;
};

// A plane tilted 50 deg about the camera's x axis (a tread seen obliquely), 1-2 m away.
Image tiltedPlane(int W = 320, int H = 240) {
  const double a = 50.0 * M_PI / 180.0;
  const double n[3] = {0.0, -std::sin(a), std::cos(a)};
  Image im{cv::Mat1f(H, W), cv::Mat1b(H, W, uint8_t(255))};
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) im.depth(v, u) = planeDepth(u, v, n, 1.0);
  return im;
}

void dropAtRandom(Image& im, double p, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int v = 0; v < im.depth.rows; ++v)
    for (int u = 0; u < im.depth.cols; ++u)
      if (U(rng) < p) im.depth(v, u) = 0.0f, im.valid(v, u) = 0;
}

// The same image filled by two fillers (default parameters) configured by `setup_a` / `setup_b`:
// the two results and their fill counts, for the equivalence tests of the fill's fast paths.
struct TwoFills {
  Image a, b;
  int na = 0, nb = 0;
};
template <class SetupA, class SetupB>
TwoFills fillBothWays(const Image& im, SetupA setup_a, SetupB setup_b) {
  TwoFills f{{im.depth.clone(), im.valid.clone()}, {im.depth.clone(), im.valid.clone()}};
  DropoutFiller a(DropoutFillParams{}), b(DropoutFillParams{});
  setup_a(a);
  setup_b(b);
  f.na = a.apply(f.a.depth, f.a.valid);
  f.nb = b.apply(f.b.depth, f.b.valid);
  return f;
}

TEST(DropoutFill, SixtyPercentDropoutsOnAPlaneAreFilledWithThePlanesDepth) {
  const Image truth = tiltedPlane();
  Image im{truth.depth.clone(), truth.valid.clone()};
  dropAtRandom(im, 0.6, 3);
  const int before = cv::countNonZero(im.valid);
  DropoutFiller fill(DropoutFillParams{});
  const int filled = fill.apply(im.depth, im.valid);
  EXPECT_EQ(cv::countNonZero(im.valid), before + filled);
  int inner = 0, inner_valid = 0;
  double worst = 0.0;
  for (int v = 0; v < im.depth.rows; ++v)
    for (int u = 0; u < im.depth.cols; ++u) {
      if (!im.valid(v, u)) continue;
      worst = std::max(worst, static_cast<double>(std::abs(im.depth(v, u) - truth.depth(v, u))));
    }
  for (int v = 4; v < im.depth.rows - 4; ++v)
    for (int u = 4; u < im.depth.cols - 4; ++u) ++inner, inner_valid += im.valid(v, u) != 0;
  EXPECT_GT(static_cast<double>(inner_valid) / inner, 0.98);  // 40 % valid -> > 98 % valid in 2 passes
  // 1/z is exactly affine in (u, v) over a plane: only float rounding is left.
  EXPECT_LT(worst, 2e-5);
}

TEST(DropoutFill, NoisyDropoutsAreFilledWithinTheNoise) {
  const Image truth = tiltedPlane();
  Image im{truth.depth.clone(), truth.valid.clone()};
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  for (int v = 0; v < im.depth.rows; ++v)
    for (int u = 0; u < im.depth.cols; ++u) im.depth(v, u) += noise(rng);
  dropAtRandom(im, 0.6, 4);
  const cv::Mat1b measured = im.valid.clone();
  DropoutFiller fill(DropoutFillParams{});
  ASSERT_GT(fill.apply(im.depth, im.valid), 0);
  double s2 = 0.0;
  int n = 0;
  for (int v = 0; v < im.depth.rows; ++v)
    for (int u = 0; u < im.depth.cols; ++u)
      if (im.valid(v, u) && !measured(v, u)) s2 += std::pow(im.depth(v, u) - truth.depth(v, u), 2), ++n;
  ASSERT_GT(n, 0.5 * im.depth.total());
  // A fill averages ~10 noisy neighbours: well below the 3 mm noise of one measurement.
  EXPECT_LT(std::sqrt(s2 / n), 0.0015);
}

TEST(DropoutFill, DenseAndSparseWindowSumsGiveTheSameFills) {
  // The dense path (separable filters, float) and the per-candidate sums (double), on noisy
  // dropouts plus a depth step (rejections) and a large hole.
  Image im = tiltedPlane();
  std::mt19937 rng(21);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  for (int v = 0; v < im.depth.rows; ++v)
    for (int u = 0; u < im.depth.cols; ++u) im.depth(v, u) += noise(rng) + (u >= 200 ? 0.13f : 0.0f);
  dropAtRandom(im, 0.5, 22);
  im.depth(cv::Rect(40, 40, 30, 30)).setTo(0.0f);
  im.valid(cv::Rect(40, 40, 30, 30)).setTo(0);
  const TwoFills f = fillBothWays(im, [](DropoutFiller& x) { x.setDenseFraction(0.0); },
                                  [](DropoutFiller& x) { x.setDenseFraction(1.0); });
  const Image &dense = f.a, &sparse = f.b;
  const int na = f.na, nb = f.nb;
  ASSERT_GT(na, 10000);
  // The RMS test may flip on a window exactly at the threshold (float vs double sums): a
  // handful of pixels at most.
  EXPECT_LE(std::abs(na - nb), 5);
  EXPECT_LE(cv::countNonZero(dense.valid != sparse.valid), 10);
  double worst = 0.0;
  for (int v = 0; v < im.depth.rows; ++v)
    for (int u = 0; u < im.depth.cols; ++u)
      if (dense.valid(v, u) && sparse.valid(v, u)) worst = std::max(worst, static_cast<double>(std::abs(dense.depth(v, u) - sparse.depth(v, u))));
  EXPECT_LT(worst, 1e-5);
  EXPECT_EQ(cv::countNonZero(dense.valid(cv::Rect(40, 40, 30, 30))), 0);
}

TEST(DropoutFill, VectorisedAndPerPixelCandidateTestsGiveIdenticalFills) {
  // The candidate test on every pixel at once (window counts from four integral-image rows) and
  // pixel by pixel on the invalid ones (clipped windows), on dropouts at several densities, a
  // large hole and the image border: the same candidates, so bit-identical fills.
  for (const double p : {0.02, 0.3, 0.6, 0.85}) {
    Image im = tiltedPlane();
    dropAtRandom(im, p, 31);
    im.depth(cv::Rect(0, 50, 25, 20)).setTo(0.0f);  // a hole on the left border
    im.valid(cv::Rect(0, 50, 25, 20)).setTo(0);
    const TwoFills f = fillBothWays(im, [](DropoutFiller& x) { x.setScanFraction(0.0); },
                                    [](DropoutFiller& x) { x.setScanFraction(1.0); });
    const Image &all = f.a, &each = f.b;
    const int na = f.na, nb = f.nb;
    EXPECT_GT(na, 0) << p;
    EXPECT_EQ(na, nb) << p;
    EXPECT_EQ(cv::countNonZero(all.valid != each.valid), 0) << p;
    EXPECT_EQ(cv::countNonZero(all.depth != each.depth), 0) << p;
  }
}

TEST(DropoutFill, RetestingOnlyNearTheLastFillsGivesIdenticalFills) {
  // After the first pass only the invalid pixels within the radius of its fills are tested again;
  // testing every pixel again gives the same fills. A real sensor's dropouts: scattered small
  // clusters (1-5 px squares, whose insides the first pass cannot reach), with noise, a depth step
  // and a hole; both with the per-candidate sums (the dense/sparse choice follows the candidate
  // count, and the two sums agree to a handful of threshold cases, tested above).
  for (const double density : {0.0005, 0.001, 0.002}) {
    Image im = tiltedPlane();
    std::mt19937 rng(41);
    std::normal_distribution<float> noise(0.0f, 0.002f);
    for (int v = 0; v < im.depth.rows; ++v)
      for (int u = 0; u < im.depth.cols; ++u) im.depth(v, u) += noise(rng) + (u >= 250 ? 0.13f : 0.0f);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    for (int v = 0; v < im.depth.rows; ++v)
      for (int u = 0; u < im.depth.cols; ++u)
        if (U(rng) < density) {
          const cv::Rect r = cv::Rect(u, v, 1 + static_cast<int>(U(rng) * 5), 1 + static_cast<int>(U(rng) * 5)) &
                             cv::Rect(0, 0, im.depth.cols, im.depth.rows);
          im.depth(r).setTo(0.0f);
          im.valid(r).setTo(0);
        }
    im.depth(cv::Rect(100, 100, 30, 20)).setTo(0.0f);
    im.valid(cv::Rect(100, 100, 30, 20)).setTo(0);
    const TwoFills f = fillBothWays(im, [](DropoutFiller& x) { x.setDenseFraction(1.0); },
                                    [](DropoutFiller& x) { x.setDenseFraction(1.0), x.setRetestAll(true); });
    // The first pass alone fills fewer: the second has work.
    Image once{im.depth.clone(), im.valid.clone()};
    DropoutFillParams one;
    one.passes = 1;
    const int n1 = DropoutFiller(one).apply(once.depth, once.valid);
    EXPECT_GT(f.na, n1) << density;
    EXPECT_EQ(f.na, f.nb) << density;
    EXPECT_EQ(cv::countNonZero(f.a.valid != f.b.valid), 0) << density;
    EXPECT_EQ(cv::countNonZero(f.a.depth != f.b.depth), 0) << density;
  }
}

TEST(DropoutFill, ALargeHoleStaysAHole) {
  Image im = tiltedPlane(80, 60);
  const cv::Rect hole(30, 20, 20, 15);
  im.depth(hole).setTo(0.0f);
  im.valid(hole).setTo(0);
  DropoutFiller fill(DropoutFillParams{});
  EXPECT_EQ(fill.apply(im.depth, im.valid), 0);  // its border has valid pixels on one side only
  EXPECT_EQ(cv::countNonZero(im.valid(hole)), 0);
}

TEST(DropoutFill, AGapAcrossADepthStepIsNotBridged) {
  // Near surface at 1.0 m (u < 40), far one at 1.13 m (a 13 cm riser), a column of dropouts at
  // the step and scattered dropouts on both sides.
  cv::Mat1f d(60, 80);
  cv::Mat1b valid(60, 80, uint8_t(255));
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 80; ++u) d(v, u) = u < 40 ? 1.0f : 1.13f;
  Image im{d, valid};
  dropAtRandom(im, 0.3, 5);
  im.depth.col(40).setTo(0.0f);
  im.valid.col(40).setTo(0);
  DropoutFiller fill(DropoutFillParams{});
  fill.apply(im.depth, im.valid);
  for (int v = 0; v < 60; ++v) {
    EXPECT_EQ(im.valid(v, 40), 0) << v;
    for (int u = 0; u < 80; ++u) {
      if (!im.valid(v, u)) continue;
      // No mixed depth anywhere: every value is one of the two surfaces'.
      ASSERT_NEAR(im.depth(v, u), u < 40 ? 1.0f : 1.13f, 1e-4f) << u << "," << v;
    }
  }
}

TEST(DropoutFill, DisabledChangesNothing) {
  Image im = tiltedPlane(40, 30);
  dropAtRandom(im, 0.5, 6);
  const cv::Mat1f d0 = im.depth.clone();
  const cv::Mat1b v0 = im.valid.clone();
  DropoutFillParams p;
  p.enabled = false;
  DropoutFiller fill(p);
  EXPECT_EQ(fill.apply(im.depth, im.valid), 0);
  EXPECT_EQ(cv::countNonZero(im.valid != v0), 0);
  EXPECT_EQ(cv::countNonZero(im.depth != d0), 0);
}

TEST(DropoutFill, BadParametersAndSizesAreErrors) {
  DropoutFillParams p;
  p.radius = 0;
  EXPECT_THROW(DropoutFiller{p}, InputError);
  p = DropoutFillParams{};
  p.min_neighbours = 2;
  EXPECT_THROW(DropoutFiller{p}, InputError);
  p = DropoutFillParams{};
  p.passes = 0;
  EXPECT_THROW(DropoutFiller{p}, InputError);
  DropoutFiller fill(DropoutFillParams{});
  cv::Mat1f d(10, 10, 1.0f);
  cv::Mat1b v(10, 9, uint8_t(255));
  try {
    fill.apply(d, v);
    FAIL() << "no error for mismatched sizes";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("10x10"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace polygmap::perception
