#include "polygmap/mapping/polygon_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "polygmap/core/error.hpp"
#include "polygmap/mapping/vote_kernels.hpp"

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

// Adds a frame holding the one polygon p.
MapUpdateStats addOne(PolygonMap& map, double stamp, const Polygon3& p) {
  MapFrame frame;
  frame.stamp = stamp;
  frame.polygons.push_back(p);
  return map.addFrame(frame);
}

// Stair treads: run 0.30, rise 0.10, 1 m wide, tread k at x in [0.3 k, 0.3 (k + 1)].
Ring2 tread(int k) { return rect(0.3 * k, -0.5, 0.3 * (k + 1), 0.5); }
double treadZ(int k) { return 0.1 * k; }

// A map polygon's tread (k: tread(k) holds its centroid) and its height error there, m.
double treadHeightError(const MapPolygon& m, int& k) {
  const Eigen::Vector2d c = ringCentroid(m.outline);
  k = static_cast<int>(std::floor(c.x() / 0.3));
  return m.polygon.heightAt(c.x(), c.y()) - treadZ(k);
}

}  // namespace

TEST(PolygonMap, DuplicatesAreMergedIntoOnePolygon) {
  PolygonMap map;
  std::mt19937 rng(1);
  for (int f = 0; f < 20; ++f) {
    addOne(map, 0.1 * f, observe(tread(2), treadZ(2), rng, 0.004, 0.002));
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
    int k = 0;
    EXPECT_NEAR(treadHeightError(m, k), 0.0, 0.003) << "tread " << k;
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
  // The map settles (drift_settle_time 1 s: estimated, not removed)...
  for (int f = 0; f < 12; ++f) {
    const auto st = frame(0.1 * f, 0, 3, 0.0);
    if (f < 10) {
      EXPECT_EQ(st.drift, 0.0);
    }
  }
  // ... then the odometry reports every height 3 cm too high, and the robot sees two new treads.
  double last_drift = 0.0;
  for (int f = 12; f < 27; ++f) last_drift = frame(0.1 * f, 2, 5, 0.03).drift;
  EXPECT_NEAR(last_drift, 0.03, 0.004);
  ASSERT_EQ(map.size(), 6u);
  for (const auto& [id, m] : map.entries()) {
    int k = 0;
    EXPECT_NEAR(treadHeightError(m, k), 0.0, 0.005) << "tread " << k;
  }
}

// Frames whose polygons share one height error (camera pose jitter: white, sigma 5 mm; the first
// frame's +8 mm) at 30 Hz for 3 s. Removing each frame's drift from the first frame on (the
// reference, drift_settle_time 0) corrects every frame to the map, so the map keeps the first
// frame's +8 mm for good (the premise, asserted); settling first, the map is their average.
TEST(PolygonMap, HeightNoiseCommonToAFrameIsAveragedNotLockedIn) {
  auto worstHeightError = [](double settle) {
    MapParams p;
    p.drift_settle_time = settle;
    PolygonMap map(p);
    std::mt19937 rng(11);
    std::normal_distribution<double> jitter(0.0, 0.005);
    for (int f = 0; f < 90; ++f) {
      const double e = f == 0 ? 0.008 : jitter(rng);
      MapFrame frame;
      frame.stamp = f / 30.0;
      for (int k = 0; k < 4; ++k) frame.polygons.push_back(observe(tread(k), treadZ(k) + e, rng, 0.003, 0.001));
      const auto s = map.addFrame(frame);
      if (f > 0) {
        EXPECT_EQ(s.drift, frame.stamp < settle ? 0.0 : s.drift_estimate) << "frame " << f;
        EXPECT_NE(s.drift_estimate, 0.0) << "frame " << f;
      }
    }
    EXPECT_EQ(map.size(), 4u);
    double worst = 0.0;
    for (const auto& [id, m] : map.entries()) {
      int k = 0;
      worst = std::max(worst, std::abs(treadHeightError(m, k)));
    }
    return worst;
  };
  EXPECT_GT(worstHeightError(0.0), 0.007);  // locked to the first frame
  EXPECT_LT(worstHeightError(MapParams{}.drift_settle_time), 0.002);
}

// The odometry drifts up at 2 mm/s, each frame's polygons carry 5 mm of white camera jitter on
// top (30 Hz, 4 s). The map keeps its heights; odometryHeightOffset follows the drift within
// its lag (2 mm/s x 0.5 s) and the jitter left after the low-pass (sd ~0.9 mm), where one
// frame's estimate (drift_smoothing_time 0) is off by the jitter itself.
TEST(PolygonMap, TheOdometrysHeightAboveTheMapIsTrackedSmoothly) {
  auto run = [](double tau, double& worst_after_2s) {
    MapParams p;
    p.drift_smoothing_time = tau;
    PolygonMap map(p);
    std::mt19937 rng(5);
    std::normal_distribution<double> jitter(0.0, 0.005);
    worst_after_2s = 0.0;
    double drift = 0.0;
    for (int f = 0; f < 120; ++f) {
      const double t = f / 30.0;
      drift = 0.002 * t;
      MapFrame frame;
      frame.stamp = t;
      const double e = drift + jitter(rng);
      for (int k = 0; k < 4; ++k) frame.polygons.push_back(observe(tread(k), treadZ(k) + e, rng, 0.003, 0.001));
      map.addFrame(frame);
      // The frames' height above the map: the drift less the map's own height error (it
      // averaged the drift of its first, settling second in).
      double map_error = 0.0;
      for (const auto& [id, m] : map.entries()) {
        int k = 0;
        map_error += treadHeightError(m, k) / static_cast<double>(map.size());
      }
      if (t >= 2.0) worst_after_2s = std::max(worst_after_2s, std::abs(map.odometryHeightOffset() - (drift - map_error)));
    }
    for (const auto& [id, m] : map.entries()) {
      int k = 0;
      EXPECT_NEAR(treadHeightError(m, k), 0.0, 0.003) << "tread " << k << ", tau " << tau;
    }
  };
  double smoothed = 0.0, raw = 0.0;
  run(MapParams{}.drift_smoothing_time, smoothed);
  run(0.0, raw);
  EXPECT_LT(smoothed, 0.0035);
  EXPECT_GT(raw, 0.008);  // the premise: one frame's estimate carries its jitter
  PolygonMap fresh;
  EXPECT_EQ(fresh.odometryHeightOffset(), 0.0);
}

// A frame that sees only the far strip of a mapped tread, its plane right at the strip's centroid
// but tilted 1 deg (what a thin, far observation's fit gives): merged, it must move the tread's
// height by what it says where it is determined, not by its tilt carried 12 cm to the tread's
// centroid (2.1 mm per frame; 30 such frames took the map 0.73 mm up before the height was
// taken at the frame polygon's own centroid).
TEST(PolygonMap, ATiltedPartialViewMovesTheHeightOnlyByWhatItMeasures) {
  MapParams p;
  p.correct_drift = false;  // the plane merge alone: no drift, and the union keeps the tread's
  p.merge_shape = "union";  // outline (votes would carve the strip's surroundings out of it)
  PolygonMap map(p);
  for (int f = 0; f < 10; ++f) addOne(map, 0.1 * f, horizontal(rect(0.0, 0.0, 0.3, 1.0), 0.2));
  const double th = 1.0 * M_PI / 180.0;
  for (int f = 10; f < 40; ++f) {
    Polygon3 strip;
    const Eigen::Vector3d c(0.275, 0.5, 0.2);  // the strip's centroid, on the true plane
    strip.normal = Eigen::Vector3d(std::sin(th), 0.0, std::cos(th));
    strip.offset = strip.normal.dot(c);
    for (const auto& v : rect(0.25, 0.0, 0.3, 1.0)) strip.vertices.emplace_back(v.x(), v.y(), c.z() - std::tan(th) * (v.x() - c.x()));
    strip.area = 0.05;
    addOne(map, 0.1 * f, strip);
  }
  ASSERT_NE(only(map), nullptr);
  EXPECT_NEAR(only(map)->polygon.heightAt(0.15, 0.5), 0.2, 2e-4);  // 0.13 mm (0.73 before)
}

// A frame 1 cm above the map and pitched 0.57 deg (10 mm/m) about the robot at x = 0, seeing
// treads 2-5 (centroids 0.75-1.65 m ahead; what a descent's camera sees): the pairs' mean is the
// difference 1.2 m ahead (22 mm), where the pitch error is. The plane fit about the robot,
// minimise sum A (d - a - g u)^2 + (sum A) s^2 g^2, has for equal areas g = theta var(u) /
// (var(u) + s^2) and a = c + theta mean(u) s^2 / (var(u) + s^2): the 1 cm under the robot as
// s -> 0, the mean for s = 0 (switched off) or without a base pose.
TEST(PolygonMap, TheHeightOffsetIsTakenWhereTheRobotStands) {
  const double c = 0.01, th = 0.01;
  auto run = [&](double scale, bool with_base) {
    MapParams p;
    p.merge_shape = "union";  // outlines exactly the treads, so each overlap's centroid is its tread's
    p.drift_tilt_scale = scale;
    PolygonMap map(p);
    MapFrame f0;
    for (int k = 2; k <= 5; ++k) f0.polygons.push_back(horizontal(tread(k), treadZ(k)));
    map.addFrame(f0);
    MapFrame f1;
    f1.stamp = 0.1;
    if (with_base) f1.T_world_base = Pose::fromXYZYaw(0.0, 0.0, 0.7, 0.0);
    for (int k = 2; k <= 5; ++k) {
      Polygon3 q;
      q.normal = Eigen::Vector3d(-th, 0.0, 1.0).normalized();
      for (const auto& v : tread(k)) q.vertices.emplace_back(v.x(), v.y(), treadZ(k) + c + th * v.x());
      q.offset = q.normal.dot(q.vertices.front());
      q.area = std::abs(signedArea(tread(k)));
      f1.polygons.push_back(q);
    }
    return map.addFrame(f1);
  };
  const double mean_u = 1.2, var_u = 0.1125;  // u = 0.75, 1.05, 1.35, 1.65
  const MapUpdateStats off = run(0.0, true);
  EXPECT_EQ(off.drift_pairs, 4);
  EXPECT_NEAR(off.drift_estimate, c + th * mean_u, 1e-9);
  EXPECT_EQ(off.drift_at_robot, off.drift_estimate);
  EXPECT_EQ(run(0.2, false).drift_at_robot, off.drift_estimate);
  for (double s : {0.2, 0.4, 0.001}) {
    const MapUpdateStats st = run(s, true);
    EXPECT_NEAR(st.drift_estimate, off.drift_estimate, 1e-12) << "the frame's own correction stays the mean";
    EXPECT_NEAR(st.drift_at_robot, c + th * mean_u * s * s / (var_u + s * s), 1e-9) << "scale " << s;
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

TEST(PolygonMap, UnionAndVoteKeepLShapeAndWedge) {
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
  for (const std::string shape : {"union", "vote", "convex_hull"}) {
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
    } else if (shape == "vote") {
      // Each half is seen in half the frames; where one half's frames vote "outside" (within
      // vote_margin of their own polygon) the other half's frames vote "inside": 2 of 4 = the
      // threshold, kept. Raster-sized error on the curved and slanted edges.
      EXPECT_GT(iou_l, 0.98) << shape;
      EXPECT_GT(iou_w, 0.97) << shape;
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
  EXPECT_EQ(s.rejected_by[static_cast<int>(PolygonDefect::TooSmall)], 1);
  EXPECT_EQ(s.rejected_by[static_cast<int>(PolygonDefect::None)], 0);
  // Each refusal listed in input order with its reason and perception's area.
  ASSERT_EQ(s.rejections.size(), 6u);
  const PolygonDefect expected[6] = {PolygonDefect::TooFewVertices, PolygonDefect::NonFinite, PolygonDefect::Collinear,
                                     PolygonDefect::SelfIntersecting, PolygonDefect::TooSmall, PolygonDefect::NonFinite};
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(s.rejections[k].index, k);
    EXPECT_EQ(s.rejections[k].reason, expected[k]) << k;
    EXPECT_EQ(s.rejections[k].area, f.polygons[k].area) << k;
  }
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
  // A non-finite base pose (it places the height offset and the far-behind sweep) is refused
  // before anything changes: the next frame at 2.5 s is still in order.
  f.stamp = 3.0;
  f.T_world_base = Pose::fromXYZYaw(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.7, 0.0);
  f.polygons.push_back(horizontal(tread(1), treadZ(1)));
  EXPECT_THROW(map.addFrame(f), InputError);
  EXPECT_EQ(map.size(), 0u);
  f.stamp = 2.5;
  f.T_world_base = Pose::fromXYZYaw(0.0, 0.0, 0.7, 0.0);
  EXPECT_NO_THROW(map.addFrame(f));
  EXPECT_EQ(map.size(), 1u);
}

// A depth view whose image does not match its intrinsics is refused before the frame changes
// anything: its polygons are not merged, the stamp is not taken.
TEST(PolygonMap, AMismatchedDepthViewThrowsAndLeavesTheMapAsItWas) {
  PolygonMap map;
  addOne(map, 0.0, horizontal(tread(0), 0.0));
  DepthImage img;
  img.depth = cv::Mat1f(240, 320, 1.0f);  // the intrinsics say 640x480
  MapFrame f;
  f.stamp = 0.1;
  f.polygons.push_back(horizontal(tread(1), 0.1));
  f.view = DepthView{Pose(), CameraIntrinsics{}, &img};
  try {
    map.addFrame(f);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("320x240 but the intrinsics say 640x480"), std::string::npos) << e.what();
  }
  EXPECT_EQ(map.size(), 1u);
  EXPECT_EQ(map.totals().input, 1);
  f.view.reset();
  f.stamp = 0.05;  // still after the last frame taken (0.0)
  EXPECT_NO_THROW(map.addFrame(f));
  EXPECT_EQ(map.size(), 2u);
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

TEST(PolygonMap, ASurfaceSeenThroughOnlyInPartStays) {
  // A tread 0.8 m up whose outline reaches past its true front edge. The camera over it sees
  // only the floor beyond x = 0.1 at the tread's height (depth 1.5 m); the rest of it is hidden
  // (the robot's own legs: invalid depth). About 5 of its 13 samples see through, all of those
  // in view: it stays. When the floor shows through all of it, it goes.
  MapParams p;
  p.confirm_observations = 1;
  PolygonMap map(p);
  Ring2 outline;  // an ellipse around (0.05, 0), 0.9 x 0.6 m
  for (int k = 0; k < 12; ++k) outline.emplace_back(0.05 + 0.45 * std::cos(k * M_PI / 6), 0.3 * std::sin(k * M_PI / 6));
  MapFrame f;
  f.stamp = 0;
  f.polygons = {horizontal(outline, 0.8)};
  map.addFrame(f);
  ASSERT_EQ(map.size(), 1u);
  DepthImage depth;
  depth.depth = cv::Mat1f(480, 640, 0.0f);
  const CameraIntrinsics K{};
  for (int u = 0; u < K.width; ++u) {
    if ((u - K.cx) / K.fx * 0.7 > 0.1) depth.depth.col(u).setTo(1.5f);
  }
  int k = 0;
  for (; k < 6; ++k) {
    MapFrame g;
    g.stamp = 0.1 * (k + 1);
    g.view = downwardView(depth);
    EXPECT_EQ(map.addFrame(g).removed_seen_through, 0) << "frame " << k;
  }
  EXPECT_EQ(map.size(), 1u);
  depth.depth.setTo(1.5f);
  int removed = 0;
  for (; k < 9; ++k) {
    MapFrame g;
    g.stamp = 0.1 * (k + 1);
    g.view = downwardView(depth);
    removed += map.addFrame(g).removed_seen_through;
  }
  EXPECT_EQ(removed, 1);
  EXPECT_EQ(map.size(), 0u);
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

namespace {
double minX(const Ring2& r) {
  double m = 1e300;
  for (const auto& v : r) m = std::min(m, v.x());
  return m;
}
double maxX(const Ring2& r) {
  double m = -1e300;
  for (const auto& v : r) m = std::max(m, v.x());
  return m;
}
double minY(const Ring2& r) {
  double m = 1e300;
  for (const auto& v : r) m = std::min(m, v.y());
  return m;
}
double maxY(const Ring2& r) {
  double m = -1e300;
  for (const auto& v : r) m = std::max(m, v.y());
  return m;
}
}  // namespace

TEST(PolygonMap, VotedOutlineIgnoresOccasionalBleed) {
  // 20 frames of tread 2 ([0.6, 0.9] x [-0.5, 0.5]); 4 of them bleed 4 cm past its front edge.
  // The union keeps the bleed; the vote (threshold 0.5) drops it.
  for (const std::string shape : {"vote", "union"}) {
    MapParams p;
    p.merge_shape = shape;
    PolygonMap map(p);
    std::mt19937 rng(11);
    for (int f = 0; f < 20; ++f) {
      const Ring2 r = f % 5 == 2 ? rect(0.56, -0.5, 0.9, 0.5) : tread(2);
      addOne(map, 0.1 * f, observe(r, treadZ(2), rng, 0.001, 0.001));
    }
    const MapPolygon* m = only(map);
    ASSERT_NE(m, nullptr) << shape;
    if (shape == "vote") {
      EXPECT_NEAR(minX(m->outline), 0.6, 0.003);
      EXPECT_NEAR(maxX(m->outline), 0.9, 0.003);
      EXPECT_GT(iouXY(m->outline, tread(2)), 0.98);
      EXPECT_EQ(m->votes.seen.size(), m->votes.inside.size());
      EXPECT_FALSE(m->votes.empty());
    } else {
      EXPECT_LT(minX(m->outline), 0.565);
      EXPECT_TRUE(m->votes.empty());
    }
  }
}

TEST(PolygonMap, VotedOutlineIsTheConsensusOfNoisyEdges) {
  // Every frame moves each edge of the tread independently by U(-1, 1) cm: the union ends near
  // the extreme (1 cm out), the voted outline near the median (the true edge).
  for (const std::string shape : {"vote", "union"}) {
    MapParams p;
    p.merge_shape = shape;
    PolygonMap map(p);
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> u(-0.01, 0.01);
    for (int f = 0; f < 40; ++f) {
      addOne(map, 0.05 * f, horizontal(rect(0.6 + u(rng), -0.5 + u(rng), 0.9 + u(rng), 0.5 + u(rng)), treadZ(2)));
    }
    const MapPolygon* m = only(map);
    ASSERT_NE(m, nullptr) << shape;
    const double err = std::max({std::abs(minX(m->outline) - 0.6), std::abs(maxX(m->outline) - 0.9),
                                 std::abs(minY(m->outline) + 0.5), std::abs(maxY(m->outline) - 0.5)});
    if (shape == "vote") {
      EXPECT_LT(err, 0.004);
    } else {
      EXPECT_GT(err, 0.008);
    }
  }
}

TEST(PolygonMap, VotedOutlineEdgesLieBetweenCellCentres) {
  // A tread whose edges fall between the 1 cm cells' edges (3-4 mm from the nearest), each edge
  // of every frame moved by U(-4, 4) mm: on the cells' outer edges the outline is 3-4 mm off;
  // placed where the cells' fractions cross the threshold, within 2 mm (1.2-1.9 mm: the fraction
  // interpolated linearly between two cell centres 1 cm apart, over a profile 8 mm wide).
  const double x0 = 0.6037, x1 = 0.8968, y0 = -0.4961, y1 = 0.5028;
  for (const bool subcell : {true, false}) {
    MapParams p;
    p.vote_subcell = subcell;
    PolygonMap map(p);
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> u(-0.004, 0.004);
    for (int f = 0; f < 40; ++f) addOne(map, 0.05 * f, horizontal(rect(x0 + u(rng), y0 + u(rng), x1 + u(rng), y1 + u(rng)), treadZ(2)));
    const MapPolygon* m = only(map);
    ASSERT_NE(m, nullptr);
    const double err = std::max({std::abs(minX(m->outline) - x0), std::abs(maxX(m->outline) - x1),
                                 std::abs(minY(m->outline) - y0), std::abs(maxY(m->outline) - y1)});
    if (subcell) {
      EXPECT_LT(err, 0.002);
    } else {
      EXPECT_GT(err, 0.003);
    }
  }
}

TEST(PolygonMap, VotedOutlineFollowsTheLatestFramesUnderXYDrift) {
  // 60 frames of tread 2, then 30 frames seeing it 2 cm further on (the odometry drifted in XY):
  // the current pose sees the tread at [0.62, 0.92]. Keeping every vote, the 60 old frames outvote
  // the 30 new ones; with vote_memory 30 the outline moves with the latest frames.
  for (const int memory : {0, 30}) {
    MapParams p;
    p.vote_memory = memory;
    PolygonMap map(p);
    std::mt19937 rng(13);
    for (int f = 0; f < 90; ++f) {
      const double dx = f < 60 ? 0.0 : 0.02;
      addOne(map, 0.05 * f, observe(rect(0.6 + dx, -0.5, 0.9 + dx, 0.5), treadZ(2), rng, 0.001, 0.001));
    }
    const MapPolygon* m = only(map);
    ASSERT_NE(m, nullptr) << memory;
    if (memory == 0) {
      EXPECT_NEAR(minX(m->outline), 0.60, 0.004);
      EXPECT_NEAR(maxX(m->outline), 0.90, 0.004);
    } else {
      EXPECT_NEAR(minX(m->outline), 0.62, 0.004);
      EXPECT_NEAR(maxX(m->outline), 0.92, 0.004);
    }
    const uint16_t most = *std::max_element(m->votes.seen.begin(), m->votes.seen.end());
    if (memory > 0) {
      EXPECT_LT(most, memory) << "a cell's count stays below the memory";
    }
  }
}

namespace {
// A camera at (cam_x, 0, 1.0) (default -0.5) pitched 45 deg down, looking along +x at a 0.15 m
// step whose top is x in [0, 0.3] (front riser at x = 0), on a floor at z = 0; depth rendered
// analytically.
struct StepView {
  CameraIntrinsics K;
  Pose T_world_cam;
  DepthImage depth;
  explicit StepView(double cam_x = -0.5) {
    K.width = 320;
    K.height = 240;
    K.fx = K.fy = 230;
    K.cx = 159.5;
    K.cy = 119.5;
    const double c = std::sqrt(0.5);
    Eigen::Matrix3d R;
    R.col(0) = Eigen::Vector3d(0, -1, 0);  // optical x: right
    R.col(2) = Eigen::Vector3d(c, 0, -c);  // optical z: forward, 45 deg down
    R.col(1) = R.col(2).cross(R.col(0));   // optical y: down
    T_world_cam = Pose(R, Eigen::Vector3d(cam_x, 0, 1.0));
    depth.depth = cv::Mat1f(K.height, K.width, 0.0f);
    const Eigen::Vector3d o = T_world_cam.translation;
    for (int v = 0; v < K.height; ++v) {
      for (int u = 0; u < K.width; ++u) {
        const Eigen::Vector3d rc = K.ray(u, v);  // optical z = 1
        const Eigen::Vector3d d = R * rc;
        double t = std::numeric_limits<double>::infinity();
        auto hit = [&](double tt, const Eigen::Vector3d& p, bool ok) {
          if (ok && tt > 0 && tt < t) t = tt;
          (void)p;
        };
        // Top face z = 0.15, x in [0, 0.3]; riser x = 0, z in [0, 0.15]; floor z = 0.
        if (d.z() < 0) {
          const double tt = (0.15 - o.z()) / d.z();
          const Eigen::Vector3d p = o + tt * d;
          hit(tt, p, p.x() >= 0 && p.x() <= 0.3);
          const double tf = -o.z() / d.z();
          const Eigen::Vector3d q = o + tf * d;
          hit(tf, q, q.x() < 0 || q.x() > 0.3);
        }
        if (d.x() > 0) {
          const double tt = -o.x() / d.x();
          const Eigen::Vector3d p = o + tt * d;
          hit(tt, p, p.z() >= 0 && p.z() <= 0.15);
        }
        if (std::isfinite(t)) depth.depth(v, u) = static_cast<float>(t);  // t along rc: optical z
      }
    }
  }
  DepthView view() const {
    DepthView v;
    v.T_world_cam = T_world_cam;
    v.intrinsics = K;
    v.depth = &depth;
    return v;
  }
};
}  // namespace

TEST(PolygonMap, VotedOutlineClipsABiasedFrontEdgeThroughTheDepth) {
  // Perception reports the step top 3 cm past its front edge in every frame (a consistent bias,
  // which no vote over the polygons alone can remove). Beyond the edge the depth image sees the
  // riser and floor, farther than the tread plane: those cells are voted out.
  const StepView sv;
  for (bool with_view : {true, false}) {
    PolygonMap map;
    for (int f = 0; f < 6; ++f) {
      MapFrame frame;
      frame.stamp = 0.1 * f;
      frame.polygons.push_back(horizontal(rect(-0.03, -0.3, 0.3, 0.3), 0.15));
      if (with_view) frame.view = sv.view();
      map.addFrame(frame);
    }
    const MapPolygon* m = only(map);
    ASSERT_NE(m, nullptr);
    if (with_view) {
      // A cell e beyond the edge is seen through when e / cos(45 deg) > 1.2 cm: e > 8.5 mm.
      EXPECT_GT(minX(m->outline), -0.012);
      EXPECT_LT(minX(m->outline), 0.003);
      // The back edge is hidden by nothing here and the sides are in view: unchanged.
      EXPECT_NEAR(maxX(m->outline), 0.3, 0.006);
      EXPECT_NEAR(maxY(m->outline) - minY(m->outline), 0.6, 0.012);
    } else {
      EXPECT_NEAR(minX(m->outline), -0.03, 0.003);
    }
  }
}

TEST(PolygonMap, VotedOutlineKeepsPartsOutOfView) {
  // The step top seen whole, then only its right half (world y < 0): the image's other half has
  // no data (out of view), so those cells get no votes from the later frames and stay.
  const StepView sv;
  StepView half = sv;
  half.depth.depth = sv.depth.depth.clone();
  half.depth.depth.colRange(0, 170).setTo(0.0f);  // optical x = -world y: u < cx is world y > 0
  const Ring2 top = rect(0, -0.3, 0.3, 0.3);
  PolygonMap map;
  for (int f = 0; f < 10; ++f) {
    MapFrame frame;
    frame.stamp = 0.1 * f;
    frame.polygons.push_back(horizontal(f < 3 ? top : rect(0, -0.3, 0.3, -0.01), 0.15));
    frame.view = f < 3 ? sv.view() : half.view();
    map.addFrame(frame);
  }
  const MapPolygon* m = only(map);
  ASSERT_NE(m, nullptr);
  EXPECT_NEAR(maxY(m->outline), 0.3, 0.006);
  EXPECT_GT(iouXY(m->outline, top), 0.95);
}

TEST(PolygonMap, VotedOutlineKeepsAPartTheImageBorderCutsOff) {
  // The step top seen whole (3 frames), then from a camera 0.35 m closer (10 frames, a robot
  // standing at the stairs): the image's bottom border now crosses the top at x_b, and the
  // frame's polygon starts 1.5 cm beyond it (a contour lies a few pixels inside the border). The
  // cells between the polygon and the border are in view and on the plane; the polygon ends
  // there because the image does. Voted outside by every close frame, they cut the near part
  // off the outline (suite n200 seed 1 case 171: a tread split into two map polygons, the plan
  // saw 0.20 m of a 0.34 m tread); with vote_border_px they get no vote.
  const StepView far_view, near_view(-0.15);
  const Eigen::Vector3d d = near_view.T_world_cam.rotation * near_view.K.ray(near_view.K.cx, near_view.K.height - 1);
  const Eigen::Vector3d o = near_view.T_world_cam.translation;
  const double x_b = o.x() + (0.15 - o.z()) / d.z() * d.x();
  ASSERT_GT(x_b, 0.08);
  ASSERT_LT(x_b, 0.15);
  const Ring2 top = rect(0, -0.3, 0.3, 0.3);
  for (int border : {0, 8}) {
    MapParams p;
    p.vote_border_px = border;
    PolygonMap map(p);
    for (int f = 0; f < 13; ++f) {
      MapFrame frame;
      frame.stamp = 0.1 * f;
      frame.polygons.push_back(horizontal(f < 3 ? top : rect(x_b + 0.015, -0.3, 0.3, 0.3), 0.15));
      frame.view = f < 3 ? far_view.view() : near_view.view();
      map.addFrame(frame);
    }
    ASSERT_EQ(map.size(), 1u);
    const MapPolygon& m = map.entries().begin()->second;
    if (border) {
      EXPECT_NEAR(minX(m.outline), 0.0, 0.006);
      EXPECT_GT(iouXY(m.outline, top), 0.95);
    } else {
      EXPECT_GT(minX(m.outline), x_b) << "the effect vote_border_px removes";
    }
  }
}

TEST(PolygonMap, VotedOutlineOfAFarNoisyFloorIsSolid) {
  // A floor seen from 1.2 m up, 25 deg down, out to 3.5 m of depth, with the sensor's noise
  // sigma(z) = 1 mm + 1.2 mm/m^2 z^2 (15.7 mm at 3.5 m), and the floor's polygon as perception
  // reports it in every frame. With the fixed margins alone (12 mm through, 6 mm hidden) a far
  // cell inside the polygon is voted inside in well under half its frames and the far floor
  // dissolves into a dither (seen in the closed loop: a floor outline of 4000 vertices, 5 ms
  // per map update); with the margins at 3 sigma of the noise it stays whole.
  CameraIntrinsics K;
  K.width = 320, K.height = 240, K.fx = K.fy = 230, K.cx = 159.5, K.cy = 119.5;
  const double dep = 25.0 * M_PI / 180.0;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);                                  // optical x: right
  R.col(2) = Eigen::Vector3d(std::cos(dep), 0, -std::sin(dep));          // optical z: forward, down
  R.col(1) = R.col(2).cross(R.col(0));                                   // optical y: down
  const Pose T_world_cam(R, Eigen::Vector3d(0, 0, 1.2));
  const double a = 0.001, b = 0.0012;
  const Ring2 floor = rect(1.2, -0.5, 3.3, 0.5);
  std::mt19937 rng(17);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (double sigmas : {3.0, 0.0}) {
    MapParams p;
    p.vote_noise_sigmas = sigmas;
    PolygonMap map(p);
    DepthImage depth;
    depth.depth = cv::Mat1f(K.height, K.width, 0.0f);
    for (int f = 0; f < 20; ++f) {
      for (int v = 0; v < K.height; ++v) {
        for (int u = 0; u < K.width; ++u) {
          const Eigen::Vector3d d = R * K.ray(u, v);  // optical z = 1: t is the depth
          const double t = d.z() < 0.0 ? -1.2 / d.z() : 0.0;
          depth.depth(v, u) = t > 0.0 && t < 4.0 ? static_cast<float>(t + (a + b * t * t) * unit(rng)) : 0.0f;
        }
      }
      MapFrame frame;
      frame.stamp = 0.1 * f;
      frame.polygons.push_back(horizontal(floor, 0.0));
      DepthView view;
      view.T_world_cam = T_world_cam;
      view.intrinsics = K;
      view.depth = &depth;
      view.noise_sigma_a = a, view.noise_sigma_b = b;
      frame.view = view;
      map.addFrame(frame);
    }
    ASSERT_EQ(map.size(), 1u) << "sigmas " << sigmas;
    const MapPolygon& m = map.entries().begin()->second;
    if (sigmas > 0.0) {
      EXPECT_GT(iouXY(m.outline, floor), 0.97);
      EXPECT_NEAR(maxX(m.outline), 3.3, 0.01);
      EXPECT_LT(m.outline.size(), 16u);
    } else {
      EXPECT_LT(maxX(m.outline), 3.0) << "the effect vote_noise_sigmas removes: the far floor voted out";
      EXPECT_GT(m.outline.size(), 100u) << "... and its edge a dither";
    }
  }
}

TEST(PolygonMap, VotedOutlineFollowsWhatTheFrameTouched) {
  // A 3 x 3 m floor seen whole once, then in 0.4 x 0.4 m patches inside it (no depth view: the
  // frame votes on the raster's rows its polygon's box and the margin cover). The consensus kept per cell is the counts'
  // consensus taken anew; a patch frame looks at its block and the floor's border, not the
  // raster (300 x 300 cells), and leaves the outline where it was.
  PolygonMap map;
  std::mt19937 rng(5);
  addOne(map, 0.0, horizontal(rect(0.0, 0.0, 3.0, 3.0), 0.0));
  const Ring2 first = only(map)->outline;
  const size_t raster = only(map)->votes.inside.size();
  ASSERT_GE(raster, 300u * 300u);
  for (int f = 1; f <= 12; ++f) {
    const double x = 0.2 + 0.2 * f, y = 2.4 - 0.15 * f;
    const MapUpdateStats s = addOne(map, 0.1 * f, observe(rect(x, y, x + 0.4, y + 0.4), 0.0, rng, 0.002, 0.001));
    ASSERT_EQ(s.merged, 1);
    EXPECT_LT(s.voted_cells, 60 * 320);  // the rows of the patch's box and margin (whole: no view)
    EXPECT_LT(s.outline_cells, static_cast<int>(raster / 5));  // its block, the floor's border, a row
    const MapPolygon* m = only(map);
    ASSERT_NE(m, nullptr);
    const VoteRaster& R = m->votes;
    ASSERT_EQ(R.keep.size(), R.inside.size());
    std::vector<uint8_t> fresh(R.inside.size());
    consensusMask(fresh.size(), R.inside.data(), R.seen.data(), map.params().vote_threshold, fresh.data());
    EXPECT_TRUE(fresh == R.keep) << "frame " << f;
    EXPECT_GT(iouXY(m->outline, first), 0.999) << "frame " << f;
  }
  // A frame that moves the floor's edge is outlined anew there: the floor seen 0.3 m longer in y.
  for (int f = 13; f <= 15; ++f) addOne(map, 0.1 * f, horizontal(rect(0.0, 0.0, 3.0, 3.3), 0.0));
  EXPECT_NEAR(maxY(only(map)->outline), 3.3, 0.006);
  EXPECT_NEAR(minY(only(map)->outline), 0.0, 0.006);
}
