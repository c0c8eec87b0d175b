// Accuracy of the whole perception stage on analytic (ray-cast) staircase frames with sensor
// noise: recall, precision, tread height and normal error, boundary Hausdorff distance.
#include <cstdio>

#include <gtest/gtest.h>

#include "polygmap/perception/plane_extractor.hpp"
#include "synthetic_stairs.hpp"

namespace polygmap::perception {
namespace {

using testing::BoxStairs;

double segDist(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
  return (a + t * ab - p).norm();
}
double distToBoundary(const Eigen::Vector2d& p, const std::vector<Eigen::Vector3d>& poly) {
  double best = 1e9;
  for (size_t i = 0; i < poly.size(); ++i) {
    best = std::min(best, segDist(p, poly[i].head<2>(), poly[(i + 1) % poly.size()].head<2>()));
  }
  return best;
}

struct FrameScore {
  int expected = 0, detected = 0, false_positives = 0;
  double max_height_err = 0, max_normal_err_deg = 0, max_hausdorff = 0;
  std::vector<double> height_errs;
};

// Scores one frame against the analytic scene. Surfaces: 0 floor, 1..steps treads.
FrameScore score(const BoxStairs& s, const CameraIntrinsics& K, const Pose& T, const PerceptionResult& r,
                 bool verbose) {
  FrameScore f;
  const double grid = 0.005;
  const int nsurf = s.steps + 1;
  std::vector<int> matched(nsurf, -1);
  std::vector<double> matched_area(nsurf, 0.0);
  for (size_t i = 0; i < r.polygons.size(); ++i) {
    const Polygon3& P = r.polygons[i];
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& v : P.vertices) c += v;
    c /= static_cast<double>(P.vertices.size());
    int best = -1;
    double best_err = 1e9;
    for (int k = 0; k < nsurf; ++k) {
      const double err = std::abs(P.heightAt(c.x(), c.y()) - s.height(k));
      if (err < best_err) best_err = err, best = k;
    }
    const double nerr = std::acos(std::clamp(P.normal.z(), -1.0, 1.0)) * 180.0 / M_PI;
    if (verbose) {
      std::printf("  polygon %zu: %zu vertices, h=%.4f (surface %d, err %.1f mm), normal err %.2f deg, area %.3f m2, inl %.3f rms %.1f mm\n",
                  i, P.vertices.size(), P.heightAt(c.x(), c.y()), best, best_err * 1e3, nerr, P.area,
                  P.inlier_ratio, P.rms_residual * 1e3);
    }
    if (verbose) {
      for (const auto& v : P.vertices) std::printf("     (%.3f, %.3f, %.3f)\n", v.x(), v.y(), v.z());
    }
    if (best_err > 0.005 || best < 0) {
      ++f.false_positives;
      continue;
    }
    f.height_errs.push_back(best_err);
    f.max_height_err = std::max(f.max_height_err, best_err);
    f.max_normal_err_deg = std::max(f.max_normal_err_deg, nerr);
    if (P.area > matched_area[best]) matched_area[best] = P.area, matched[best] = static_cast<int>(i);
  }
  for (int k = 1; k < nsurf; ++k) {  // treads (the floor is scored for precision only)
    int total = 0;
    const auto vis = testing::visibleSurfacePoints(s, k, K, T, grid, total);
    const double frac = total ? static_cast<double>(vis.size()) / total : 0.0;
    if (frac < 0.3) continue;
    ++f.expected;
    if (matched[k] < 0) {
      if (verbose) std::printf("  tread %d (visible %.0f%%) NOT detected\n", k, 100 * frac);
      continue;
    }
    ++f.detected;
    const Polygon3& P = r.polygons[matched[k]];
    // Hausdorff (xy) between the polygon boundary and the visible tread region's boundary.
    std::vector<Eigen::Vector2d> vis2;
    for (const auto& p : vis) vis2.push_back(p.head<2>());
    double h1 = 0.0;  // polygon boundary -> visible region
    for (size_t e = 0; e < P.vertices.size(); ++e) {
      const Eigen::Vector2d a = P.vertices[e].head<2>(), b = P.vertices[(e + 1) % P.vertices.size()].head<2>();
      const int n = std::max(1, static_cast<int>((b - a).norm() / grid));
      for (int j = 0; j <= n; ++j) {
        const Eigen::Vector2d q = a + (b - a) * (static_cast<double>(j) / n);
        double d = 1e9;
        for (const auto& p : vis2) d = std::min(d, (p - q).squaredNorm());
        h1 = std::max(h1, std::sqrt(d) - 0.5 * std::sqrt(2.0) * grid);
      }
    }
    // Visible region boundary (grid points with a missing 4-neighbour) -> polygon boundary.
    double h2 = 0.0;
    auto has = [&](const Eigen::Vector2d& q) {
      for (const auto& p : vis2)
        if ((p - q).squaredNorm() < 0.25 * grid * grid) return true;
      return false;
    };
    for (const auto& p : vis2) {
      const bool edge = !has(p + Eigen::Vector2d(grid, 0)) || !has(p - Eigen::Vector2d(grid, 0)) ||
                        !has(p + Eigen::Vector2d(0, grid)) || !has(p - Eigen::Vector2d(0, grid));
      if (edge) h2 = std::max(h2, distToBoundary(p, P.vertices) - 0.5 * grid);
    }
    const double h = std::max(h1, h2);
    f.max_hausdorff = std::max(f.max_hausdorff, h);
    if (verbose) std::printf("  tread %d (visible %.0f%%): polygon %d, Hausdorff %.1f mm (poly->gt %.1f, gt->poly %.1f)\n", k,
                             100 * frac, matched[k], h * 1e3, h1 * 1e3, h2 * 1e3);
  }
  return f;
}

PerceptionParams paramsAt(double scale) {
  PerceptionParams p;
  p.processing_scale = scale;
  return p;
}

void runScene(const BoxStairs& s, const Pose& T, double scale, unsigned seed, const testing::NoiseModel& noise) {
  const CameraIntrinsics K;  // 640x480, fx = fy = 460 (the simulated L515)
  const DepthImage frame = testing::renderStairs(s, K, T, noise, seed);
  PlaneExtractor ex(paramsAt(scale), K);
  const PerceptionResult r = ex.extract(frame, T);
  ASSERT_TRUE(r.reason.empty()) << r.reason;
  std::printf("scale %.2f: %zu polygons, %zu regions, %.2f ms\n", scale, r.polygons.size(), r.regions.size(),
              r.timings.total);
  for (const auto& reg : r.regions) std::printf("  region area %.0f px: %s\n", reg.area_px, reg.status);
  const FrameScore f = score(s, K, T, r, true);
  EXPECT_GE(f.expected, 2);
  EXPECT_GE(f.detected, static_cast<int>(std::ceil(0.95 * f.expected))) << "recall";
  EXPECT_EQ(f.false_positives, 0) << "precision";
  EXPECT_LE(f.max_height_err, 0.005);
  if (!f.height_errs.empty()) {
    std::vector<double> h = f.height_errs;
    std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
    EXPECT_LE(h[h.size() / 2], 0.002) << "median height error";
  }
  EXPECT_LE(f.max_normal_err_deg, 2.0);
  EXPECT_LE(f.max_hausdorff, 0.02);
}

TEST(StairsAccuracy, FourStepsAheadHalfScale) {
  runScene(BoxStairs{}, testing::lookingDown({0.0, 0.0, 1.2}, 50.0), 0.5, 1, testing::NoiseModel{});
}

TEST(StairsAccuracy, FourStepsAheadFullScale) {
  runScene(BoxStairs{}, testing::lookingDown({0.0, 0.0, 1.2}, 50.0), 1.0, 1, testing::NoiseModel{});
}

// A vertex of an output polygon on tread k of the synthetic 4-step frame (seen from 1.2 m, 50 deg
// down, noise on), with the tread's front and back edges x1, x2.
struct TreadVertex {
  int k;
  double x1, x2, y1, y2;  // the tread's true extent
  Eigen::Vector3d v;
};

// The vertices of the polygons lying on treads 1..max_tread (within 5 mm of their height).
std::vector<TreadVertex> treadVertices(const PerceptionParams& p, int max_tread,
                                       const testing::NoiseModel& noise = testing::NoiseModel{}) {
  const BoxStairs s;
  const CameraIntrinsics K;
  const Pose T = testing::lookingDown({0.0, 0.0, 1.2}, 50.0);
  const DepthImage frame = testing::renderStairs(s, K, T, noise, 1);
  PlaneExtractor ex(p, K);
  const PerceptionResult r = ex.extract(frame, T);
  EXPECT_TRUE(r.reason.empty()) << r.reason;
  std::vector<TreadVertex> out;
  for (const Polygon3& P : r.polygons) {
    const double h = P.heightAt(0.0, 0.0);
    const int k = static_cast<int>(std::lround(h / s.rise));
    if (k < 1 || k > max_tread || std::abs(h - s.height(k)) > 0.005) continue;
    double x1, x2, y1, y2;
    s.treadExtent(k, x1, x2, y1, y2);
    for (const auto& v : P.vertices) out.push_back({k, x1, x2, y1, y2, v});
  }
  return out;
}

// A tread's back edge is where the next riser rises. The contour runs on the edge pixels there,
// which lie on the riser; their rays meet the tread's plane beyond the edge (the farther the
// tread, the shallower the ray, the farther beyond). With vertex_snap the vertices are the riser
// points dropped onto the plane: the back edge within 1 cm of the true one and never beyond it by
// more than 5 mm (the planner keeps the toe riser_toe_margin from that edge), where the ray
// alone puts a back edge more than 1 cm beyond it.
TEST(StairsAccuracy, ATreadEndsAtTheNextRiserNotBeyondIt) {
  double worst_overshoot[2] = {-1.0, -1.0};
  int backs[2] = {0, 0};
  for (int snap = 0; snap < 2; ++snap) {
    PerceptionParams p;
    p.vertex_snap = snap ? 0.05 : 0.0;
    // Treads with a riser behind; the back edge: the vertices nearer the back than the front.
    for (const TreadVertex& t : treadVertices(p, BoxStairs{}.steps - 1)) {
      if (t.v.x() < 0.5 * (t.x1 + t.x2)) continue;
      ++backs[snap];
      worst_overshoot[snap] = std::max(worst_overshoot[snap], t.v.x() - t.x2);
      if (snap) {
        EXPECT_LE(t.v.x() - t.x2, 0.005) << "tread " << t.k << " back vertex (" << t.v.x() << ", " << t.v.y() << ")";
        EXPECT_GE(t.v.x() - t.x2, -0.01) << "tread " << t.k << " back vertex (" << t.v.x() << ", " << t.v.y() << ")";
      }
    }
  }
  std::printf("back edge beyond the riser, worst: ray %.1f mm, snapped %.1f mm\n", 1e3 * worst_overshoot[0],
              1e3 * worst_overshoot[1]);
  EXPECT_GE(backs[0], 4);
  EXPECT_GE(backs[1], 4);
  EXPECT_GT(worst_overshoot[0], 0.01) << "the effect the snap removes";
}

// A tread's front edge is its nose. The region's contour lies a few processing pixels inside it
// (the normals next to the nose are blurred across it); edge growth moves each polygon edge out
// over the pixels beyond it whose depth still lies on the plane. With it the nose vertices lie
// within 5 mm of the true nose and never more than 5 mm beyond it (the ray past a nose meets the
// riser below, off the plane); without it they lie further inside.
TEST(StairsAccuracy, ATreadReachesItsNose) {
  double worst_inset[2] = {-1.0, -1.0};
  int fronts[2] = {0, 0};
  for (int grow = 0; grow < 2; ++grow) {
    PerceptionParams p;
    p.edge_growth_px = grow ? 8 : 0;
    for (const TreadVertex& t : treadVertices(p, BoxStairs{}.steps)) {
      if (t.v.x() > 0.5 * (t.x1 + t.x2)) continue;  // the front edge: the vertices nearer the nose
      ++fronts[grow];
      worst_inset[grow] = std::max(worst_inset[grow], t.v.x() - t.x1);
      if (grow) {
        EXPECT_LE(t.v.x() - t.x1, 0.005) << "tread " << t.k << " front vertex (" << t.v.x() << ", " << t.v.y() << ") inside the nose";
        EXPECT_GE(t.v.x() - t.x1, -0.005) << "tread " << t.k << " front vertex (" << t.v.x() << ", " << t.v.y() << ") beyond the nose";
      }
    }
  }
  std::printf("nose vertices inside the nose, worst: contour %.1f mm, grown %.1f mm\n", 1e3 * worst_inset[0], 1e3 * worst_inset[1]);
  EXPECT_GE(fronts[0], 4);
  EXPECT_GE(fronts[1], 4);
  EXPECT_GT(worst_inset[0], 0.006) << "the effect the growth removes";
}


// A dark tread returns depth on ~40% of its pixels (the simulator's dark_dropout_prob 0.6; here
// every surface, the harsher case). The run of on-plane pixels beyond a polygon edge steps over
// short gaps without depth (edge_growth_max_gap): the nose vertices come within 5 mm of the nose
// and never beyond it by more than 5 mm, where a run ending at the first dropout leaves them
// further inside (suite n200 seed 1 cases 3 and 178: dark 0.24 m treads mapped 2-3 cm short, "tread
// too short").
TEST(StairsAccuracy, ADarkTreadReachesItsNose) {
  testing::NoiseModel dark;
  dark.dropout = 0.6;
  double worst_inset[2] = {-1.0, -1.0}, worst_beyond[2] = {-1.0, -1.0};
  int fronts[2] = {0, 0};
  for (int gap = 0; gap < 2; ++gap) {
    PerceptionParams p;
    p.edge_growth_max_gap = gap ? 2 : 0;
    for (const TreadVertex& t : treadVertices(p, BoxStairs{}.steps, dark)) {
      if (t.v.x() > 0.5 * (t.x1 + t.x2)) continue;
      ++fronts[gap];
      worst_inset[gap] = std::max(worst_inset[gap], t.v.x() - t.x1);
      worst_beyond[gap] = std::max(worst_beyond[gap], t.x1 - t.v.x());
    }
  }
  std::printf("dark nose vertices inside the nose, worst: run to the first dropout %.1f mm, over gaps %.1f mm; beyond %.1f / %.1f mm\n",
              1e3 * worst_inset[0], 1e3 * worst_inset[1], 1e3 * worst_beyond[0], 1e3 * worst_beyond[1]);
  EXPECT_GE(fronts[0], 4);
  EXPECT_GE(fronts[1], 4);
  EXPECT_LE(worst_inset[1], 0.005);
  EXPECT_LE(worst_beyond[1], 0.005);
  EXPECT_GT(worst_inset[0], 0.008) << "the effect the gaps remove";
}

// On a dark staircase the contour's sides are ragged (dropouts along the edge), and its polygon
// side can lie at an angle to the tread's side: a run grown by one shift per edge leaves a corner
// 2-4 cm inside the side (simulated dark_treads). The growth fits the run as a
// straight line along the edge, so each corner moves by its own amount. Here (every surface
// dark, harsher than the scenario) every tread vertex lies within 12 mm of its side (10.8 mm
// measured; one shift per edge: 14.6 mm) and not beyond it by more than 5 mm.
TEST(StairsAccuracy, ADarkTreadKeepsItsCorners) {
  testing::NoiseModel dark;
  dark.dropout = 0.6;
  PerceptionParams p;
  double worst_inside = -1.0, worst_beyond = -1.0;
  int vertices = 0;
  for (const TreadVertex& t : treadVertices(p, BoxStairs{}.steps - 1, dark)) {
    const double inside = std::min(t.v.y() - t.y1, t.y2 - t.v.y());  // > 0: inside the side
    ++vertices;
    worst_inside = std::max(worst_inside, inside);
    worst_beyond = std::max(worst_beyond, -inside);
  }
  std::printf("dark tread corners: worst %.1f mm inside the side, %.1f mm beyond it\n", 1e3 * worst_inside,
              1e3 * worst_beyond);
  EXPECT_GE(vertices, 8);
  EXPECT_LE(worst_inside, 0.012);
  EXPECT_LE(worst_beyond, 0.005);
}

}  // namespace
}  // namespace polygmap::perception
