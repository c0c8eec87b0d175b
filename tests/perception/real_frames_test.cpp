// The perception stage on real depth frames (tests/data/real, see its README): it runs without
// error and returns their dominant planes with plausible normals. Also: bad input gives an
// empty result with a reason, never a crash.
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "polygmap/core/error.hpp"
#include "polygmap/perception/plane_extractor.hpp"

namespace polygmap::perception {
namespace {

const std::string kData = std::string(POLYGMAP_SOURCE_DIR) + "/tests/data/real/";

// Optical frame -> a level world frame (x forward, y left, z up) at the origin: the real
// frames' poses are unknown, the sensors were held roughly level.
Pose levelCamera() {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Pose(R, Eigen::Vector3d::Zero());
}

PerceptionResult run(const std::string& file, double scale, const CameraIntrinsics& K, double max_tilt,
                     double residual_threshold = 0.01) {
  const cv::Mat raw = cv::imread(kData + file, cv::IMREAD_UNCHANGED);
  EXPECT_FALSE(raw.empty()) << file;
  const DepthImage img = DepthImage::fromRaw16(raw, scale);
  PerceptionParams p;
  p.max_tilt_deg = max_tilt;
  p.ransac.residual_threshold = residual_threshold;
  PlaneExtractor ex(p, K);
  PerceptionResult r = ex.extract(img, levelCamera());
  std::printf("%s: %zu polygons, %zu regions, %.2f ms\n", file.c_str(), r.polygons.size(), r.regions.size(),
              r.timings.total);
  for (const auto& P : r.polygons) {
    std::printf("  area %.2f m2, normal (%.2f %.2f %.2f), height %.3f m, inliers %.3f, rms %.1f mm\n", P.area,
                P.normal.x(), P.normal.y(), P.normal.z(), P.meanHeight(), P.inlier_ratio, P.rms_residual * 1e3);
  }
  for (const auto& reg : r.regions) std::printf("  region %.0f px: %s\n", reg.area_px, reg.status);
  return r;
}

TEST(RealFrames, CapeTunnelFloor) {
  CameraIntrinsics K;
  K.fx = 575.927, K.fy = 576.408, K.cx = 315.150, K.cy = 230.586;
  // The tunnel floor is 2-5 m away: Kinect noise there (sigma ~ 2.8e-3 z^2, 1-7 cm, plus
  // disparity quantisation) exceeds the L515-tuned 1 cm RANSAC threshold, so this sensor gets
  // a 3 cm one (as a user config for it would).
  const PerceptionResult r = run("cape_tunnel/depth_0.png", 0.001, K, 30.0, 0.03);
  ASSERT_TRUE(r.reason.empty()) << r.reason;
  // The floor: the largest near-horizontal polygon, below the camera.
  const Polygon3* floor = nullptr;
  for (const auto& P : r.polygons)
    if (!floor || P.area > floor->area) floor = &P;
  ASSERT_NE(floor, nullptr);
  EXPECT_GT(floor->area, 0.3);
  EXPECT_GT(floor->normal.z(), std::cos(30.0 * M_PI / 180));
  EXPECT_LT(floor->meanHeight(), -0.3);  // a handheld/mounted sensor is well above the floor
  EXPECT_GT(floor->inlier_ratio, 0.95);
}

TEST(RealFrames, TumDeskTopAndFloor) {
  CameraIntrinsics K;
  K.fx = 520.9, K.fy = 521.0, K.cx = 325.1, K.cy = 249.7;
  for (const char* f : {"tum_fr2_desk/1_depth.png", "tum_fr2_desk/2_depth.png"}) {
    // The TUM camera looks down at the desk: accept any tilt, then look for two large parallel
    // planes (desk top and floor) at clearly different heights along their common normal.
    const PerceptionResult r = run(f, 1.0 / 5000.0, K, 90.0);
    ASSERT_TRUE(r.reason.empty()) << r.reason;
    ASSERT_GE(r.polygons.size(), 2u) << f;
    bool found = false;
    for (size_t i = 0; i < r.polygons.size() && !found; ++i) {
      for (size_t j = i + 1; j < r.polygons.size() && !found; ++j) {
        const Polygon3 &a = r.polygons[i], &b = r.polygons[j];
        if (a.area < 0.1 || b.area < 0.1) continue;
        const double cosang = a.normal.dot(b.normal);
        const double sep = std::abs(a.offset - b.offset * cosang);
        found = cosang > std::cos(10.0 * M_PI / 180) && sep > 0.3 && sep < 1.2;
      }
    }
    EXPECT_TRUE(found) << f << ": no pair of parallel planes 0.3-1.2 m apart (desk top and floor)";
  }
}

TEST(BadInput, EmptyResultsWithReasons) {
  const CameraIntrinsics K;
  PlaneExtractor ex(PerceptionParams{}, K);
  DepthImage small;
  small.depth = cv::Mat1f(240, 320, 1.0f);
  PerceptionResult r = ex.extract(small, Pose());
  EXPECT_TRUE(r.polygons.empty());
  EXPECT_NE(r.reason.find("intrinsics"), std::string::npos) << r.reason;

  DepthImage zeros;
  zeros.depth = cv::Mat1f(480, 640, 0.0f);
  r = ex.extract(zeros, Pose());
  EXPECT_TRUE(r.polygons.empty());
  EXPECT_NE(r.reason.find("no valid depth"), std::string::npos) << r.reason;

  DepthImage nans;
  nans.depth = cv::Mat1f(480, 640, NAN);
  r = ex.extract(nans, Pose());
  EXPECT_NE(r.reason.find("no valid depth"), std::string::npos) << r.reason;

  r = ex.extract(DepthImage{}, Pose());
  EXPECT_NE(r.reason.find("empty"), std::string::npos) << r.reason;

  Pose bad;
  bad.translation.x() = NAN;
  r = ex.extract(zeros, bad);
  EXPECT_NE(r.reason.find("pose"), std::string::npos) << r.reason;

  // Garbage values (inf, negative, huge, NaN mixed with valid) run through without a crash.
  DepthImage junk;
  junk.depth = cv::Mat1f(480, 640);
  cv::randu(junk.depth, -5.0, 10.0);
  junk.depth(cv::Rect(0, 0, 100, 100)).setTo(INFINITY);
  junk.depth(cv::Rect(200, 200, 50, 50)).setTo(NAN);
  r = ex.extract(junk, Pose());
  EXPECT_TRUE(r.reason.empty()) << r.reason;

  // An 8-bit image is refused where PNGs become depth.
  EXPECT_THROW(DepthImage::fromRaw16(cv::Mat(480, 640, CV_8UC1, cv::Scalar(3)), 0.001), InputError);
  // Bad parameters are refused at construction.
  PerceptionParams p;
  p.diffusion.gamma = 0.5;
  EXPECT_THROW(PlaneExtractor(p, K), InputError);
  CameraIntrinsics badK;
  badK.fx = -1;
  EXPECT_THROW(PlaneExtractor(PerceptionParams{}, badK), InputError);
}

}  // namespace
}  // namespace polygmap::perception
