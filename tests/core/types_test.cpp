#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "polygmap/core/camera.hpp"
#include "polygmap/core/depth_image.hpp"
#include "polygmap/core/error.hpp"
#include "polygmap/core/polygon.hpp"

using namespace polygmap;

TEST(Camera, BackProjectProjectRoundTrip) {
  CameraIntrinsics k;
  const Eigen::Vector3d p = k.backProject(100.0, 50.0, 2.0);
  const Eigen::Vector2d uv = k.project(p);
  EXPECT_NEAR(uv.x(), 100.0, 1e-12);
  EXPECT_NEAR(uv.y(), 50.0, 1e-12);
  EXPECT_NEAR(p.z(), 2.0, 1e-12);
  EXPECT_NEAR(p.x(), (100.0 - k.cx) * 2.0 / k.fx, 1e-12);
}

TEST(Camera, ScaledKeepsPixelCentres) {
  CameraIntrinsics k;  // 640x480, c = (319.5, 239.5): the exact image centre
  const CameraIntrinsics h = k.scaled(0.5);
  EXPECT_EQ(h.width, 320);
  EXPECT_EQ(h.height, 240);
  EXPECT_DOUBLE_EQ(h.cx, 159.5);
  EXPECT_DOUBLE_EQ(h.fx, 230.0);
  EXPECT_NEAR(h.fovX(), k.fovX(), 1e-12);
}

TEST(Camera, Validate) {
  CameraIntrinsics k;
  EXPECT_TRUE(k.validate().empty());
  k.fx = -1;
  EXPECT_NE(k.validate().find("focal"), std::string::npos);
  k = CameraIntrinsics();
  k.cx = 1000;
  EXPECT_NE(k.validate().find("principal point"), std::string::npos);
  k = CameraIntrinsics();
  k.width = 0;
  EXPECT_FALSE(k.validate().empty());
}

TEST(DepthImage, ValidityRule) {
  EXPECT_TRUE(DepthImage::isValid(1.0f, 0.2f, 4.0f));
  EXPECT_FALSE(DepthImage::isValid(0.0f, 0.2f, 4.0f));
  EXPECT_FALSE(DepthImage::isValid(NAN, 0.2f, 4.0f));
  EXPECT_FALSE(DepthImage::isValid(INFINITY, 0.2f, 4.0f));
  EXPECT_FALSE(DepthImage::isValid(5.0f, 0.2f, 4.0f));
  EXPECT_FALSE(DepthImage::isValid(0.1f, 0.2f, 4.0f));
}

TEST(DepthImage, Raw16RoundTripAndBadType) {
  cv::Mat raw(4, 5, CV_16UC1);
  for (int i = 0; i < 20; ++i) raw.at<uint16_t>(i / 5, i % 5) = static_cast<uint16_t>(i * 137);
  const DepthImage d = DepthImage::fromRaw16(raw, 0.001, 1.5);
  EXPECT_DOUBLE_EQ(d.stamp, 1.5);
  EXPECT_FLOAT_EQ(d.depth(1, 2), 7 * 137 * 0.001f);
  EXPECT_EQ(d.countValid(0.001f, 100.0f), 19);  // the single 0 is no data
  const cv::Mat back = d.toRaw16(0.001);
  EXPECT_EQ(cv::countNonZero(back != raw), 0);
  cv::Mat eight(4, 5, CV_8UC1, cv::Scalar(3));
  EXPECT_THROW(DepthImage::fromRaw16(eight, 0.001), InputError);
}

TEST(Polygon, AreaOrientationContainment) {
  std::vector<Eigen::Vector2d> sq{{0, 0}, {2, 0}, {2, 1}, {0, 1}};
  EXPECT_DOUBLE_EQ(signedArea(sq), 2.0);
  std::vector<Eigen::Vector2d> cw(sq.rbegin(), sq.rend());
  EXPECT_DOUBLE_EQ(signedArea(cw), -2.0);
  EXPECT_TRUE(pointInPolygon(sq, {1.0, 0.5}));
  EXPECT_FALSE(pointInPolygon(sq, {2.5, 0.5}));
  Polygon3 p;
  p.vertices = {{0, 0, 0.2}, {1, 0, 0.2}, {1, 1, 0.2}, {0, 1, 0.2}};
  p.offset = 0.2;
  EXPECT_TRUE(p.validate().empty());
  EXPECT_DOUBLE_EQ(p.meanHeight(), 0.2);
  EXPECT_DOUBLE_EQ(p.heightAt(0.3, 0.4), 0.2);
  p.vertices = {{0, 0, 0}, {1, 1, 0}, {2, 2, 0}};
  EXPECT_NE(p.validate().find("degenerate"), std::string::npos);
  p.vertices = {{0, 0, 0}, {1, 1, 0}};
  EXPECT_NE(p.validate().find("vertices"), std::string::npos);
  p.vertices = {{0, 0, 0}, {1, 0, NAN}, {0, 1, 0}};
  EXPECT_NE(p.validate().find("non-finite"), std::string::npos);
}
