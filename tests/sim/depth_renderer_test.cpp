// The rendered depth camera against analytic ray-box intersection, on a hand-written MJCF scene
// of boxes (independent of the scene generator), plus the renderer's input checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "polygmap/core/error.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/mujoco_world.hpp"

namespace polygmap::sim {
namespace {

/// A box for the analytic reference: axis-aligned or yawed, with its label id (top face only).
struct RefBox {
  Eigen::Vector3d centre;
  Eigen::Vector3d half;
  double yaw = 0.0;
  int surface = 0;  // id of the walkable top face, 0 = none
  std::string name;
};

struct RefHit {
  double t;     // along the ray direction (not normalised)
  int surface;  // label of the face hit
};

/// Slab-method ray-box intersection; surface id only for the +z face.
std::optional<RefHit> rayBox(const RefBox& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d ol = R.transpose() * (o - b.centre), dl = R.transpose() * d;
  double tmin = -1e300, tmax = 1e300;
  int axis = -1;
  double sign = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dl[a]) < 1e-15) {
      if (std::abs(ol[a]) > b.half[a]) return std::nullopt;
      continue;
    }
    double t1 = (-b.half[a] - ol[a]) / dl[a], t2 = (b.half[a] - ol[a]) / dl[a];
    double s = -1;  // entering through the -a face
    if (t1 > t2) std::swap(t1, t2), s = 1;
    if (t1 > tmin) tmin = t1, axis = a, sign = s;
    tmax = std::min(tmax, t2);
  }
  if (tmin > tmax || tmin <= 0) return std::nullopt;
  return RefHit{tmin, (axis == 2 && sign > 0) ? b.surface : 0};
}

std::optional<RefHit> rayScene(const std::vector<RefBox>& boxes, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  std::optional<RefHit> best;
  for (const auto& b : boxes) {
    auto h = rayBox(b, o, d);
    if (h && (!best || h->t < best->t)) best = h;
  }
  return best;
}

std::string boxXml(const RefBox& b) {
  char buf[512];
  std::snprintf(buf, sizeof(buf), "<geom name=\"%s\" type=\"box\" pos=\"%.6f %.6f %.6f\" size=\"%.6f %.6f %.6f\" euler=\"0 0 %.9f\"/>\n",
                b.name.c_str(), b.centre.x(), b.centre.y(), b.centre.z(), b.half.x(), b.half.y(), b.half.z(), b.yaw);
  return buf;
}

/// Floor, three steps (the last yawed), an unlabelled block, and a mocap "foot" box.
std::vector<RefBox> testBoxes() {
  return {
      {{0.5, 0.0, -0.05}, {2.0, 2.0, 0.05}, 0.0, 1, "surface_1_floor"},
      {{0.6, 0.0, 0.065}, {0.14, 0.5, 0.065}, 0.0, 2, "surface_2_step"},
      {{0.88, 0.0, 0.13}, {0.14, 0.5, 0.13}, 0.0, 3, "surface_3_step"},
      {{1.2, 0.1, 0.2}, {0.15, 0.3, 0.2}, 0.3, 4, "surface_4_yawed"},
      {{0.4, -0.6, 0.1}, {0.1, 0.1, 0.1}, 0.0, 0, "solid_block"},
  };
}

const Eigen::Vector3d kFootPos{0.25, 0.15, 0.03};
const Eigen::Vector3d kFootHalf{0.13, 0.048, 0.03};

std::string sceneXml(int offw, int offh) {
  std::string xml = "<mujoco model=\"test\"><compiler angle=\"radian\"/><statistic extent=\"1\" center=\"0 0 0\"/><visual><global offwidth=\"" +
                    std::to_string(offw) + "\" offheight=\"" + std::to_string(offh) + "\"/></visual><worldbody>\n";
  for (const auto& b : testBoxes()) xml += boxXml(b);
  xml += "<body name=\"foot\" mocap=\"true\" pos=\"0 0 -5\"><geom name=\"foot_sole\" type=\"box\" size=\"0.13 0.048 0.03\"/></body>\n";
  xml += "<site name=\"marker\" pos=\"0.6 0 0.3\" size=\"0.1\"/>\n";  // sites are not drawn
  xml += "</worldbody></mujoco>";
  return xml;
}

/// Camera optical frame looking from `eye` at `target` (x right, y down, z forward).
Pose lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  return Pose(R, eye);
}

CameraIntrinsics smallCamera() {
  CameraIntrinsics K;
  K.width = 160;
  K.height = 120;
  K.fx = K.fy = 115.0;
  K.cx = 79.5;
  K.cy = 59.5;
  return K;
}

struct Agreement {
  int valid = 0, within = 0, labelled = 0, label_ok = 0;
  std::vector<double> errors;  // |rendered - analytic| where both see something
  double medianError() {
    if (errors.empty()) return 1e9;
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    return errors[errors.size() / 2];
  }
};

/// Compares a render with the analytic reference at every pixel centre.
Agreement compare(const DepthImage& depth, const cv::Mat1i& labels, const CameraIntrinsics& K, const Pose& T,
                  const std::vector<RefBox>& boxes, float min_r, float max_r) {
  Agreement a;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d d = T.R() * K.ray(u, v);  // z component 1 in the camera: t = depth
      const auto hit = rayScene(boxes, T.translation, d);
      const bool ref_valid = hit && hit->t >= min_r && hit->t <= max_r;
      const float z = depth.depth(v, u);
      const int ref_label = ref_valid ? hit->surface : 0;
      ++a.labelled;
      if (labels(v, u) == ref_label) ++a.label_ok;
      if (!ref_valid && z == 0.0f) continue;
      ++a.valid;
      if (ref_valid && z > 0.0f && std::abs(z - hit->t) <= 0.002) ++a.within;
      if (ref_valid && z > 0.0f) a.errors.push_back(std::abs(z - hit->t));
    }
  }
  return a;
}

/// A convex solid as half-spaces n.x <= d (world); `top` = index of the walkable face or -1.
struct RefSolid {
  std::vector<Eigen::Vector3d> n;
  std::vector<double> d;
  int top = -1;
  int surface = 0;
};

std::optional<RefHit> raySolid(const RefSolid& s, const Eigen::Vector3d& o, const Eigen::Vector3d& dir) {
  double t0 = 0.0, t1 = 1e300;
  int enter = -1;
  for (size_t i = 0; i < s.n.size(); ++i) {
    const double nd = s.n[i].dot(dir), dist = s.d[i] - s.n[i].dot(o);
    if (std::abs(nd) < 1e-15) {
      if (dist < 0) return std::nullopt;
    } else if (nd < 0) {
      const double t = dist / nd;
      if (t > t0) t0 = t, enter = static_cast<int>(i);
    } else {
      t1 = std::min(t1, dist / nd);
    }
  }
  if (enter < 0 || t0 > t1) return std::nullopt;
  return RefHit{t0, enter == s.top ? s.surface : 0};
}

class DepthRendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { renderer_ = new DepthRenderer(); }
  static void TearDownTestSuite() {
    delete renderer_;
    renderer_ = nullptr;
  }
  static DepthRenderer* renderer_;
};
DepthRenderer* DepthRendererTest::renderer_ = nullptr;

TEST_F(DepthRendererTest, BoxSceneMatchesAnalyticRayBox) {
  MujocoWorld world = MujocoWorld::fromXml(sceneXml(160, 120));
  const CameraIntrinsics K = smallCamera();
  const Pose T = lookAt({-0.4, 0.2, 1.1}, {0.8, 0.0, 0.0});
  DepthImage depth;
  cv::Mat1i labels;
  renderer_->render(world, T, K, 0.25f, 4.0f, depth, &labels);
  ASSERT_EQ(depth.width(), 160);
  ASSERT_EQ(depth.height(), 120);
  Agreement a = compare(depth, labels, K, T, testBoxes(), 0.25f, 4.0f);
  ASSERT_GT(a.valid, 160 * 120 / 2);
  EXPECT_GE(a.within, 0.99 * a.valid) << a.within << " of " << a.valid;
  EXPECT_LT(a.medianError(), 2e-4);  // the typical pixel is far better than the 2 mm bound
  EXPECT_GE(a.label_ok, 0.99 * a.labelled) << a.label_ok << " of " << a.labelled;
  // Every surface is actually seen.
  for (int k = 1; k <= 4; ++k) EXPECT_GT(cv::countNonZero(labels == k), 50) << "surface " << k;
}

TEST_F(DepthRendererTest, OffCentrePrincipalPointAndRangeLimits) {
  MujocoWorld world = MujocoWorld::fromXml(sceneXml(200, 150));
  CameraIntrinsics K = smallCamera();
  K.cx = 50.0;   // far off centre, both axes
  K.cy = 80.25;
  const Pose T = lookAt({-0.2, -0.3, 0.9}, {0.9, 0.2, 0.1});
  DepthImage depth;
  cv::Mat1i labels;
  const float min_r = 0.6f, max_r = 1.5f;  // cuts both ends of the visible depths
  renderer_->render(world, T, K, min_r, max_r, depth, &labels);
  Agreement a = compare(depth, labels, K, T, testBoxes(), min_r, max_r);
  EXPECT_LT(a.medianError(), 2e-4);
  EXPECT_GE(a.within, 0.99 * a.valid) << a.within << " of " << a.valid;
  EXPECT_GE(a.label_ok, 0.99 * a.labelled) << a.label_ok << " of " << a.labelled;
  // Range limits: both invalid and valid pixels exist; valid ones are in range.
  int zeros = 0;
  for (float z : depth.depth) {
    if (z == 0.0f) ++zeros;
    else EXPECT_TRUE(z >= min_r && z <= max_r) << z;
  }
  EXPECT_GT(zeros, 100);
  EXPECT_GT(depth.countValid(min_r, max_r), 1000);
}

TEST_F(DepthRendererTest, MocapFootIsSeenWithLabelZero) {
  MujocoWorld world = MujocoWorld::fromXml(sceneXml(160, 120));
  const CameraIntrinsics K = smallCamera();
  const Pose T = lookAt({0.0, 0.15, 0.9}, {0.35, 0.15, 0.0});
  DepthImage before, after;
  cv::Mat1i labels_before, labels_after;
  renderer_->render(world, T, K, 0.25f, 4.0f, before, &labels_before);
  world.setMocapPose("foot", Pose(Eigen::Quaterniond::Identity(), kFootPos));
  world.forward();
  renderer_->render(world, T, K, 0.25f, 4.0f, after, &labels_after);

  std::vector<RefBox> boxes = testBoxes();
  boxes.push_back({kFootPos, kFootHalf, 0.0, 0, "foot"});
  const Agreement a = compare(after, labels_after, K, T, boxes, 0.25f, 4.0f);
  EXPECT_GE(a.within, 0.99 * a.valid);
  EXPECT_GE(a.label_ok, 0.99 * a.labelled);
  // The foot's top (z = 0.06) is seen: the floor label disappears there and the depth shrinks.
  const Eigen::Vector2d c = K.project(T.inverse() * Eigen::Vector3d(kFootPos.x(), kFootPos.y(), 0.06));
  const int u = static_cast<int>(std::lround(c.x())), v = static_cast<int>(std::lround(c.y()));
  EXPECT_EQ(labels_before(v, u), 1);
  EXPECT_EQ(labels_after(v, u), 0);
  EXPECT_LT(after.depth(v, u), before.depth(v, u) - 0.03f);
}

TEST_F(DepthRendererTest, RefusesBadInput) {
  MujocoWorld world = MujocoWorld::fromXml(sceneXml(100, 100));
  CameraIntrinsics K = smallCamera();
  const Pose T = lookAt({-0.4, 0.2, 1.1}, {0.8, 0.0, 0.0});
  DepthImage depth;
  try {
    renderer_->render(world, T, K, 0.25f, 4.0f, depth);
    FAIL() << "an image larger than the offscreen buffer was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("offwidth=\"160\" offheight=\"120\""), std::string::npos) << e.what();
  }
  MujocoWorld big = MujocoWorld::fromXml(sceneXml(160, 120));
  K.fy = 120.0;
  EXPECT_THROW(renderer_->render(big, T, K, 0.25f, 4.0f, depth), InputError);  // fx != fy
  K = smallCamera();
  K.width = 0;
  EXPECT_THROW(renderer_->render(big, T, K, 0.25f, 4.0f, depth), InputError);
  K = smallCamera();
  EXPECT_THROW(renderer_->render(big, T, K, 2.0f, 1.0f, depth), InputError);          // min >= max
  EXPECT_THROW(renderer_->render(big, T, K, NAN, 1.0f, depth), InputError);
  Pose bad = T;
  bad.translation.x() = NAN;
  EXPECT_THROW(renderer_->render(big, bad, K, 0.25f, 4.0f, depth), InputError);
  // After refusals the renderer still works, and switching worlds rebuilds its context.
  renderer_->render(big, T, K, 0.25f, 4.0f, depth);
  EXPECT_GT(depth.countValid(0.25f, 4.0f), 1000);
}

TEST_F(DepthRendererTest, WithoutLabelsGivesSameDepth) {
  MujocoWorld world = MujocoWorld::fromXml(sceneXml(160, 120));
  const CameraIntrinsics K = smallCamera();
  const Pose T = lookAt({-0.4, 0.2, 1.1}, {0.8, 0.0, 0.0});
  DepthImage a, b;
  cv::Mat1i labels;
  renderer_->render(world, T, K, 0.25f, 4.0f, a, &labels);
  renderer_->render(world, T, K, 0.25f, 4.0f, b, nullptr);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace polygmap::sim

namespace polygmap::sim {
namespace {

/// A finite plane floor and a triangular-prism mesh (a spiral-stair wedge): planes are labelled
/// by their normal, meshes by the height of their top.
TEST_F(DepthRendererTest, PlaneFloorAndMeshWedge) {
  const char* xml = R"(<mujoco><statistic extent="1" center="0 0 0"/>
    <visual><global offwidth="160" offheight="120"/></visual>
    <asset><mesh name="wedge" vertex="0.3 -0.4 0  1.1 -0.1 0  0.3 0.5 0  0.3 -0.4 0.2  1.1 -0.1 0.2  0.3 0.5 0.2"/></asset>
    <worldbody>
      <geom name="surface_1_floor" type="plane" size="2 2 0.1"/>
      <geom name="surface_7_wedge" type="mesh" mesh="wedge"/>
    </worldbody></mujoco>)";
  MujocoWorld world = MujocoWorld::fromXml(xml);
  std::vector<RefSolid> solids(2);
  // Floor: z <= 0, |x|, |y| <= 2 (seen from above only, so thickness does not matter).
  solids[0].n = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  solids[0].d = {0, 1, 2, 2, 2, 2};
  solids[0].top = 0;
  solids[0].surface = 1;
  // Wedge: footprint triangle a, b, c (CCW), z in [0, 0.2].
  const Eigen::Vector2d a(0.3, -0.4), b(1.1, -0.1), c(0.3, 0.5);
  RefSolid& w = solids[1];
  w.n = {{0, 0, 1}, {0, 0, -1}};
  w.d = {0.2, 0.0};
  for (auto [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
    const Eigen::Vector3d nn = Eigen::Vector3d(q.y() - p.y(), p.x() - q.x(), 0).normalized();  // outward for CCW
    w.n.push_back(nn);
    w.d.push_back(nn.x() * p.x() + nn.y() * p.y());
  }
  w.top = 0;
  w.surface = 7;

  const CameraIntrinsics K = smallCamera();
  const Pose T = lookAt({-0.3, -0.5, 0.9}, {0.6, 0.0, 0.0});
  DepthImage depth;
  cv::Mat1i labels;
  renderer_->render(world, T, K, 0.25f, 4.0f, depth, &labels);
  int valid = 0, within = 0, label_ok = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d d = T.R() * K.ray(u, v);
      std::optional<RefHit> best;
      for (const auto& sd : solids) {
        auto h = raySolid(sd, T.translation, d);
        if (h && (!best || h->t < best->t)) best = h;
      }
      const bool ref_valid = best && best->t >= 0.25 && best->t <= 4.0;
      if (labels(v, u) == (ref_valid ? best->surface : 0)) ++label_ok;
      const float z = depth.depth(v, u);
      if (!ref_valid && z == 0.0f) continue;
      ++valid;
      if (ref_valid && std::abs(z - best->t) <= 0.002) ++within;
    }
  EXPECT_GE(within, 0.99 * valid) << within << " of " << valid;
  EXPECT_GE(label_ok, 0.99 * K.width * K.height) << label_ok;
  EXPECT_GT(cv::countNonZero(labels == 7), 300);
  EXPECT_GT(cv::countNonZero(labels == 1), 3000);
}

}  // namespace
}  // namespace polygmap::sim

namespace polygmap::sim {
namespace {

// Two renderers (two EGL contexts) in one thread, alternating on the same world, agree.
TEST_F(DepthRendererTest, TwoRenderersAlternate) {
  MujocoWorld world = MujocoWorld::fromXml(sceneXml(160, 120));
  const CameraIntrinsics K = smallCamera();
  const Pose T = lookAt({-0.4, 0.2, 1.1}, {0.8, 0.0, 0.0});
  DepthRenderer other;
  DepthImage a, b, c;
  renderer_->render(world, T, K, 0.25f, 4.0f, a);
  other.render(world, T, K, 0.25f, 4.0f, b);
  renderer_->render(world, T, K, 0.25f, 4.0f, c);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.depth, c.depth, cv::NORM_INF), 0.0);
  EXPECT_GT(a.countValid(0.25f, 4.0f), 5000);
}

}  // namespace
}  // namespace polygmap::sim
