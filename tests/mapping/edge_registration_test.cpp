#include "polygmap/mapping/edge_registration.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "../perception/synthetic_stairs.hpp"
#include "polygmap/mapping/polygon_map.hpp"

using namespace polygmap;
using namespace polygmap::mapping;

namespace {

Ring2 rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }
Ring2 shifted(Ring2 r, const Eigen::Vector2d& t) {
  for (auto& v : r) v += t;
  return r;
}

// Tread k of s as a ring (CCW) and the scene's camera views.
Ring2 treadRing(const polygmap::testing::BoxStairs& s, int k) {
  double x0, x1, y0, y1;
  s.treadExtent(k, x0, x1, y0, y1);
  return rect(x0, y0, x1, y1);
}

CameraIntrinsics smallCamera() {
  CameraIntrinsics K;
  K.width = 320, K.height = 240, K.fx = K.fy = 230, K.cx = 159.5, K.cy = 119.5;
  return K;
}

DepthView viewOf(const DepthImage& img, const CameraIntrinsics& K, const Pose& T_world_cam) { return {T_world_cam, K, &img}; }

}  // namespace

// Each constraint n . t = c of an exactly shifted square is met by the shift itself.
TEST(SolveXYOffset, RecoversAShiftSeenByEdgesFacingAllWays) {
  const Eigen::Vector2d t(0.012, -0.007);
  std::vector<EdgeConstraint> cs;
  for (const Eigen::Vector2d n : {Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0), Eigen::Vector2d(0, 1), Eigen::Vector2d(0, -1)}) {
    for (int k = 0; k < 10; ++k) cs.push_back({n, n.dot(t)});
  }
  const XYOffsetEstimate e = solveXYOffset(cs, 6.0, 0.01);
  EXPECT_EQ(e.rank, 2);
  EXPECT_EQ(e.used, 40);
  EXPECT_NEAR((e.t - t).norm(), 0.0, 1e-12);
}

// A straight flight's nosings all face one way: the offset along them is not observed, so it is
// reported 0 and the observed direction is the nosings' normal.
TEST(SolveXYOffset, ParallelEdgesObserveOnlyTheirNormal) {
  const Eigen::Vector2d t(0.01, 0.03);
  std::vector<EdgeConstraint> cs;
  for (int k = 0; k < 20; ++k) cs.push_back({Eigen::Vector2d(-1, 0), -t.x()});
  for (int k = 0; k < 3; ++k) cs.push_back({Eigen::Vector2d(0, 1), t.y()});  // 3 < min_information
  const XYOffsetEstimate e = solveXYOffset(cs, 6.0, 0.0);
  ASSERT_EQ(e.rank, 1);
  EXPECT_NEAR(std::abs(e.observed.col(0).x()), 1.0, 1e-12);
  EXPECT_NEAR(e.t.x(), t.x(), 1e-12);
  EXPECT_NEAR(e.t.y(), 0.0, 1e-12);
  EXPECT_NEAR(e.observed.col(0).dot(e.observed.col(1)), 0.0, 1e-12);  // the basis is orthonormal
  EXPECT_EQ(solveXYOffset({}, 6.0, 0.01).rank, 0);
}

// A few samples matched to the wrong edge (3 cm off) are dropped by the re-estimate; without the
// gate they pull the estimate by their share.
TEST(SolveXYOffset, TheGateDropsOutliers) {
  std::vector<EdgeConstraint> cs;
  for (int k = 0; k < 30; ++k) cs.push_back({Eigen::Vector2d(1, 0), 0.004});
  for (int k = 0; k < 30; ++k) cs.push_back({Eigen::Vector2d(0, 1), 0.0});
  for (int k = 0; k < 5; ++k) cs.push_back({Eigen::Vector2d(1, 0), 0.034});
  const XYOffsetEstimate gated = solveXYOffset(cs, 6.0, 0.01), all = solveXYOffset(cs, 6.0, 0.0);
  EXPECT_EQ(gated.used, 60);
  EXPECT_NEAR(gated.t.x(), 0.004, 1e-12);
  EXPECT_NEAR(all.t.x(), (30 * 0.004 + 5 * 0.034) / 35.0, 1e-12);
}

// The facing edges near a frame edge's samples, then each sample's crossing along its normal.
bool offsetTo(const EdgeSample& e, const Ring2& outline, double max_dist, double max_angle_deg, double& s) {
  std::vector<OutlineEdge> edges;
  facingEdges(outline, e.n, std::cos(max_angle_deg * M_PI / 180), e.p.array() - max_dist, e.p.array() + max_dist, edges);
  return offsetAlongNormal(e, edges, max_dist, s);
}

TEST(FacingEdges, KeepsTheEdgesFacingTheSameWayNearTheSamples) {
  const Ring2 map = rect(0.0, 0.0, 1.0, 0.5);  // edges: bottom (0 -1), right (1 0), top (0 1), left (-1 0)
  std::vector<OutlineEdge> e;
  facingEdges(map, {1, 0}, std::cos(0.2), {-10, -10}, {10, 10}, e);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].a, Eigen::Vector2d(1.0, 0.0));
  EXPECT_EQ(e[0].b, Eigen::Vector2d(1.0, 0.5));
  e.clear();
  facingEdges(map, {0, 1}, std::cos(0.2), {-10, -10}, {10, 10}, e);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].a, Eigen::Vector2d(1.0, 0.5));
  e.clear();
  facingEdges(map, {1, 0}, std::cos(0.2), {1.1, 0.0}, {1.2, 0.5}, e);  // the right edge is outside the box
  EXPECT_TRUE(e.empty());
  facingEdges(map, {std::cos(0.3), std::sin(0.3)}, std::cos(0.2), {-10, -10}, {10, 10}, e);  // 17 deg off every edge
  EXPECT_TRUE(e.empty());
}

TEST(OffsetAlongNormal, MeasuresAlongTheNormalToTheEdgeFacingTheSameWay) {
  const Ring2 map = rect(0.0, 0.0, 1.0, 0.5);
  double s = 0.0;
  // A sample on the frame's right edge, 12 mm right of the map's: the map edge is -12 mm along n.
  ASSERT_TRUE(offsetTo({{1.012, 0.2}, {1, 0}}, map, 0.04, 15, s));
  EXPECT_NEAR(s, -0.012, 1e-12);
  // The same point facing left matches no edge (the map's left edge is 1 m away, the right one
  // faces the other way).
  EXPECT_FALSE(offsetTo({{1.012, 0.2}, {-1, 0}}, map, 0.04, 15, s));
  // Beyond max_dist, or past the end of the edge: none.
  EXPECT_FALSE(offsetTo({{1.05, 0.2}, {1, 0}}, map, 0.04, 15, s));
  EXPECT_FALSE(offsetTo({{1.01, 0.6}, {1, 0}}, map, 0.04, 15, s));
  // An oblique edge (10 deg) within the angle: the crossing along n, not the perpendicular foot.
  const double a = 10 * M_PI / 180;
  const Ring2 tilted = {{0, 0}, {1, 0}, {1 + 0.5 * std::tan(a), 0.5}, {0, 0.5}};
  ASSERT_TRUE(offsetTo({{1.0, 0.25}, {1, 0}}, tilted, 0.1, 15, s));
  EXPECT_NEAR(s, 0.25 * std::tan(a), 1e-12);
  EXPECT_FALSE(offsetTo({{1.0, 0.25}, {1, 0}}, tilted, 0.1, 5, s));
  // Two candidates (a notch): the nearer crossing.
  const std::vector<OutlineEdge> two = {{{1.0, 0.0}, {1.0, 0.5}}, {{1.03, 0.0}, {1.03, 0.5}}};
  ASSERT_TRUE(offsetAlongNormal({{1.02, 0.2}, {1, 0}}, two, 0.04, s));
  EXPECT_NEAR(s, 0.01, 1e-12);
}

// Climbing: a tread's nosing and open sides drop off (the floor or the tread below is seen
// beyond them); its back edge meets the next riser, nearer than the plane: not a drop-off.
TEST(DropEdgeSamples, AscendingATreadsNosingAndSidesDropOffItsBackDoesNot) {
  const polygmap::testing::BoxStairs s;
  const CameraIntrinsics K = smallCamera();
  const Pose T_wc = polygmap::testing::lookingDown({0.0, 0.0, 1.2}, 50.0);
  polygmap::testing::NoiseModel noise;
  const DepthImage img = polygmap::testing::renderStairs(s, K, T_wc, noise, 3);
  MapParams p;
  p.xy_edge_samples = 1000;  // every 2 cm
  std::vector<EdgeSample> out;
  const Ring2 ring = treadRing(s, 1);
  const int n = dropEdgeSamples(ring, Eigen::Vector3d::UnitZ(), s.height(1), viewOf(img, K, T_wc), p, out);
  ASSERT_EQ(n, static_cast<int>(out.size()));
  int front = 0, sides = 0;
  for (const EdgeSample& e : out) {
    EXPECT_NEAR(std::abs((e.p - ring[(e.edge + 3) % 4]).x() * (ring[e.edge] - ring[(e.edge + 3) % 4]).y() -
                         (e.p - ring[(e.edge + 3) % 4]).y() * (ring[e.edge] - ring[(e.edge + 3) % 4]).x()),
                0.0, 1e-12)
        << "a sample off its edge " << e.edge;
    if (e.n.isApprox(Eigen::Vector2d(-1, 0))) {
      ++front;
      EXPECT_NEAR(e.p.x(), ring[0].x(), 1e-12);  // on the nosing
    } else {
      EXPECT_NEAR(std::abs(e.n.y()), 1.0, 1e-12) << "a sample on the back edge at " << e.p.transpose();
      ++sides;
    }
  }
  // The 1 m nosing: samples every 2 cm clear of its ends by 2 cm (49), all in view.
  EXPECT_EQ(front, 49);
  EXPECT_GT(sides, 0);
  // At most 12 per edge, spread evenly from 2 cm to 98 cm along the nosing.
  p.xy_edge_samples = 12;
  out.clear();
  dropEdgeSamples(ring, Eigen::Vector3d::UnitZ(), s.height(1), viewOf(img, K, T_wc), p, out);
  std::vector<double> ys;
  for (const EdgeSample& e : out) {
    if (e.n.isApprox(Eigen::Vector2d(-1, 0))) ys.push_back(e.p.y());
  }
  ASSERT_EQ(ys.size(), 12u);
  std::sort(ys.begin(), ys.end());
  EXPECT_NEAR(ys.front(), ring[0].y() + 0.02, 1e-9);
  EXPECT_NEAR(ys.back(), ring[3].y() - 0.02, 1e-9);
  for (size_t k = 1; k < ys.size(); ++k) EXPECT_NEAR(ys[k] - ys[k - 1], 0.96 / 11, 1e-9);
  // No view: no samples.
  DepthView none = viewOf(img, K, T_wc);
  none.depth = nullptr;
  out.clear();
  EXPECT_EQ(dropEdgeSamples(ring, Eigen::Vector3d::UnitZ(), s.height(1), none, p, out), 0);
}

// Descending: the lower tread's back is hidden under the nosing above; where its visible part
// ends the plane's continuation is hidden by that nosing (nearer), so the occlusion edge, which
// moves with the camera, is never used. Its nosing (the far edge) drops off.
TEST(DropEdgeSamples, DescendingTheOcclusionEdgeIsNotADropOff) {
  const polygmap::testing::BoxStairs s;
  const CameraIntrinsics K = smallCamera();
  const Pose T_wc = polygmap::testing::lookingDown({1.9, 0.0, 1.8}, 50.0, M_PI);
  polygmap::testing::NoiseModel noise;
  const DepthImage img = polygmap::testing::renderStairs(s, K, T_wc, noise, 4);
  double x0, x1, y0, y1;
  s.treadExtent(2, x0, x1, y0, y1);
  // The shadow of tread 3's nosing on tread 2 from this camera: rise x distance / height, 8.8 cm.
  const double shadow = s.rise * (T_wc.translation.x() - x1) / (T_wc.translation.z() - s.height(3));
  ASSERT_GT(shadow, 0.06);
  const Ring2 visible = rect(x0, y0, x1 - shadow + 0.007, y1);
  std::vector<EdgeSample> out;
  dropEdgeSamples(visible, Eigen::Vector3d::UnitZ(), s.height(2), viewOf(img, K, T_wc), MapParams{}, out);
  int nosing = 0;
  for (const EdgeSample& e : out) {
    EXPECT_FALSE(e.n.isApprox(Eigen::Vector2d(1, 0))) << "the occlusion edge sampled at " << e.p.transpose();
    nosing += e.n.isApprox(Eigen::Vector2d(-1, 0));
  }
  EXPECT_EQ(nosing, MapParams{}.xy_edge_samples);  // all of them
}

// A standing robot's map of a 4-step flight; then its odometry jumps by d (the frames' polygons
// and camera move by d, the image is the same). The map is not moved; odometryXYOffset is d, in
// both directions (the nosings give x, the open sides y).
TEST(PolygonMapXYOffset, FollowsAnOdometryShiftAndLeavesTheMapAlone) {
  const polygmap::testing::BoxStairs s;
  const CameraIntrinsics K = smallCamera();
  const Pose T_wc = polygmap::testing::lookingDown({0.0, 0.0, 1.2}, 50.0);
  const DepthImage img = polygmap::testing::renderStairs(s, K, T_wc, polygmap::testing::NoiseModel{}, 5);
  MapParams p;
  p.xy_smoothing_time = 0.0;  // each frame's estimate as it is
  p.vote_memory = 0;          // the map keeps its first frames' outline
  PolygonMap map(p), plain([&] {
    MapParams q = p;
    q.estimate_xy_offset = false;
    return q;
  }());
  std::mt19937 rng(9);
  std::normal_distribution<double> jitter(0.0, 0.002);
  const Eigen::Vector2d d(0.015, -0.01);
  for (int f = 0; f < 40; ++f) {
    const Eigen::Vector2d shift = f < 30 ? Eigen::Vector2d::Zero() : d;
    MapFrame frame;
    frame.stamp = f / 30.0;
    for (int k = 1; k <= s.steps; ++k) {
      Ring2 r = shifted(treadRing(s, k), shift);
      for (auto& v : r) v += Eigen::Vector2d(jitter(rng), jitter(rng));
      Polygon3 poly;
      for (const auto& v : r) poly.vertices.emplace_back(v.x(), v.y(), s.height(k));
      poly.normal = Eigen::Vector3d::UnitZ();
      poly.offset = s.height(k);
      frame.polygons.push_back(poly);
    }
    Pose cam = T_wc;
    cam.translation.head<2>() += shift;
    frame.view = viewOf(img, K, cam);
    const MapUpdateStats st = map.addFrame(frame);
    plain.addFrame(frame);
    if (f == 0) EXPECT_EQ(st.xy_rank, 0);  // nothing to compare with yet
    if (f > 0 && f < 30) {
      EXPECT_EQ(st.xy_rank, 2);
      EXPECT_LT(st.xy_estimate.norm(), 0.003) << "frame " << f;
    }
  }
  EXPECT_NEAR(map.odometryXYOffset().x(), d.x(), 0.002);
  EXPECT_NEAR(map.odometryXYOffset().y(), d.y(), 0.002);
  ASSERT_EQ(map.size(), plain.size());
  for (auto a = map.entries().begin(), b = plain.entries().begin(); a != map.entries().end(); ++a, ++b) {
    EXPECT_EQ(a->second.outline, b->second.outline);
  }
  EXPECT_EQ(plain.odometryXYOffset(), Eigen::Vector2d::Zero());
  map.clear();
  EXPECT_EQ(map.odometryXYOffset(), Eigen::Vector2d::Zero());
}

// Without depth views there are no drop-off edges: the offset is never estimated.
TEST(PolygonMapXYOffset, NeedsTheFramesDepthView) {
  PolygonMap map;
  for (int f = 0; f < 10; ++f) {
    MapFrame frame;
    frame.stamp = 0.1 * f;
    Polygon3 poly;
    for (const auto& v : rect(0.3 + 0.01 * f, -0.5, 0.6, 0.5)) poly.vertices.emplace_back(v.x(), v.y(), 0.1);
    poly.normal = Eigen::Vector3d::UnitZ();
    poly.offset = 0.1;
    frame.polygons.push_back(poly);
    EXPECT_EQ(map.addFrame(frame).xy_rank, 0);
  }
  EXPECT_EQ(map.odometryXYOffset(), Eigen::Vector2d::Zero());
}
