// Surfaces that are not perfectly flat, and small ones far away (synthetic_surfaces.hpp).
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

#include "polygmap/perception/plane_extractor.hpp"
#include "synthetic_surfaces.hpp"

namespace polygmap::perception {
namespace {

using testing::Slab;
using testing::SlabScene;

struct Outcome {
  double covered = 0.0;
  int polygons = 0;
  size_t visible = 0;
};

Outcome run(const SlabScene& scene, const Pose& T, double tol, const char* what, PerceptionParams p = {}) {
  const CameraIntrinsics K;
  const DepthImage img = testing::renderSlabs(scene, K, T, testing::NoiseModel{}, 5);
  PlaneExtractor ex(p, K);
  const PerceptionResult r = ex.extract(img, T);
  const auto pts = testing::visibleTop(scene, scene.slabs.front(), K, T, 0.01);
  Outcome o;
  o.covered = testing::coveredFraction(pts, r.polygons, tol);
  o.polygons = static_cast<int>(r.polygons.size());
  o.visible = pts.size();
  std::printf("%s: %zu visible top points, %.1f %% covered within %.0f mm by %zu polygons\n", what, pts.size(),
              100.0 * o.covered, tol * 1e3, r.polygons.size());
  for (const auto& reg : r.regions) std::printf("  region %.0f px: %s\n", reg.area_px, reg.status);
  for (const auto& P : r.polygons)
    std::printf("  polygon %.3f m2 at %.3f m, normal z %.4f, rms %.1f mm\n", P.area, P.meanHeight(), P.normal.z(),
                P.rms_residual * 1e3);
  return o;
}

TEST(NonFlatSurfaces, SaggingLandingTiltedTreadAndBulge) {
  const Pose T = testing::lookingDown({0.0, 0.0, 1.2}, 50.0);
  for (const double sag : {0.03, 0.05}) {
    SlabScene s;
    Slab L;
    L.x0 = 0.5, L.x1 = 2.5, L.y0 = -0.6, L.y1 = 0.6;
    const double len = L.x1 - L.x0;
    L.qx = 4.0 * sag / (len * len);
    L.h0 = 0.15 - sag;
    s.slabs.push_back(L);
    char what[64];
    std::snprintf(what, sizeof what, "landing sagging %.0f mm over 2 m", sag * 1e3);
    EXPECT_GE(run(s, T, 0.01, what).covered, 0.9) << what;
  }
  {
    SlabScene s;
    Slab t;
    t.x0 = 0.8, t.x1 = 1.1, t.y0 = -0.5, t.y1 = 0.5;
    t.gx = std::tan(2.0 * M_PI / 180.0);
    s.slabs.push_back(t);
    EXPECT_GE(run(s, T, 0.01, "tread tilted 2 deg").covered, 0.9);
  }
  {
    SlabScene s;
    Slab b;
    b.x0 = 0.6, b.x1 = 2.1, b.y0 = -0.6, b.y1 = 0.6;
    const double bulge = 0.03, w = b.y1 - b.y0;
    b.qy = -4.0 * bulge / (w * w);
    b.h0 = 0.15 + bulge;
    s.slabs.push_back(b);
    EXPECT_GE(run(s, T, 0.01, "plate bulging 30 mm across 1.2 m").covered, 0.9);
  }
}

}  // namespace
}  // namespace polygmap::perception
namespace polygmap::perception {
namespace {
TEST(NonFlatSurfaces, Explore) {
  for (const double back : {0.0, 0.8, 1.6}) {
    for (const double h : {1.2, 0.8}) {
      for (const double pitch : {50.0, 30.0}) {
        const Pose T = testing::lookingDown({-back, 0.0, h}, pitch);
        for (const double sag : {0.03, 0.05}) {
          for (int across = 0; across < 2; ++across) {
            SlabScene s;
            Slab L;
            L.x0 = 0.5, L.x1 = 2.5, L.y0 = -0.6, L.y1 = 0.6;
            if (across) L.x0 = 0.6, L.x1 = 1.8, L.y0 = -1.0, L.y1 = 1.0;
            const double len = across ? L.y1 - L.y0 : L.x1 - L.x0;
            (across ? L.qy : L.qx) = 4.0 * sag / (len * len);
            L.h0 = 0.15 - sag;
            s.slabs.push_back(L);
            char what[128];
            std::snprintf(what, sizeof what, "back %.1f h %.1f pitch %.0f sag %.0f %s", back, h, pitch, sag * 1e3, across ? "across" : "along");
            run(s, T, 0.01, what);
          }
        }
      }
    }
  }
}
}  // namespace
}  // namespace polygmap::perception
