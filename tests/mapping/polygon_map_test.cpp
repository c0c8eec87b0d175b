#include "polygmap/mapping/polygon_map.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "polygmap/core/error.hpp"

using namespace polygmap;
using namespace polygmap::mapping;

namespace {

Ring2 rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

Polygon3 horizontal(const Ring2& r, double z) {
  Polygon3 p;
  for (const auto& v : r) p.vertices.emplace_back(v.x(), v.y(), z);
  p.normal = Eigen::Vector3d::UnitZ();
  p.offset = z;
  p.area = std::abs(signedArea(r));
  return p;
}

// A tread's observation: outline jittered by up to `xy` per vertex, height by `dz`.
Polygon3 observe(const Ring2& r, double z, std::mt19937& rng, double xy, double dz) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Ring2 j = r;
  for (auto& v : j) v += Eigen::Vector2d(xy * u(rng), xy * u(rng));
  return horizontal(j, z + dz * u(rng));
}

const MapPolygon* only(const PolygonMap& m) { return m.size() == 1 ? &m.entries().begin()->second : nullptr; }

// Stair treads: run 0.30, rise 0.10, 1 m wide, tread k at x in [0.3 k, 0.3 (k + 1)].
Ring2 tread(int k) { return rect(0.3 * k, -0.5, 0.3 * (k + 1), 0.5); }
double treadZ(int k) { return 0.1 * k; }

}  // namespace

TEST(PolygonMap, DuplicatesAreMergedIntoOnePolygon) {
  PolygonMap map;
  std::mt19937 rng(1);
  for (int f = 0; f < 20; ++f) {
    MapFrame frame;
    frame.stamp = 0.1 * f;
    frame.polygons.push_back(observe(tread(2), treadZ(2), rng, 0.004, 0.002));
    map.addFrame(frame);
  }
  const MapPolygon* m = only(map);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->observations, 20);
  EXPECT_TRUE(m->confirmed);
  EXPECT_NEAR(m->polygon.heightAt(0.75, 0.0), 0.2, 0.002);
  EXPECT_NEAR(m->last_seen, 1.9, 1e-12);
  EXPECT_NEAR(m->first_seen, 0.0, 1e-12);
  // The union of jittered copies grows by at most the jitter.
  EXPECT_GT(iouXY(m->outline, tread(2)), 0.95);
  for (const auto& v : m->polygon.vertices) EXPECT_NEAR(v.z(), m->polygon.heightAt(v.x(), v.y()), 1e-9);
}

TEST(PolygonMap, TwoInOneFrameCountAsOneObservation) {
  PolygonMap map;
  MapFrame frame;
  frame.stamp = 1.0;
  frame.polygons = {horizontal(rect(0, 0, 0.6, 1), 0.1), horizontal(rect(0.4, 0, 1, 1), 0.1)};
  const auto s = map.addFrame(frame);
  EXPECT_EQ(s.created, 1);
  EXPECT_EQ(s.merged, 1);
  ASSERT_NE(only(map), nullptr);
  EXPECT_EQ(only(map)->observations, 1);
  EXPECT_NEAR(only(map)->polygon.area, 1.0, 1e-6);
}

TEST(PolygonMap, AdjacentTreadsAreNeverMerged) {
  PolygonMap map;
  std::mt19937 rng(2);
  for (int f = 0; f < 15; ++f) {
    MapFrame frame;
    frame.stamp = 0.1 * f;
    // Outlines jittered by 1 cm, so neighbouring treads overlap in XY along their shared edge.
    for (int k = 0; k < 6; ++k) frame.polygons.push_back(observe(tread(k), treadZ(k), rng, 0.01, 0.003));
    map.addFrame(frame);
  }
  ASSERT_EQ(map.size(), 6u);
  for (const auto& [id, m] : map.entries()) {
    const Eigen::Vector2d c = ringCentroid(m.outline);
    const int k = static_cast<int>(std::floor(c.x() / 0.3));
    EXPECT_NEAR(m.polygon.heightAt(c.x(), c.y()), treadZ(k), 0.003) << "tread " << k;
    EXPECT_GT(iouXY(m.outline, tread(k)), 0.9) << "tread " << k;
    EXPECT_EQ(m.observations, 15);
  }
}

TEST(PolygonMap, InjectedHeightDriftIsCorrected) {
  PolygonMap map;
  std::mt19937 rng(3);
  auto frame = [&](double t, int first, int last, double drift) {
    MapFrame f;
    f.stamp = t;
    for (int k = first; k <= last; ++k) f.polygons.push_back(observe(tread(k), treadZ(k) + drift, rng, 0.003, 0.002));
    return map.addFrame(f);
  };
  for (int f = 0; f < 5; ++f) frame(0.1 * f, 0, 3, 0.0);
  // The odometry now reports every height 3 cm too high, and the robot sees two new treads.
  double last_drift = 0.0;
  for (int f = 5; f < 20; ++f) last_drift = frame(0.1 * f, 2, 5, 0.03).drift;
  EXPECT_NEAR(last_drift, 0.03, 0.004);
  ASSERT_EQ(map.size(), 6u);
  for (const auto& [id, m] : map.entries()) {
    const Eigen::Vector2d c = ringCentroid(m.outline);
    const int k = static_cast<int>(std::floor(c.x() / 0.3));
    EXPECT_NEAR(m.polygon.heightAt(c.x(), c.y()), treadZ(k), 0.005) << "tread " << k;
  }
}

TEST(PolygonMap, DriftCorrectionCanBeSwitchedOff) {
  MapParams p;
  p.correct_drift = false;
  PolygonMap map(p);
  for (int f = 0; f < 2; ++f) {
    MapFrame fr;
    fr.stamp = f;
    fr.polygons.push_back(horizontal(tread(1), treadZ(1) + 0.03 * f));
    const auto s = map.addFrame(fr);
    EXPECT_EQ(s.drift, 0.0);
  }
  ASSERT_NE(only(map), nullptr);
  // Equal weights: the plane settles half-way.
  EXPECT_NEAR(only(map)->polygon.heightAt(0.45, 0), 0.115, 1e-6);
}

TEST(PolygonMap, UnionKeepsLShapeAndWedge) {
  // An L-shaped landing seen in two halves, and a spiral step's wedge seen in two overlapping
  // angular pieces: the union keeps both shapes; the reference's convex hull does not.
  const Ring2 arm1 = rect(0, 0, 1.2, 0.5), arm2 = rect(0, 0, 0.5, 1.2);
  const Ring2 L{{0, 0}, {1.2, 0}, {1.2, 0.5}, {0.5, 0.5}, {0.5, 1.2}, {0, 1.2}};
  auto wedge = [](double a0, double a1, double r0, double r1) {
    Ring2 w;
    for (int i = 0; i <= 8; ++i) {
      const double a = a0 + (a1 - a0) * i / 8;
      w.emplace_back(r1 * std::cos(a), r1 * std::sin(a));
    }
    for (int i = 8; i >= 0; --i) {
      const double a = a0 + (a1 - a0) * i / 8;
      w.emplace_back(r0 * std::cos(a), r0 * std::sin(a));
    }
    return w;
  };
  const Ring2 W = wedge(0.0, 0.5, 0.3, 1.2);
  double union_wedge_iou = 0.0;
  for (const std::string shape : {"union", "convex_hull"}) {
    MapParams p;
    p.merge_shape = shape;
    PolygonMap landing(p), step(p);
    for (int f = 0; f < 4; ++f) {
      MapFrame a;
      a.stamp = f;
      a.polygons.push_back(horizontal(f % 2 ? arm1 : arm2, 0.5));
      landing.addFrame(a);
      MapFrame b;
      b.stamp = f;
      b.polygons.push_back(horizontal(f % 2 ? wedge(0.0, 0.3, 0.3, 1.2) : wedge(0.2, 0.5, 0.3, 1.2), 1.0));
      step.addFrame(b);
    }
    ASSERT_NE(only(landing), nullptr);
    ASSERT_NE(only(step), nullptr);
    const double iou_l = iouXY(only(landing)->outline, L), iou_w = iouXY(only(step)->outline, W);
    if (shape == "union") {
      EXPECT_GT(iou_l, 0.99);
      EXPECT_GT(iou_w, 0.98);
      union_wedge_iou = iou_w;
    } else {
      EXPECT_LT(iou_l, 0.85);  // the hull fills the L's notch
      // A 0.5 rad wedge is nearly convex (only its inner arc's sagitta is lost): both fit it.
      EXPECT_GT(iou_w, 0.98);
      EXPECT_GT(union_wedge_iou, 0.98);
    }
  }
}

TEST(PolygonMap, DegenerateInputIsRejectedAndCounted) {
  PolygonMap map;
  MapFrame f;
  f.stamp = 0;
  Polygon3 two = horizontal({{0, 0}, {1, 0}}, 0.1);
  Polygon3 nan = horizontal(rect(0, 0, 1, 1), 0.1);
  nan.vertices[1].x() = std::numeric_limits<double>::quiet_NaN();
  Polygon3 line = horizontal({{0, 0}, {1, 0}, {2, 0}}, 0.1);
  Polygon3 bowtie = horizontal({{0, 0}, {1, 1}, {1, 0}, {0, 1}}, 0.1);
  Polygon3 tiny = horizontal(rect(0, 0, 0.01, 0.01), 0.1);
  Polygon3 nan_plane = horizontal(rect(0, 0, 1, 1), 0.1);
  nan_plane.offset = std::numeric_limits<double>::quiet_NaN();
  f.polygons = {two, nan, line, bowtie, tiny, nan_plane, horizontal(rect(3, 3, 4, 4), 0.1)};
  const auto s = map.addFrame(f);
  EXPECT_EQ(s.input, 7);
  EXPECT_EQ(s.accepted, 1);
  EXPECT_EQ(s.rejected, 6);
  EXPECT_EQ(s.rejected_by[static_cast<int>(PolygonDefect::TooFewVertices)], 1);
  EXPECT_EQ(s.rejected_by[static_cast<int>(PolygonDefect::NonFinite)], 2);
  EXPECT_EQ(s.rejected_by[static_cast<int>(PolygonDefect::Collinear)], 1);
  EXPECT_EQ(s.rejected_by[static_cast<int>(PolygonDefect::SelfIntersecting)], 1);
  EXPECT_EQ(s.rejected_by[static_cast<int>(PolygonDefect::None)], 1);  // too small
  EXPECT_EQ(map.size(), 1u);
  EXPECT_EQ(map.totals().rejected, 6);
}

TEST(PolygonMap, BadStampsThrow) {
  PolygonMap map;
  MapFrame f;
  f.stamp = 2.0;
  map.addFrame(f);
  f.stamp = 1.0;
  EXPECT_THROW(map.addFrame(f), InputError);
  f.stamp = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(map.addFrame(f), InputError);
}

TEST(PolygonMap, UnconfirmedPolygonsExpire) {
  PolygonMap map;  // confirm after 2 frames, within 1 s
  MapFrame f;
  f.stamp = 0.0;
  f.polygons = {horizontal(tread(0), 0.0), horizontal(rect(5, 5, 5.3, 5.3), 0.4)};  // the second: a ghost
  map.addFrame(f);
  EXPECT_EQ(map.size(), 2u);
  EXPECT_EQ(map.polygons().size(), 0u);      // nothing confirmed yet
  EXPECT_EQ(map.polygons(true).size(), 2u);  // all, tentative included
  for (int k = 1; k <= 15; ++k) {
    MapFrame g;
    g.stamp = 0.1 * k;
    g.polygons = {horizontal(tread(0), 0.0)};
    const auto s = map.addFrame(g);
    if (k == 11) {
      EXPECT_EQ(s.removed_unconfirmed, 1);
    }
  }
  ASSERT_EQ(map.size(), 1u);
  EXPECT_TRUE(map.entries().begin()->second.confirmed);
  EXPECT_EQ(map.totals().removed_unconfirmed, 1);
}

namespace {
// A camera 1.5 m above the origin looking straight down (optical z = world -z).
DepthView downwardView(const DepthImage& depth) {
  DepthView v;
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // optical x = world x, optical y = -world y, optical z = -world z
  v.T_world_cam = Pose(R, Eigen::Vector3d(0, 0, 1.5));
  v.intrinsics = CameraIntrinsics{};
  v.depth = &depth;
  return v;
}
}  // namespace

TEST(PolygonMap, PolygonsSeenThroughAreRemoved) {
  MapParams p;
  p.confirm_observations = 1;
  PolygonMap map(p);
  MapFrame f;
  f.stamp = 0;
  // A phantom slab 0.8 m up under the camera, and a real floor patch at 0.
  f.polygons = {horizontal(rect(-0.2, -0.2, 0.2, 0.2), 0.8), horizontal(rect(0.5, -0.2, 0.9, 0.2), 0.0)};
  map.addFrame(f);
  ASSERT_EQ(map.size(), 2u);
  // The camera then sees only the floor (depth 1.5 m everywhere): the ray through the phantom
  // reaches 0.7 m farther than it.
  DepthImage depth;
  depth.depth = cv::Mat1f(480, 640, 1.5f);
  for (int k = 1; k <= 3; ++k) {
    MapFrame g;
    g.stamp = 0.1 * k;
    g.view = downwardView(depth);
    const auto s = map.addFrame(g);
    EXPECT_EQ(s.removed_seen_through, k == 3 ? 1 : 0);
  }
  ASSERT_EQ(map.size(), 1u);
  EXPECT_NEAR(map.entries().begin()->second.polygon.heightAt(0.7, 0), 0.0, 1e-9);
  // Occlusion is not contradiction: a box nearer than the floor patch hides it, it stays.
  depth.depth.setTo(0.5f);
  for (int k = 4; k <= 8; ++k) {
    MapFrame g;
    g.stamp = 0.1 * k;
    g.view = downwardView(depth);
    map.addFrame(g);
  }
  EXPECT_EQ(map.size(), 1u);
}

TEST(PolygonMap, FrameCostDependsOnNearbyPolygonsOnly) {
  // A map of n scattered patches; a frame over one spot examines the same few polygons
  // whatever n is.
  std::vector<int> examined;
  for (int n : {50, 1000}) {
    MapParams p;
    p.confirm_observations = 1;
    PolygonMap map(p);
    MapFrame f;
    f.stamp = 0;
    const int side = static_cast<int>(std::ceil(std::sqrt(n)));
    for (int i = 0; i < n; ++i) {
      const double x = 1.0 * (i % side), y = 1.0 * (i / side);
      f.polygons.push_back(horizontal(rect(x, y, x + 0.5, y + 0.5), 0.1 * (i % 3)));
    }
    map.addFrame(f);
    ASSERT_EQ(map.size(), static_cast<size_t>(n));
    MapFrame g;
    g.stamp = 0.1;
    g.polygons.push_back(horizontal(rect(3.1, 3.1, 3.4, 3.4), 0.1 * ((3 * side + 3) % 3)));
    const auto s = map.addFrame(g);
    EXPECT_EQ(s.merged, 1);
    examined.push_back(s.candidates_examined);
    EXPECT_EQ(map.query({3.0, 3.0}, {3.2, 3.2}).size(), 1u);
  }
  EXPECT_EQ(examined[0], examined[1]);
  EXPECT_LE(examined[1], 2);
}

TEST(PolygonMap, PolygonsFarBehindAreDropped) {
  MapParams p;
  p.confirm_observations = 1;
  p.drop_radius = 3.0;
  p.sweep_per_frame = 4;
  PolygonMap map(p);
  MapFrame f;
  f.stamp = 0;
  for (int i = 0; i < 10; ++i) f.polygons.push_back(horizontal(rect(i, 0, i + 0.5, 0.5), 0.0));  // x = 0..9.5
  map.addFrame(f);
  // The robot at x = 6 heading +x: patches ending before x = 3 are > 3 m behind.
  int dropped = 0;
  for (int k = 1; k <= 5; ++k) {
    MapFrame g;
    g.stamp = 0.1 * k;
    g.T_world_base = Pose::fromXYZYaw(6.0, 0.25, 0.8, 0.0);
    const auto s = map.addFrame(g);
    EXPECT_LE(s.removed_far, 4);  // amortised: at most sweep_per_frame looked at
    dropped += s.removed_far;
  }
  EXPECT_EQ(dropped, 3);  // patches at x = 0, 1, 2 (their far edge < 3)
  EXPECT_EQ(map.size(), 7u);
  for (const auto& [id, m] : map.entries()) EXPECT_GE(m.bb_max.x(), 3.0 - 1e-9);
}

TEST(PolygonMap, PublishedOutlinesCanBeShrunk) {
  MapParams p;
  p.confirm_observations = 1;
  p.publish_shrink = 0.01;
  PolygonMap map(p);
  MapFrame f;
  f.stamp = 0;
  f.polygons = {horizontal(tread(1), treadZ(1)), horizontal(rect(3, 3, 3.015, 3.5), 0.0)};  // the second: 1.5 cm wide
  map.addFrame(f);
  EXPECT_EQ(map.size(), 2u);
  const auto out = map.polygons();
  ASSERT_EQ(out.size(), 1u);  // the sliver is narrower than twice the shrink
  EXPECT_NEAR(out[0].area, 0.28 * 0.98, 1e-6);
  EXPECT_NEAR(map.entries().begin()->second.polygon.area, 0.3, 1e-6);  // the map keeps the union
}
