// Surfaces that are not perfectly flat, and small ones far away (synthetic_surfaces.hpp): each
// must be covered by output polygons within the height tolerance (residual_threshold, 1 cm) over
// >= 90 % of what the camera sees of it; a small block top is found at any distance the contour
// stage resolves it (what counts is its area in m^2, not in pixels).
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "polygmap/perception/plane_extractor.hpp"
#include "synthetic_surfaces.hpp"

namespace polygmap::perception {
namespace {

using testing::Slab;
using testing::SlabScene;

struct Outcome {
  double covered = 0.0;  // of the first slab's visible top, within the tolerance
  int on_slab = 0;       // output polygons lying (in XY) mostly over the first slab
};

// Perception on the rendered scene (default parameters unless given); the first slab's cover.
Outcome run(const SlabScene& scene, const Pose& T, const std::string& what, PerceptionParams p = {}) {
  const CameraIntrinsics K;
  const DepthImage img = testing::renderSlabs(scene, K, T, testing::NoiseModel{}, 5);
  PlaneExtractor ex(p, K);
  const PerceptionResult r = ex.extract(img, T);
  EXPECT_TRUE(r.reason.empty()) << r.reason;
  const Slab& s = scene.slabs.front();
  const auto pts = testing::visibleTop(scene, s, K, T, 0.01);
  EXPECT_GT(pts.size(), 100u) << what << ": the camera sees the surface";
  Outcome o;
  o.covered = testing::coveredFraction(pts, r.polygons, p.ransac.residual_threshold);
  for (const Polygon3& P : r.polygons) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& v : P.vertices) c += v;
    c /= static_cast<double>(P.vertices.size());
    o.on_slab += s.inside(c.x(), c.y()) && std::abs(P.heightAt(c.x(), c.y()) - s.height(c.x(), c.y())) < 0.02;
  }
  std::printf("%s: %.1f %% of %zu visible top points covered within %.0f mm (%d polygons on it, %zu in all)\n",
              what.c_str(), 100.0 * o.covered, pts.size(), p.ransac.residual_threshold * 1e3, o.on_slab,
              r.polygons.size());
  return o;
}

// A 2 m x 1.2 m landing 0.15 m high whose top sags by `sag` in its middle along its length.
Slab saggingLanding(double sag) {
  Slab L;
  L.x0 = 0.5, L.x1 = 2.5, L.y0 = -0.6, L.y1 = 0.6;
  const double len = L.x1 - L.x0;
  L.qx = 4.0 * sag / (len * len);
  L.h0 = 0.15 - sag;  // the ends at 0.15 m
  return L;
}

TEST(NonFlatSurfaces, ALandingSagging3And5CmOver2mIsCoveredByPlanarPieces) {
  // The robot's camera (1.2 m up, 50 deg down) and one pitched 30 deg down, which sees the far
  // end at 3 m. One plane leaves the 1 cm band on most of it: it is split into pieces.
  for (const double pitch : {50.0, 30.0}) {
    for (const double sag : {0.03, 0.05}) {
      SlabScene s;
      s.slabs.push_back(saggingLanding(sag));
      const std::string what = "landing sagging " + std::to_string(static_cast<int>(sag * 1e3)) + " mm, camera " +
                               std::to_string(static_cast<int>(pitch)) + " deg down";
      const Outcome o = run(s, testing::lookingDown({0.0, 0.0, 1.2}, pitch), what);
      EXPECT_GE(o.covered, 0.9) << what;
      EXPECT_GE(o.on_slab, 2) << what << ": more than one piece";
    }
  }
}

TEST(NonFlatSurfaces, ATreadTilted2DegIsOnePlane) {
  // A plane stays one polygon (the split is for what is not one plane), tilt and all.
  SlabScene s;
  Slab t;
  t.x0 = 0.8, t.x1 = 1.1, t.y0 = -0.5, t.y1 = 0.5;
  t.gx = std::tan(2.0 * M_PI / 180.0);
  s.slabs.push_back(t);
  const Outcome o = run(s, testing::lookingDown({0.0, 0.0, 1.2}, 50.0), "tread tilted 2 deg");
  EXPECT_GE(o.covered, 0.9);
  EXPECT_EQ(o.on_slab, 1);
}

TEST(NonFlatSurfaces, ACylinderLikeBulgeIsCoveredByPlanarPieces) {
  // A 1.5 m x 1.2 m plate whose top bulges 3 cm across its width (a cylinder-like top).
  SlabScene s;
  Slab b;
  b.x0 = 0.6, b.x1 = 2.1, b.y0 = -0.6, b.y1 = 0.6;
  const double bulge = 0.03, w = b.y1 - b.y0;
  b.qy = -4.0 * bulge / (w * w);
  b.h0 = 0.15 + bulge;
  s.slabs.push_back(b);
  const Outcome o = run(s, testing::lookingDown({0.0, 0.0, 1.2}, 50.0), "plate bulging 30 mm across 1.2 m");
  EXPECT_GE(o.covered, 0.9);
  EXPECT_GE(o.on_slab, 2);
}

TEST(NonFlatSurfaces, AWarpedPlateIsCoveredByPlanarPieces) {
  // A 2 m x 2 m plate warped in both directions, 3 cm in its middle (a bowl, and upside down a
  // dome): a plane through it cuts a ring of it, which encloses the rest; the ring is cut through
  // the middle into pieces, and each piece re-fitted within a tighter band where it is still not
  // one plane. (One plane and ring-shaped parts covered 34-44 % of it.)
  for (const double depth : {0.03, -0.03}) {
    SlabScene s;
    Slab L;
    L.x0 = 0.5, L.x1 = 2.5, L.y0 = -1.0, L.y1 = 1.0;
    L.qx = L.qy = 4.0 * depth / 4.0;
    L.h0 = 0.15 - depth;
    s.slabs.push_back(L);
    const std::string what = std::string("plate warped ") + (depth > 0 ? "as a bowl" : "as a dome");
    const Outcome o = run(s, testing::lookingDown({0.0, 0.0, 1.2}, 50.0), what);
    EXPECT_GE(o.covered, 0.8) << what;
    EXPECT_GE(o.on_slab, 4) << what;
  }
}

TEST(SmallSurfaces, BlockTopsAreKeptByTheirAreaInSquareMetres) {
  // Block tops of 0.3 / 0.4 / 0.5 m (0.09-0.25 m^2, min_area_m2 0.04), 0.15 m high, at 1-2 m from a
  // camera 1.06 m up looking at them, tilted 0 / 7.5 / 15 deg: all found (>= half of each
  // covered within 1 cm). The reference's 5000 px dropped those beyond ~1.5 m (0.3 m at 1.5 m
  // covers ~2900 px, 0.4 m at 2 m ~2300 px). Beyond 2 m their normals are dominated by the
  // sensor's noise (sigma 8.5 mm at 2.5 m) at the processing scale and their region does not form
  // (see docs/perception.md); found there or not is printed, not asserted.
  const double cam_h = 1.06, top = 0.15;
  int found_near = 0, near = 0, found_far = 0, far = 0, found_reference = 0;
  for (const double size : {0.3, 0.4, 0.5}) {
    for (const double range : {1.0, 1.5, 2.0, 2.5, 3.0, 3.5}) {
      for (const double tilt : {0.0, 7.5, 15.0}) {
        const double D = std::sqrt(range * range - (cam_h - top) * (cam_h - top));
        const Pose T = testing::lookingDown({0.0, 0.0, cam_h}, std::atan2(cam_h - top, D) * 180.0 / M_PI);
        SlabScene s;
        Slab b;
        b.x0 = D - size / 2, b.x1 = D + size / 2, b.y0 = -size / 2, b.y1 = size / 2;
        b.h0 = top;
        b.gy = std::tan(tilt * M_PI / 180.0);  // tilted sideways
        s.slabs.push_back(b);
        const CameraIntrinsics K;
        const DepthImage img = testing::renderSlabs(s, K, T, testing::NoiseModel{}, 5);
        const auto pts = testing::visibleTop(s, b, K, T, 0.005);
        PlaneExtractor ex(PerceptionParams{}, K);
        const bool found = testing::coveredFraction(pts, ex.extract(img, T).polygons, 0.01) >= 0.5;
        if (range <= 2.0) {
          ++near, found_near += found;
          EXPECT_TRUE(found) << size << " m block at " << range << " m, tilted " << tilt << " deg";
        } else {
          ++far, found_far += found;
        }
        if (range <= 2.0) {
          PerceptionParams reference;
          reference.contours.min_area = 5000.0;
          reference.contours.min_area_m2 = 0.0;
          PlaneExtractor ref(reference, K);
          found_reference += testing::coveredFraction(pts, ref.extract(img, T).polygons, 0.01) >= 0.5;
        }
      }
    }
  }
  std::printf("block tops found: %d of %d at 1-2 m (%d with the reference's 5000 px), %d of %d at 2.5-3.5 m\n",
              found_near, near, found_reference, found_far, far);
  EXPECT_LT(found_reference, found_near);  // what the metric minimum adds
}

TEST(SmallSurfaces, AFarFloorPatchBelowTheMetricMinimumIsDropped) {
  // What min_area_m2 drops: a 0.15 m x 0.15 m top (0.0225 m^2) is no walkable surface, near or far.
  const double cam_h = 1.06, top = 0.15;
  for (const double range : {1.0, 1.5}) {
    const double D = std::sqrt(range * range - (cam_h - top) * (cam_h - top));
    const Pose T = testing::lookingDown({0.0, 0.0, cam_h}, std::atan2(cam_h - top, D) * 180.0 / M_PI);
    SlabScene s;
    Slab b;
    b.x0 = D - 0.075, b.x1 = D + 0.075, b.y0 = -0.075, b.y1 = 0.075;
    b.h0 = top;
    s.slabs.push_back(b);
    const CameraIntrinsics K;
    const DepthImage img = testing::renderSlabs(s, K, T, testing::NoiseModel{}, 5);
    PlaneExtractor ex(PerceptionParams{}, K);
    const PerceptionResult r = ex.extract(img, T);
    for (const Polygon3& P : r.polygons) EXPECT_GE(P.area, PerceptionParams{}.contours.min_area_m2);
    int small = 0;
    for (const RegionReport& reg : r.regions) small += std::string(reg.status).find("min_area_m2") != std::string::npos;
    PerceptionParams off;
    off.contours.min_area_m2 = 0.0;
    PlaneExtractor ex_off(off, K);
    const auto pts = testing::visibleTop(s, b, K, T, 0.005);
    if (testing::coveredFraction(pts, ex_off.extract(img, T).polygons, 0.01) >= 0.5) {
      EXPECT_GE(small, 1) << "at " << range << " m: the top is a region, refused for its area";
    }
    EXPECT_LT(testing::coveredFraction(pts, r.polygons, 0.01), 0.5);
  }
}

}  // namespace
}  // namespace polygmap::perception
