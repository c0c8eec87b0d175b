// Unit tests of each perception stage against analytic results: validity mask, Perona-Malik
// diffusion (against a plain double-precision implementation of the paper's formula), the
// normal map, contours, RANSAC, and the config rules.
#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "io/config.hpp"
#include "polygmap/core/error.hpp"
#include "polygmap/perception/contour_extractor.hpp"
#include "polygmap/perception/depth_filter.hpp"
#include "polygmap/perception/normal_map.hpp"
#include "polygmap/perception/plane_fitter.hpp"

namespace polygmap::perception {
namespace {

TEST(Validity, ZeroNanInfAndOutOfRangeAreInvalid) {
  cv::Mat1f d(1, 7);
  d << 0.0f, NAN, INFINITY, 0.1f, 5.0f, 1.0f, 0.25f;
  cv::Mat1b m;
  ValidityParams p;  // [0.25, 4]
  EXPECT_EQ(computeValidityMask(d, p, m), 2);
  const uint8_t expect[7] = {0, 0, 0, 0, 0, 255, 255};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(m(0, i), expect[i]) << i;
}

TEST(Validity, BlockMeanTakesTheNearSurfaceAtAJump) {
  cv::Mat1f d(2, 4);
  d << 1.0f, 1.2f, 2.0f, 0.0f,  //
      1.1f, 3.0f, 0.0f, 0.0f;
  cv::Mat1f out;
  cv::Mat1b v;
  ValidityParams p;
  EXPECT_EQ(downsampleValid(d, p, 2, 0.0335f, out, v), 5);
  ASSERT_EQ(out.cols, 2);
  EXPECT_EQ(v(0, 0), 255);
  EXPECT_FLOAT_EQ(out(0, 0), 1.0f);  // 1.2, 1.1, 3.0 are > 33.5 mm behind 1.0
  EXPECT_EQ(v(0, 1), 0);             // 1 valid of 4
}

TEST(Diffusion, FastExpMatchesStdExp) {
  // Relative error: ~float epsilon where conductances matter (t < 10), and limited by the float
  // rounding of the argument itself (t ulp * t) up to t = 86.
  double worst_small = 0.0, worst = 0.0;
  for (float t = 0.0f; t < 86.0f; t += 0.001f) {
    const double ref = std::exp(-static_cast<double>(t));
    const double e = std::abs(fastExpNeg(t) - ref) / ref;
    worst = std::max(worst, e);
    if (t < 10.0f) worst_small = std::max(worst_small, e);
  }
  EXPECT_LT(worst_small, 1e-6);
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(fastExpNeg(1e6f), 0.0f);
  EXPECT_LT(fastExpNeg(1e6f), 1e-37f);
}

TEST(Diffusion, SeriesExpMatchesStdExpWhereItIsUsed) {
  // The series replaces fastExpNeg on runs of edges with s <= 0.5: it must be as accurate there.
  double worst = 0.0;
  for (float s = 0.0f; s <= 0.5f; s += 1e-5f) {
    const double ref = std::exp(-static_cast<double>(s));
    worst = std::max(worst, std::abs(seriesExpNeg(s) - ref) / ref);
  }
  EXPECT_LT(worst, 3e-7);  // float rounding of 8 FMAs; the truncation is < 1e-8
}

// The paper's update written out directly, in double: every pixel gathers its 4 neighbour
// differences from the previous iterate; invalid pixels are skipped and never used.
cv::Mat1d referenceDiffusion(const cv::Mat1f& in, const cv::Mat1b& valid, int iters, double kappa, double lambda,
                             bool exp_c) {
  cv::Mat1d I;
  in.convertTo(I, CV_64F);
  for (int it = 0; it < iters; ++it) {
    cv::Mat1d next = I.clone();
    for (int v = 0; v < I.rows; ++v) {
      for (int u = 0; u < I.cols; ++u) {
        if (!valid(v, u)) continue;
        double sum = 0.0;
        const int du[4] = {0, 0, 1, -1}, dv[4] = {-1, 1, 0, 0};
        for (int k = 0; k < 4; ++k) {
          const int uu = u + du[k], vv = v + dv[k];
          if (uu < 0 || vv < 0 || uu >= I.cols || vv >= I.rows || !valid(vv, uu)) continue;
          const double g = I(vv, uu) - I(v, u);
          const double c = exp_c ? std::exp(-(g / kappa) * (g / kappa)) : 1.0 / (1.0 + (g / kappa) * (g / kappa));
          sum += c * g;
        }
        next(v, u) = I(v, u) + lambda * sum;
      }
    }
    I = next;
  }
  return I;
}

// W >= 64 takes the exp conductance's chunked path (series inside surfaces, full exp at the step
// and at the last, overlapping chunk); narrower rows the full exp only.
void expectEquivalent(const std::string& conductance, int W = 37, int H = 29) {
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  cv::Mat1f d(H, W);
  cv::Mat1b valid(H, W);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      // A slanted plane, a 5 cm step (an edge kappa must keep), noise and 10% holes.
      d(v, u) = 1.0f + 0.002f * u + (v > H / 2 ? 0.05f : 0.0f) + (u > 100 ? 0.05f : 0.0f) + noise(rng);
      valid(v, u) = uni(rng) < 0.1f ? 0 : 255;
      if (!valid(v, u)) d(v, u) = (u % 2) ? NAN : 0.0f;
    }
  }
  DiffusionParams p;
  p.conductance = conductance;
  AnisotropicDiffusion diff(p);
  const cv::Mat1d ref = referenceDiffusion(d, valid, p.num_iter, p.kappaMetres(), p.gamma, conductance == "exp");
  cv::Mat1f out = d.clone();
  diff.apply(out, valid, p.num_iter);
  double worst = 0.0;
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      if (!valid(v, u)) {
        EXPECT_EQ(out(v, u), 0.0f);
        continue;
      }
      worst = std::max(worst, std::abs(out(v, u) - ref(v, u)));
    }
  }
  EXPECT_LT(worst, 2e-6) << conductance;  // float vs double over 60 iterations: sub-micrometre
}

TEST(Diffusion, FluxFormMatchesThePapersFormulaExp) { expectEquivalent("exp"); }
TEST(Diffusion, FluxFormMatchesThePapersFormulaRational) { expectEquivalent("rational"); }
TEST(Diffusion, ChunkedSeriesPathMatchesThePapersFormulaExp) { expectEquivalent("exp", 150, 21); }

TEST(Diffusion, BandsOnThreadsGiveTheSameImageBitForBit) {
  // Each band iterated on its own copy with num_iter rows of its neighbours (a trapezoid of
  // exact rows): the whole image's result, for 2-5 bands, both conductances, with holes and steps.
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> U(0.0f, 1.0f);
  for (const char* conductance : {"exp", "rational"}) {
    for (const int threads : {2, 3, 5}) {
      for (const int iters : {1, 7, 15}) {
        const int W = 150, H = 4 * iters * threads + 13;
        cv::Mat1f depth(H, W);
        cv::Mat1b valid(H, W, uint8_t(255));
        for (int y = 0; y < H; ++y)
          for (int x = 0; x < W; ++x) {
            depth(y, x) = 1.5f + 0.002f * static_cast<float>(y) + (x > 90 ? 0.12f : 0.0f) + 0.004f * U(rng);
            if (U(rng) < 0.05f) valid(y, x) = 0, depth(y, x) = U(rng) < 0.5f ? 0.0f : NAN;
          }
        DiffusionParams p;
        p.conductance = conductance;
        AnisotropicDiffusion one(p), many(p);
        cv::Mat1f a = depth.clone(), b = depth.clone();
        one.apply(a, valid, iters);
        WorkerPool pool(threads);
        for (int rep = 0; rep < 2; ++rep) {
          b = depth.clone();
          many.apply(b, valid, iters, pool);
          ASSERT_EQ(a.size(), b.size());
          EXPECT_EQ(std::memcmp(a.data, b.data, a.total() * sizeof(float)), 0)
              << conductance << ", " << threads << " threads, " << iters << " iterations";
        }
      }
    }
  }
}

TEST(Diffusion, HolesDoNotSmearIntoValidDepth) {
  cv::Mat1f d(20, 20, 2.0f);
  cv::Mat1b valid(20, 20, uint8_t(255));
  d(cv::Rect(5, 5, 6, 6)).setTo(0.0f);
  valid(cv::Rect(5, 5, 6, 6)).setTo(0);
  d(12, 12) = NAN;
  valid(12, 12) = 0;
  DiffusionParams p;
  AnisotropicDiffusion diff(p);
  diff.apply(d, valid, 60);
  for (int v = 0; v < 20; ++v)
    for (int u = 0; u < 20; ++u) EXPECT_EQ(d(v, u), valid(v, u) ? 2.0f : 0.0f) << u << "," << v;
}

TEST(Diffusion, SmoothsNoiseAndKeepsSteps) {
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  cv::Mat1f d(60, 60);
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 60; ++u) d(v, u) = (u < 30 ? 1.0f : 1.2f) + noise(rng);
  cv::Mat1b valid(60, 60, uint8_t(255));
  AnisotropicDiffusion diff(DiffusionParams{});
  diff.apply(d, valid, 60);
  double s2 = 0;
  int n = 0;
  for (int v = 10; v < 50; ++v)
    for (int u = 5; u < 25; ++u) s2 += (d(v, u) - 1.0) * (d(v, u) - 1.0), ++n;
  EXPECT_LT(std::sqrt(s2 / n), 0.0005);   // noise sigma 2 mm -> well below 0.5 mm
  EXPECT_NEAR(d(30, 29), 1.0f, 0.002f);  // the 20 cm step survives (20 cm >> kappa = 33.5 mm)
  EXPECT_NEAR(d(30, 30), 1.2f, 0.002f);
}

TEST(Diffusion, UnstableLambdaIsAConfigError) {
  DiffusionParams p;
  p.gamma = 0.3;
  EXPECT_THROW(AnisotropicDiffusion{p}, InputError);
  p.gamma = 0.25;
  EXPECT_NO_THROW(AnisotropicDiffusion{p});
  Config cfg;
  EXPECT_THROW(applyConfigYaml(cfg, YAML::Load("perception: {diffusion: {gamma: 0.3}}"), "test.yaml"), InputError);
  try {
    applyConfigYaml(cfg, YAML::Load("perception: {diffusion: {gamma: 0.26}}"), "test.yaml");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gamma"), std::string::npos) << e.what();
  }
  EXPECT_THROW(applyConfigYaml(cfg, YAML::Load("perception: {diffusion: {conductance: gauss}}"), "t"), InputError);
}

TEST(NormalMap, TiltedPlaneGivesItsNormalTowardsTheCamera) {
  CameraIntrinsics K;
  K.width = 64, K.height = 48, K.fx = K.fy = 50, K.cx = 31.5, K.cy = 23.5;
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.7, -0.5).normalized();  // towards the camera
  const double dplane = -1.0;                                               // n . p = d
  cv::Mat1f depth(K.height, K.width);
  cv::Mat1b valid(K.height, K.width, uint8_t(255));
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) depth(v, u) = static_cast<float>(dplane / n.dot(K.ray(u, v)));
  valid(10, 10) = 0;
  cv::Mat3f normals;
  cv::Mat1b nv;
  const int count = NormalMap::compute(depth, valid, K, normals, nv);
  EXPECT_EQ(count, (K.width - 1) * (K.height - 1) - 3);  // (10,10) and the two pixels that need it
  EXPECT_EQ(nv(10, 10), 0);
  EXPECT_EQ(nv(10, 9), 0);
  EXPECT_EQ(nv(9, 10), 0);
  EXPECT_EQ(nv(K.height - 1, 5), 0);
  EXPECT_EQ(nv(5, K.width - 1), 0);
  for (int v = 0; v + 1 < K.height; ++v) {
    for (int u = 0; u + 1 < K.width; ++u) {
      if (!nv(v, u)) continue;
      const cv::Vec3f m = normals(v, u);
      EXPECT_NEAR(m[0], n.x(), 2e-4);
      EXPECT_NEAR(m[1], n.y(), 2e-4);
      EXPECT_NEAR(m[2], n.z(), 2e-4);
    }
  }
  EXPECT_THROW(NormalMap::compute(depth, valid, CameraIntrinsics{}, normals, nv), InputError);
  cv::Mat3b colour;
  NormalMap::toColour(normals, colour);
  EXPECT_EQ(colour(10, 10), cv::Vec3b(127, 127, 127));
  EXPECT_EQ(colour(0, 0)[1], static_cast<uint8_t>((n.y() + 1) * 127.5));
}

namespace {
// A 320 x 240 image of the background colour with `rects` painted on it in their colours; its
// regions, every normal valid.
std::vector<ImageRegion> regionsOf(const std::vector<std::pair<cv::Rect, cv::Vec3b>>& rects, const ContourParams& p = {}) {
  cv::Mat3b img(240, 320, cv::Vec3b(127, 40, 40));
  for (const auto& [r, c] : rects) img(r).setTo(c);
  ContourExtractor ex(p);
  std::vector<ImageRegion> regions;
  ex.extract(img, cv::Mat1b(240, 320, uint8_t(255)), regions);
  return regions;
}
}  // namespace

TEST(Contours, FindsEnclosedRegionsIncludingBorderOnes) {
  // Three flat-colour regions: two rectangles and the background, which touches the border.
  const auto regions = regionsOf({{cv::Rect(40, 40, 120, 80), cv::Vec3b(230, 127, 127)},
                                  {cv::Rect(180, 120, 100, 90), cv::Vec3b(20, 200, 127)}});
  ASSERT_EQ(regions.size(), 3u);
  // Sorted by area: the background (whole image), then the two rectangles.
  EXPECT_GT(regions[0].area_px, 0.8 * 320 * 240);
  EXPECT_NEAR(regions[1].area_px, 120 * 80, 0.08 * 120 * 80);
  EXPECT_NEAR(regions[2].area_px, 100 * 90, 0.08 * 100 * 90);
  for (int i = 1; i < 3; ++i) {
    EXPECT_EQ(regions[i].polygon.size(), 4u);
    EXPECT_EQ(regions[i].refined.size(), 4u);
  }
  const ContourExtractor ex(ContourParams{});
  EXPECT_EQ(ex.closingKernelFor({320, 240}), 7);
  EXPECT_DOUBLE_EQ(ex.minAreaFor({320, 240}), 250.0);  // 1000 px at 640x480, a quarter at half resolution
}

TEST(Contours, AnEdgeReachingTheImageBorderSeparatesItsRegionsThere) {
  // Two halves of different colour: the edge between them runs from the top border to the
  // bottom one, so they are two regions. The closing must not erase the edge near the border
  // (an erosion that takes the outside as 0 removes every edge pixel within half the kernel of
  // the border, and the regions then joined through that gap under the 1-px frame: the top
  // tread of stairs_10, cut by the image's top border, merged into the floor beside the flight).
  // Also a strip along the top border, 8 px tall (under the closing kernel's 7 at 320 x 240).
  ContourParams p;
  p.min_area = 1000.0;  // at 640 x 480: 250 px at 320 x 240, so the strip (~380 px inside its edges) counts
  const auto regions = regionsOf({{cv::Rect(160, 0, 160, 240), cv::Vec3b(230, 127, 127)},
                                  {cv::Rect(60, 0, 80, 8), cv::Vec3b(20, 200, 127)}}, p);
  ASSERT_EQ(regions.size(), 3u);
  EXPECT_NEAR(regions[0].area_px, 160 * 240, 0.06 * 160 * 240);
  EXPECT_NEAR(regions[1].area_px, 160 * 240 - 80 * 8, 0.06 * 160 * 240);
  EXPECT_GT(regions[2].area_px, 0.4 * 80 * 8);
  EXPECT_LT(regions[2].area_px, 80 * 8);
}

TEST(Contours, AThinStripKeepsItsShapeWhenSimplified) {
  // A tread cut by the image border is a strip a few times epsilon (2 % of the perimeter) thick,
  // tapering where the border cuts it at an angle: the reference's single Douglas-Peucker pass
  // cuts a whole corner off it (the premise, asserted), the area-checked one keeps its four
  // corners and its area.
  cv::Mat1b strip(60, 240, uint8_t(0));
  const std::vector<cv::Point> quad{{20, 10}, {220, 10}, {220, 26}, {20, 16}};
  cv::fillConvexPoly(strip, quad, 255);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(strip, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  ASSERT_EQ(contours.size(), 1u);
  const double area = cv::contourArea(contours[0]);
  ContourParams p;
  std::vector<cv::Point> poly;
  std::vector<cv::Point2f> refined;
  p.approx_area_tolerance = 1.0;  // off: the reference's rule alone
  ASSERT_EQ(simplifyContour(contours[0], area, p, poly, refined), SimplifyStatus::Ok);
  EXPECT_EQ(poly.size(), 3u);
  EXPECT_LT(cv::contourArea(poly), (1.0 - ContourParams{}.approx_area_tolerance) * area);  // a corner lost
  p = ContourParams{};  // the default tolerance, 25 % of the area
  ASSERT_EQ(simplifyContour(contours[0], area, p, poly, refined), SimplifyStatus::Ok);
  EXPECT_EQ(poly.size(), 4u);
  EXPECT_NEAR(cv::contourArea(poly), area, 0.05 * area);
  // Every corner of the strip within 1.5 px of a refined vertex (the contour runs through the
  // outer pixel centres, so up to a pixel off the drawn corner).
  for (const cv::Point& c : quad) {
    double best = 1e9;
    for (const cv::Point2f& q : refined) best = std::min(best, std::hypot(double(q.x - c.x), double(q.y - c.y)));
    EXPECT_LT(best, 1.5) << c;
  }
  // A sliver that the first pass reduces below 3 vertices is still dropped, as the reference drops it.
  cv::Mat1b sliver(60, 240, uint8_t(0));
  sliver.row(30).colRange(20, 220).setTo(255);
  cv::findContours(sliver, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  ASSERT_EQ(contours.size(), 1u);
  EXPECT_EQ(simplifyContour(contours[0], cv::contourArea(contours[0]), p, poly, refined), SimplifyStatus::Degenerate);
}

TEST(Contours, SmallRegionsAreDropped) {
  // The pixel floor (min_area 1000 px at 640x480: 250 px here) drops a 14 x 14 square (its region
  // inside the edges ~150 px) and keeps a 30 x 30 one; with the reference's 5000 px (1250 here)
  // the 30 x 30 square is dropped too.
  const auto regions = regionsOf({{cv::Rect(40, 40, 30, 30), cv::Vec3b(230, 127, 127)},
                                  {cv::Rect(200, 150, 14, 14), cv::Vec3b(20, 200, 127)}});
  ASSERT_EQ(regions.size(), 2u);  // the background and the 30 x 30 square
  EXPECT_NEAR(regions[1].area_px, 900.0, 0.2 * 900.0);
  ContourParams reference;
  reference.min_area = 5000.0;
  EXPECT_EQ(regionsOf({{cv::Rect(40, 40, 30, 30), cv::Vec3b(230, 127, 127)}}, reference).size(), 1u);
}

TEST(Contours, ChainCornersFillTheSamePixelsAsTheWholeChain) {
  // Random blobs (unions of discs and rotated boxes: all 8 step directions, holes, spurs one
  // pixel wide): every contour of every level, filled from its corners and from every chain
  // point, paints bit-identical images, with far fewer vertices.
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> X(0, 159), Y(0, 119), R(2, 25);
  std::uniform_real_distribution<float> A(0.0f, 180.0f);
  size_t chain_pts = 0, corner_pts = 0, contours_seen = 0;
  for (int trial = 0; trial < 40; ++trial) {
    cv::Mat1b blob(120, 160, uint8_t(0));
    for (int k = 0; k < 6; ++k) {
      if (k % 2) {
        cv::circle(blob, {X(rng), Y(rng)}, R(rng), 255, cv::FILLED);
      } else {
        cv::Point2f c[4];
        cv::RotatedRect({static_cast<float>(X(rng)), static_cast<float>(Y(rng))},
                        {static_cast<float>(R(rng) * 2), static_cast<float>(R(rng) / 2 + 1)}, A(rng)).points(c);
        std::vector<cv::Point> q(c, c + 4);
        cv::fillConvexPoly(blob, q, 0);  // cut, so holes and thin parts appear
        for (auto& p : q) p += cv::Point(R(rng), R(rng));
        cv::fillConvexPoly(blob, q, 255);
      }
    }
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(blob, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
    std::vector<cv::Point> corners;
    for (const auto& c : contours) {
      chainCorners(c, corners);
      cv::Mat1b a(120, 160, uint8_t(0)), b(120, 160, uint8_t(0));
      const cv::Point* pa = c.data();
      const cv::Point* pb = corners.data();
      const int na = static_cast<int>(c.size()), nb = static_cast<int>(corners.size());
      cv::fillPoly(a, &pa, &na, 1, cv::Scalar(255), cv::LINE_8);
      cv::fillPoly(b, &pb, &nb, 1, cv::Scalar(255), cv::LINE_8);
      ASSERT_EQ(cv::countNonZero(a != b), 0) << "trial " << trial << ", a contour of " << c.size() << " points";
      chain_pts += c.size(), corner_pts += corners.size(), ++contours_seen;
    }
  }
  EXPECT_GT(contours_seen, 80u);
  EXPECT_LT(corner_pts * 3, chain_pts * 2);  // fewer edges (discs and slanted boxes: ~half; a tread's near-horizontal edges: far fewer)
}

TEST(Ransac, FitsPlaneWithOutliersAndRefusesTooMany) {
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  std::uniform_real_distribution<float> uni(-1.0f, 1.0f);
  const Eigen::Vector3f n = Eigen::Vector3f(0.1f, -0.8f, -0.5f).normalized();
  const float d = -0.9f;
  auto make = [&](double outlier_frac) {
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < 5000; ++i) {
      Eigen::Vector3f p(uni(rng), uni(rng), 0.0f);
      p.z() = (d - n.x() * p.x() - n.y() * p.y()) / n.z();
      p += n * noise(rng);
      if (i < outlier_frac * 5000) p += n * (0.05f + 0.1f * std::abs(uni(rng)));
      pts.push_back(p);
    }
    return pts;
  };
  RansacParams rp;
  const RansacPlaneFitter fitter(rp);
  const PlaneFit ok = fitter.fit(make(0.03), 1);
  ASSERT_TRUE(ok.ok) << ok.reason;
  EXPECT_GT(ok.normal.dot(n.cast<double>()), std::cos(0.2 * M_PI / 180));
  EXPECT_NEAR(ok.d, d, 0.001);
  EXPECT_NEAR(ok.inlier_ratio, 0.97, 0.01);
  EXPECT_NEAR(ok.rms, 0.002, 0.0005);
  const PlaneFit bad = fitter.fit(make(0.2), 1);
  EXPECT_FALSE(bad.ok);
  EXPECT_FALSE(fitter.fit(std::vector<Eigen::Vector3f>(10, Eigen::Vector3f(0, 0, 1)), 1).ok);
}


// A floor 1.8-2.5 m away seen by a camera 1.5x noisier than the configured model (the suite's
// noisiest): its axial noise alone puts ~15% of the points outside the 1 cm band. The reference's
// test (outlier_sigmas 0) refuses it; the noise-aware test keeps it, with the plane still fitted
// on the band's inliers. The same floor with 10% of its points on a tread 8 cm (the lowest rise)
// higher is still refused.
TEST(Ransac, AFarFloorsNoiseIsNotAnOutlierButAnotherTreadIs) {
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Eigen::Vector3d n = Eigen::Vector3d(0.0, -0.8, -0.6);  // towards the camera, unit
  const double d = -1.5;
  RansacParams rp;
  ASSERT_GT(rp.outlier_sigmas, 0.0);
  auto make = [&](double other_frac) {
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < 6000; ++i) {
      const Eigen::Vector3d r(-0.4 + 0.8 * uni(rng), 0.3 * uni(rng), 1.0);  // ray with unit z
      const double dd = i < other_frac * 6000 ? d - 0.08 : d;                 // 8 cm nearer the camera
      double z = dd / n.dot(r);
      z += 1.5 * (rp.noise_sigma_a + rp.noise_sigma_b * z * z) * gauss(rng);
      pts.push_back((z * r).cast<float>());
    }
    return pts;
  };
  const std::vector<Eigen::Vector3f> floor = make(0.0);
  RansacParams band_only = rp;
  band_only.outlier_sigmas = 0.0;
  const PlaneFit refused = RansacPlaneFitter(band_only).fit(floor, 3);
  EXPECT_FALSE(refused.ok);
  EXPECT_LT(refused.inlier_ratio, 0.9);  // the noise alone, not a bad hypothesis
  const PlaneFit kept = RansacPlaneFitter(rp).fit(floor, 3);
  ASSERT_TRUE(kept.ok) << kept.reason;
  EXPECT_NEAR(kept.inlier_ratio, refused.inlier_ratio, 1e-9);  // the inliers are the band's
  EXPECT_GT(kept.normal.dot(n), std::cos(0.5 * M_PI / 180));
  for (double y : {0.0, 0.15, 0.3}) {  // the fitted plane within 2 mm of the floor over the region
    for (double x : {-0.4, 0.0, 0.4}) {
      const Eigen::Vector3d r(x, y, 1.0);
      const Eigen::Vector3d on_floor = d / n.dot(r) * r;
      EXPECT_LT(std::abs(kept.normal.dot(on_floor) - kept.d), 0.002) << on_floor.transpose();
    }
  }
  const PlaneFit two = RansacPlaneFitter(rp).fit(make(0.10), 3);
  EXPECT_TRUE(two.has_plane);
  EXPECT_FALSE(two.ok);
}

}  // namespace
}  // namespace polygmap::perception
