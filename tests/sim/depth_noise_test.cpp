// Each term of the depth sensor model, alone, against its setting (measured statistics within
// 10%), plus the off switches, determinism and input checks. Synthetic images: no rendering.
#include <gtest/gtest.h>

#include "tests/sim/sample_stats.hpp"

#include <cmath>
#include <set>
#include <vector>

#include <opencv2/core.hpp>

#include "polygmap/core/error.hpp"
#include "sim/depth_noise.hpp"

namespace polygmap::sim {
namespace {

/// Every term off: each test switches on the one it measures.
DepthNoiseParams allOff() {
  DepthNoiseParams p;
  p.enabled = true;
  p.sigma_a = p.sigma_b = 0.0;
  p.quantization = 0.0;
  p.flying_pixel_prob = 0.0;
  p.dark_dropout_prob = p.glossy_dropout_prob = 0.0;
  p.jitter_rot_deg = p.jitter_trans = 0.0;
  return p;
}

DepthImage flat(int w, int h, float z) {
  DepthImage d;
  d.depth = cv::Mat1f(h, w, z);
  return d;
}

using test::stddev;

TEST(DepthNoise, GaussianSigmaFollowsAPlusBZSquaredAtTwoDepths) {
  DepthNoiseParams p = allOff();
  p.sigma_a = 0.001;
  p.sigma_b = 0.0012;
  DepthNoiseModel model(p, 7);
  for (float z0 : {1.0f, 3.0f}) {
    DepthImage d = flat(320, 240, z0);
    model.apply(d, {}, {});
    std::vector<double> err;
    for (float z : d.depth) err.push_back(z - z0);
    const double expected = 0.001 + 0.0012 * z0 * z0;
    EXPECT_NEAR(stddev(err), expected, 0.1 * expected) << "z = " << z0;
    EXPECT_NEAR(model.sigmaAt(z0), expected, 1e-12);
    double mean = 0;
    for (double e : err) mean += e;
    EXPECT_NEAR(mean / err.size(), 0.0, 0.1 * expected);  // unbiased
  }
}

TEST(DepthNoise, QuantisationStep) {
  DepthNoiseParams p = allOff();
  p.quantization = 0.004;
  DepthNoiseModel model(p, 1);
  // A ramp of depths, finely spaced compared with the step.
  DepthImage d;
  d.depth.create(100, 400);
  for (int v = 0; v < 100; ++v)
    for (int u = 0; u < 400; ++u) d.depth(v, u) = 0.5f + 1e-5f * (v * 400 + u) * 0.731f;
  const cv::Mat1f exact = d.depth.clone();
  model.apply(d, {}, {});
  std::set<long> levels;
  std::vector<double> err;
  for (int v = 0; v < 100; ++v)
    for (int u = 0; u < 400; ++u) {
      const double z = d.depth(v, u), k = z / 0.004;
      EXPECT_NEAR(k, std::round(k), 1e-3);
      levels.insert(std::lround(k));
      err.push_back(z - exact(v, u));
    }
  // Consecutive output levels are one step apart: the step measured from the level spacing.
  const double span = (*levels.rbegin() - *levels.begin()) * 0.004;
  const double measured_step = span / (levels.size() - 1);
  EXPECT_NEAR(measured_step, 0.004, 0.1 * 0.004);
  // Rounding error is uniform in [-q/2, q/2]: sigma q / sqrt(12).
  EXPECT_NEAR(stddev(err), 0.004 / std::sqrt(12.0), 0.1 * 0.004 / std::sqrt(12.0));
  for (double e : err) EXPECT_LE(std::abs(e), 0.002 + 1e-6);
}

TEST(DepthNoise, DropoutsOnDarkAndGlossySurfaces) {
  DepthNoiseParams p = allOff();
  p.dark_dropout_prob = 0.6;
  p.glossy_dropout_prob = 0.15;
  DepthNoiseModel model(p, 3);
  DepthImage d = flat(300, 300, 1.5f);
  cv::Mat1i labels(300, 300, 0);
  labels.rowRange(0, 100).setTo(1);    // matte
  labels.rowRange(100, 200).setTo(2);  // dark
  labels.rowRange(200, 280).setTo(3);  // glossy; rows 280.. unlabelled (0)
  std::vector<Surface> surfaces(3);
  surfaces[0].id = 1;
  surfaces[1].id = 2;
  surfaces[1].material = SurfaceMaterial::Dark;
  surfaces[2].id = 3;
  surfaces[2].material = SurfaceMaterial::Glossy;
  model.apply(d, labels, surfaces);
  auto dropRate = [&](int r0, int r1) {
    return 1.0 - cv::countNonZero(d.depth.rowRange(r0, r1)) / double((r1 - r0) * 300);
  };
  EXPECT_EQ(dropRate(0, 100), 0.0);
  EXPECT_NEAR(dropRate(100, 200), 0.6, 0.06);
  EXPECT_NEAR(dropRate(200, 280), 0.15, 0.015);
  EXPECT_EQ(dropRate(280, 300), 0.0);
  // Surviving pixels are untouched (no other term is on).
  for (float z : d.depth) EXPECT_TRUE(z == 0.0f || z == 1.5f);
}

TEST(DepthNoise, FlyingPixelsAtDepthDiscontinuities) {
  DepthNoiseParams p = allOff();
  p.flying_pixel_prob = 0.5;
  p.discontinuity = 0.04;
  DepthNoiseModel model(p, 11);
  // Vertical stripes 1.0 m / 1.6 m, 16 px wide: every stripe border is a synthetic edge; a
  // 2 cm step (below the threshold) inside each near stripe is not.
  DepthImage d;
  d.depth.create(200, 320);
  for (int v = 0; v < 200; ++v)
    for (int u = 0; u < 320; ++u) d.depth(v, u) = ((u / 16) % 2) ? 1.6f : (u % 16 < 8 ? 1.0f : 1.02f);
  const cv::Mat1f exact = d.depth.clone();
  model.apply(d, {}, {});
  int edge = 0, flying = 0, changed_elsewhere = 0;
  for (int v = 0; v < 200; ++v)
    for (int u = 0; u < 320; ++u) {
      const bool at_edge = (u % 16 == 0 && u > 0) || (u % 16 == 15 && u < 319);
      const float z0 = exact(v, u), z = d.depth(v, u);
      if (at_edge) {
        ++edge;
        if (z != z0) {
          ++flying;
          // Mixed depth between the two sides.
          EXPECT_GE(z, 1.0f);
          EXPECT_LE(z, 1.6f);
        }
      } else if (z != z0) {
        ++changed_elsewhere;
      }
    }
  EXPECT_EQ(changed_elsewhere, 0);
  ASSERT_GT(edge, 3000);
  EXPECT_NEAR(flying / double(edge), 0.5, 0.05);
}

TEST(DepthNoise, JitterSigmaPerAxis) {
  DepthNoiseParams p = allOff();
  p.jitter_rot_deg = 0.15;
  p.jitter_trans = 0.002;
  DepthNoiseModel model(p, 5);
  std::vector<std::vector<double>> rot(3), trans(3);
  for (int i = 0; i < 20000; ++i) {
    const Pose j = model.jitter();
    const Eigen::Vector3d w = so3Log(j.R()) * 180.0 / M_PI;
    for (int a = 0; a < 3; ++a) rot[a].push_back(w[a]), trans[a].push_back(j.translation[a]);
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(stddev(rot[a]), 0.15, 0.015) << "axis " << a;
    EXPECT_NEAR(stddev(trans[a]), 0.002, 0.0002) << "axis " << a;
  }
}

TEST(DepthNoise, RangeLimitsAndInvalidInputStayInvalid) {
  DepthNoiseParams p = allOff();
  p.sigma_a = 0.05;  // large noise pushes pixels across both limits
  DepthNoiseModel model(p, 2);
  DepthImage d = flat(200, 100, 1.0f);
  d.depth.colRange(0, 20).setTo(0.0f);
  d.depth.colRange(20, 40).setTo(NAN);
  model.apply(d, {}, {}, 0.98f, 1.02f);
  int zeros_inside = 0;
  for (int v = 0; v < 100; ++v)
    for (int u = 0; u < 200; ++u) {
      const float z = d.depth(v, u);
      if (u < 40) EXPECT_EQ(z, 0.0f);
      else if (z == 0.0f) ++zeros_inside;
      else EXPECT_TRUE(z >= 0.98f && z <= 1.02f) << z;
    }
  // P(|N(0, 0.05)| > 0.02) = 0.689
  EXPECT_NEAR(zeros_inside / (100.0 * 160.0), 0.689, 0.07);
}

TEST(DepthNoise, SwitchesDeterminismAndBadInput) {
  DepthNoiseParams p;  // defaults: everything on
  DepthImage a = flat(64, 48, 2.0f), b = a, c = a;
  a.depth.colRange(0, 32).setTo(1.0f);
  b.depth = a.depth.clone();
  c.depth = a.depth.clone();
  DepthNoiseModel m1(p, 42), m2(p, 42), m3(p, 43);
  m1.apply(a, {}, {});
  m2.apply(b, {}, {});
  m3.apply(c, {}, {});
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.depth, c.depth, cv::NORM_INF), 0.0);
  const Pose j1 = m1.jitter(), j2 = m2.jitter();
  EXPECT_EQ(j1.translation, j2.translation);
  EXPECT_GT(j1.translation.norm(), 0.0);

  // Master switch off: exact depth and identity jitter.
  p.enabled = false;
  DepthNoiseModel off(p, 42);
  DepthImage e = flat(64, 48, 2.0f);
  off.apply(e, {}, {});
  EXPECT_EQ(cv::norm(e.depth, flat(64, 48, 2.0f).depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(off.jitter().translation, Eigen::Vector3d::Zero());

  // Bad parameters and mismatched labels.
  DepthNoiseParams bad;
  bad.flying_pixel_prob = 1.5;
  EXPECT_THROW(DepthNoiseModel(bad, 1), InputError);
  bad = DepthNoiseParams();
  bad.sigma_a = -1;
  EXPECT_THROW(DepthNoiseModel(bad, 1), InputError);
  bad = DepthNoiseParams();
  bad.discontinuity = 0;
  EXPECT_THROW(DepthNoiseModel(bad, 1), InputError);
  DepthNoiseModel ok(DepthNoiseParams(), 1);
  DepthImage f = flat(10, 10, 1.0f);
  EXPECT_THROW(ok.apply(f, cv::Mat1i(5, 10, 0), {}), InputError);
  DepthImage empty;
  ok.apply(empty, {}, {});  // nothing to do, no crash
  EXPECT_TRUE(empty.empty());
}

}  // namespace
}  // namespace polygmap::sim
