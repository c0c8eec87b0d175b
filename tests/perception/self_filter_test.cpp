// SelfFilter against analytic depth: a sphere (a capsule of zero length) and an oblique capsule
// crossing the camera plane in front of a wall, and a humanoid foot seen from above on the floor.
// The cut equals the brute-force membership test over the whole image (the projected-rectangle
// culling misses nothing), the body's own surface is removed, the tread under and around the
// foot is kept; bad sizes and intrinsics are errors.
#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "polygmap/core/error.hpp"
#include "polygmap/perception/self_filter.hpp"

namespace polygmap::perception {
namespace {

CameraIntrinsics camera(int W = 320, int H = 240, double f = 230.0) {
  CameraIntrinsics K;
  K.width = W;
  K.height = H;
  K.fx = K.fy = f;
  K.cx = 0.5 * W - 0.5;
  K.cy = 0.5 * H - 0.5;
  return K;
}

Eigen::Vector3d ray(const CameraIntrinsics& K, int u, int v) { return {(u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0}; }

// A fronto-parallel wall at depth `wall`, with a sphere of radius r at c drawn over it.
cv::Mat1f sphereOverWall(const CameraIntrinsics& K, const Eigen::Vector3d& c, double r, double wall, int* sphere_px) {
  cv::Mat1f depth(K.height, K.width, static_cast<float>(wall));
  *sphere_px = 0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      // |t d - c|^2 = r^2 with d = ray (z component 1, so t is the depth).
      const Eigen::Vector3d d = ray(K, u, v);
      const double a = d.squaredNorm(), b = -2.0 * d.dot(c), cc = c.squaredNorm() - r * r;
      const double disc = b * b - 4 * a * cc;
      if (disc < 0) continue;
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      if (t > 0 && t < wall) {
        depth(v, u) = static_cast<float>(t);
        ++*sphere_px;
      }
    }
  }
  return depth;
}

// Pixels of `before` whose back-projected point lies in the body, by testing every pixel.
int bruteForce(const CameraIntrinsics& K, const cv::Mat1f& before, const BodyShape& body, float lo, float hi) {
  int n = 0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const float z = before(v, u);
      if (!(z >= lo && z <= hi)) continue;
      const Eigen::Vector3d p = ray(K, u, v) * z;
      bool in = false;
      for (const BodyCapsule& c : body.capsules) {
        const Eigen::Vector3d ab = c.b - c.a;
        const double t = ab.squaredNorm() > 0 ? std::clamp((p - c.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
        in = in || (p - c.a - t * ab).norm() <= c.radius;
      }
      for (const BodyBox& b : body.boxes) {
        const Eigen::Vector3d l = b.T_cam_part.inverse() * p;
        in = in || ((l.array() >= b.lo.array()).all() && (l.array() <= b.hi.array()).all());
      }
      n += in;
    }
  }
  return n;
}

TEST(SelfFilter, RemovesASphereAndNothingOfTheWallBeyondItsMargin) {
  const CameraIntrinsics K = camera();
  const Eigen::Vector3d c(0.1, -0.05, 0.8);
  const double r = 0.06, margin = 0.02, wall = 1.5;
  int sphere_px = 0;
  const cv::Mat1f before = sphereOverWall(K, c, r, wall, &sphere_px);
  ASSERT_GT(sphere_px, 500);
  BodyShape body;
  body.capsules.push_back({c, c, r + margin});
  cv::Mat1f depth = before.clone();
  const SelfFilter filter(K, 0.25f, 4.0f);
  const int removed = filter.apply(depth, body);
  // Exactly the sphere: the wall lies 0.64 m behind the inflated sphere, so none of it goes.
  EXPECT_EQ(removed, sphere_px);
  EXPECT_EQ(removed, bruteForce(K, before, body, 0.25f, 4.0f));
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      if (before(v, u) < wall) {
        EXPECT_EQ(depth(v, u), 0.0f) << u << "," << v;
      } else {
        EXPECT_EQ(depth(v, u), static_cast<float>(wall)) << u << "," << v;
      }
    }
  }
}

TEST(SelfFilter, ACapsuleCrossingTheCameraPlaneIsCutWhereverItIsSeen) {
  // A leg passing beside and behind the camera: one end behind the optical centre (z < 0), the
  // other 0.9 m ahead, in front of a wall 0.95 m away; some wall points lie within the capsule.
  const CameraIntrinsics K = camera();
  const cv::Mat1f before(K.height, K.width, 0.95f);
  BodyShape body;
  body.capsules.push_back({Eigen::Vector3d(-0.3, 0.2, -0.2), Eigen::Vector3d(0.15, 0.05, 0.9), 0.08});
  cv::Mat1f depth = before.clone();
  const int removed = SelfFilter(K, 0.25f, 4.0f).apply(depth, body);
  EXPECT_GT(removed, 0);
  EXPECT_EQ(removed, bruteForce(K, before, body, 0.25f, 4.0f));
  EXPECT_EQ(cv::countNonZero(depth), K.width * K.height - removed);
  // Wholly behind the camera: nothing to test, nothing removed.
  BodyShape behind;
  behind.capsules.push_back({Eigen::Vector3d(0, 0, -0.5), Eigen::Vector3d(0.1, 0, -0.2), 0.1});
  cv::Mat1f d2 = before.clone();
  EXPECT_EQ(SelfFilter(K, 0.25f, 4.0f).apply(d2, behind), 0);
}

TEST(SelfFilter, TheFootGoesTheTreadItStandsOnStays) {
  // Camera 0.45 m above the floor looking straight down over a level foot (legs at q = 0 under a
  // base whose sole frame is at the floor). The image: the floor, and the foot's top face
  // body.foot_top above it over the sole rectangle.
  const HumanoidDimensions dims;
  const HumanoidKinematics kin(dims);
  const LegJointVector q = LegJointVector::Zero();
  const Pose sole_in_base = kin.soleInBase(Side::Left, q.head<6>());
  // Optical z = base -z (down), optical x = base -y, optical y = base -x; 0.45 m above the sole,
  // over the left foot's centre, so the right foot is in view too.
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = -Eigen::Vector3d::UnitX();
  R.col(2) = -Eigen::Vector3d::UnitZ();
  const double cam_h = 0.45;
  const double mid_x = 0.5 * (dims.foot.ankle_to_toe - dims.foot.ankleToHeel());
  const Pose T_base_cam(R, sole_in_base.translation + Eigen::Vector3d(mid_x, -0.04, cam_h));
  const CameraIntrinsics K = camera(320, 240, 230.0);
  cv::Mat1f before(K.height, K.width);
  int foot_px = 0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      // Floor point seen by the pixel (sole plane in the base: z = sole_in_base.z).
      const Eigen::Vector3d d = R * ray(K, u, v);  // base-frame direction, d.z = -1
      const Eigen::Vector3d o = T_base_cam.translation;
      const double t_floor = (o.z() - sole_in_base.translation.z()) / -d.z();
      const double t_top = t_floor - dims.body.foot_top / -d.z();
      const Eigen::Vector3d top = o + t_top * d;
      bool on_foot = false;
      for (Side s : {Side::Left, Side::Right}) {
        const Eigen::Vector3d l = kin.soleInBase(s, q.segment<6>(6 * static_cast<int>(s))).inverse() * top;
        on_foot = on_foot || (l.x() >= -dims.foot.ankleToHeel() && l.x() <= dims.foot.ankle_to_toe &&
                              std::abs(l.y()) <= 0.5 * dims.foot.width);
      }
      // Depth along the optical axis = distance along base -z = t (d.z = -1).
      before(v, u) = static_cast<float>(on_foot ? t_top : t_floor);
      foot_px += on_foot;
    }
  }
  ASSERT_GT(foot_px, 3000);
  const BodyShape body = legShapeInCamera(kin, q, T_base_cam, 0.03);
  ASSERT_EQ(body.capsules.size(), 4u);
  ASSERT_EQ(body.boxes.size(), 2u);
  cv::Mat1f depth = before.clone();
  const int removed = SelfFilter(K, 0.25f, 4.0f).apply(depth, body);
  // Every foot-top pixel goes. A floor pixel goes only where its floor point lies under a sole
  // (this image has no side faces, so rays pass the top's edge onto the floor under the foot,
  // which a real view never sees): the shanks' inflated end caps reach the floor there (ankle
  // sole_height above it), and the box is not grown below the sole, so the floor right beside
  // the sole stays.
  int floor_removed = 0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      if (depth(v, u) != 0.0f || before(v, u) < cam_h - 0.01) continue;
      ++floor_removed;
      const Eigen::Vector3d p = T_base_cam * (ray(K, u, v) * before(v, u));
      bool under = false;
      for (Side s : {Side::Left, Side::Right}) {
        const Eigen::Vector3d l = kin.soleInBase(s, q.segment<6>(6 * static_cast<int>(s))).inverse() * p;
        under = under || (l.x() >= -dims.foot.ankleToHeel() && l.x() <= dims.foot.ankle_to_toe &&
                          std::abs(l.y()) <= 0.5 * dims.foot.width);
      }
      EXPECT_TRUE(under) << "floor pixel beside the foot removed at " << u << "," << v;
    }
  }
  EXPECT_EQ(removed, foot_px + floor_removed);
  EXPECT_EQ(removed, bruteForce(K, before, body, 0.25f, 4.0f));
}

TEST(SelfFilter, InvalidPixelsStayAndBadInputIsRefused) {
  const CameraIntrinsics K = camera(64, 48, 50.0);
  cv::Mat1f depth(K.height, K.width, 0.5f);
  depth(10, 10) = std::numeric_limits<float>::quiet_NaN();
  depth(11, 11) = 0.1f;  // nearer than min_range: invalid, untouched
  BodyShape body;
  body.capsules.push_back({Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(0, 0, 0.5), 10.0});  // everything
  const int removed = SelfFilter(K, 0.25f, 4.0f).apply(depth, body);
  EXPECT_EQ(removed, K.width * K.height - 2);
  EXPECT_TRUE(std::isnan(depth(10, 10)));
  EXPECT_EQ(depth(11, 11), 0.1f);
  cv::Mat1f wrong(10, 10, 0.5f);
  EXPECT_THROW(SelfFilter(K, 0.25f, 4.0f).apply(wrong, body), InputError);
  CameraIntrinsics bad = K;
  bad.fx = -1;
  EXPECT_THROW(SelfFilter(bad, 0.25f, 4.0f), InputError);
  EXPECT_THROW(SelfFilter(K, 1.0f, 0.5f), InputError);
  // Non-finite parts are skipped, not applied.
  BodyShape nan;
  nan.capsules.push_back({Eigen::Vector3d::Constant(NAN), Eigen::Vector3d::Zero(), 1.0});
  cv::Mat1f d2(K.height, K.width, 0.5f);
  EXPECT_EQ(SelfFilter(K, 0.25f, 4.0f).apply(d2, nan), 0);
}

}  // namespace
}  // namespace polygmap::perception
