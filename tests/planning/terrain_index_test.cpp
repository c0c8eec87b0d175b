// The planner's spatial index (StairTerrain, visibleTops and stairTorsoPath look surfaces up in a
// mapping::BoxGrid): its answers and the plans are those of a scan over every surface. The plans'
// scan is the same code with a cell larger than the map (one cell: every surface, in index
// order); StairTerrain's queries are checked against a scan written out here, and visibleTops
// against a scan of every pair of surfaces (scan_visible_tops.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "large_maps.hpp"
#include "scan_visible_tops.hpp"
#include "polygmap/planning/footstep_planner.hpp"
#include "polygmap/planning/torso_path.hpp"
#include "polygmap/planning/visible_tops.hpp"
#include "stair_polygons.hpp"

using namespace polygmap;
using namespace polygmap::planning;

namespace {

constexpr double kScanCell = 1e9;  // one cell: every query scans all surfaces

// Tilts every third clutter polygon (ids past the staircase's) about its first vertex by up to
// 0.3 in slope, so that the visible tops' height test meets planes that are not level.
std::vector<Polygon3> tiltSome(std::vector<Polygon3> polys, unsigned seed, int first_id) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> slope(-0.3, 0.3);
  for (Polygon3& p : polys) {
    if (p.id < first_id || p.id % 3 != 0) continue;
    const double a = slope(rng), b = slope(rng);
    const Eigen::Vector3d o = p.vertices.front();
    for (auto& v : p.vertices) v.z() = o.z() + a * (v.x() - o.x()) + b * (v.y() - o.y());
    p.normal = Eigen::Vector3d(-a, -b, 1.0).normalized();
    p.offset = p.normal.dot(o);
  }
  return polys;
}

int scanSurfaceAt(const StairTerrain& t, const Eigen::Vector2d& p) {
  int best = -1;
  double zb = -std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < t.surfaces().size(); ++k) {
    const auto& s = t.surfaces()[k];
    if (p.x() < s.lo.x() || p.y() < s.lo.y() || p.x() > s.hi.x() || p.y() > s.hi.y() || !pointInPolygon(s.ring, p)) continue;
    const double z = t.height(static_cast<int>(k), p);
    if (z > zb) {
      zb = z;
      best = static_cast<int>(k);
    }
  }
  return best;
}

void expectSamePolygons(const std::vector<Polygon3>& a, const std::vector<Polygon3>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id) << i;
    ASSERT_EQ(a[i].vertices.size(), b[i].vertices.size()) << i;
    for (size_t v = 0; v < a[i].vertices.size(); ++v) EXPECT_EQ(a[i].vertices[v], b[i].vertices[v]) << i << " " << v;
  }
}

// Every field of the two plans bit for bit.
void expectSamePlan(const Plan& a, const Plan& b) {
  EXPECT_EQ(a.ok, b.ok);
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.start_left, b.start_left);
  EXPECT_EQ(a.start_right, b.start_right);
  EXPECT_EQ(a.duration, b.duration);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t i = 0; i < a.steps.size(); ++i) {
    const PlannedStep &s = a.steps[i], &t = b.steps[i];
    EXPECT_EQ(s.footstep.position, t.footstep.position) << "step " << i;
    EXPECT_EQ(s.footstep.yaw, t.footstep.yaw) << "step " << i;
    EXPECT_EQ(s.footstep.tread_id, t.footstep.tread_id) << "step " << i;
    EXPECT_EQ(s.footstep.t_touchdown, t.footstep.t_touchdown) << "step " << i;
    EXPECT_EQ(s.torso.position, t.torso.position) << "step " << i;
    EXPECT_EQ(s.swing.profile.z_apex, t.swing.profile.z_apex) << "step " << i;
    EXPECT_EQ(s.swing.rho, t.swing.rho) << "step " << i;
    EXPECT_EQ(s.swing.min_clearance, t.swing.min_clearance) << "step " << i;
    EXPECT_EQ(s.swing.nearest_surface, t.swing.nearest_surface) << "step " << i;
    EXPECT_EQ(s.lateral_shift, t.lateral_shift) << "step " << i;
  }
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    EXPECT_EQ(a.trajectory[i].left, b.trajectory[i].left) << "sample " << i;
    EXPECT_EQ(a.trajectory[i].right, b.trajectory[i].right) << "sample " << i;
    EXPECT_EQ(a.trajectory[i].torso.position, b.trajectory[i].torso.position) << "sample " << i;
  }
}

// `polygmap plan`'s work (the torso path, then the plan) with the index cell `cell`.
Plan planOn(const std::vector<Polygon3>& polys, const TorsoPose& start, const std::string& gait, double cell,
            std::vector<TorsoPose>* path_out = nullptr) {
  PlanningParams pp;
  pp.gait = gait;
  pp.index_cell = cell;
  const std::vector<TorsoPose> path = stairTorsoPath(polys, start, pp);
  if (path_out) *path_out = path;
  return FootstepPlanner(pp, HumanoidDimensions()).plan(polys, start, path);
}

}  // namespace

TEST(TerrainIndex, SurfaceAtAndNearAreThoseOfAScanOfEverySurface) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto polys = tiltSome(test::clutteredStairs(1500, seed, true), seed, 13);
    const StairTerrain t(polys);
    ASSERT_EQ(t.indexCell(), 0.5);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> xy(-25.0, 25.0), near(-3.0, 4.0), size(0.0, 1.0);
    int hits = 0;
    for (int q = 0; q < 4000; ++q) {
      const Eigen::Vector2d p = q % 2 ? Eigen::Vector2d(xy(rng), xy(rng)) : Eigen::Vector2d(near(rng), 0.5 * near(rng));
      const int k = t.surfaceAt(p);
      ASSERT_EQ(k, scanSurfaceAt(t, p)) << "seed " << seed << " at " << p.transpose();
      hits += k >= 0;
      const Eigen::Vector2d hi = p + Eigen::Vector2d(size(rng), size(rng));
      std::vector<int> want;
      for (size_t j = 0; j < t.surfaces().size(); ++j) {
        const auto& s = t.surfaces()[j];
        if (s.hi.x() < p.x() - 0.1 || s.hi.y() < p.y() - 0.1 || s.lo.x() > hi.x() + 0.1 || s.lo.y() > hi.y() + 0.1) continue;
        want.push_back(static_cast<int>(j));
      }
      ASSERT_EQ(t.near(p, hi, 0.1), want) << "seed " << seed;
    }
    EXPECT_GT(hits, 1000) << "the queries should mostly land on surfaces";
  }
  // Stacked surfaces of equal height: the first in index order, as the scan picks.
  const std::vector<Polygon3> same{test::rect(0, 1, 0, 1, 0.2, 7), test::rect(0.5, 2, 0, 1, 0.2, 8), test::rect(0.2, 0.8, 0, 1, 0.1, 9)};
  const StairTerrain t(same);
  EXPECT_EQ(t.surfaces()[t.surfaceAt({0.7, 0.5})].id, 7);
  EXPECT_EQ(t.surfaces()[t.surfaceAt({1.5, 0.5})].id, 8);
  EXPECT_EQ(t.surfaceAt({std::nan(""), 0.5}), -1);
}

TEST(TerrainIndex, VisibleTopsAreThoseOfAScanOfEveryPair) {
  for (unsigned seed : {4u, 5u}) {
    const auto polys = tiltSome(test::clutteredStairs(800, seed, true), seed, 13);
    const std::vector<StanceContact> stance{{footprint(FootGeometry(), {-0.3, 0.1}, 0.0), 0.0},
                                            {footprint(FootGeometry(), {0.5, -0.1}, 0.1), 0.26}};
    const auto indexed = visibleTops(polys, stance);
    const auto scanned = test::scan_tops::scanVisibleTops(polys, stance, {});
    expectSamePolygons(indexed, scanned);
    int cut = 0;  // the map's overlaps did change something
    for (size_t i = 0; i < polys.size() && i < indexed.size(); ++i) cut += indexed[i].vertices != polys[i].vertices;
    EXPECT_GT(cut, 20) << "seed " << seed;
  }
}

TEST(TerrainIndex, PlansOnARandomizedMapAreThoseOfTheScan) {
  TorsoPose start;
  start.position = {-0.3, 0.0, 0.72};
  int ok = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    // Clutter spread wide (the staircase's plan, 22 steps) and clutter on the way (plans that
    // stop where it is: a step too high, a foot off its tread, a swing that cannot clear).
    for (bool near : {false, true}) {
      const auto polys = tiltSome(test::clutteredStairs(near ? 300 : 1200, seed, near), seed, 13);
      for (const char* gait : {"DS", "SS"}) {
        const Plan a = planOn(polys, start, gait, 0.5);
        const Plan b = planOn(polys, start, gait, kScanCell);
        SCOPED_TRACE(std::string(gait) + " seed " + std::to_string(seed) + (near ? " near" : " spread"));
        expectSamePlan(a, b);
        ok += a.ok;
      }
    }
  }
  EXPECT_GE(ok, 12) << "the spread maps' plans climb the staircase";
  // The stacked spiral (the torso path follows the turn; visibleTops on surfaces stacked 10 deep).
  TorsoPose s0;
  s0.position = {-0.4, 0.0, 0.72};
  std::vector<TorsoPose> pa, pb;
  const auto spiral = test::stackedSpiral(160);
  const Plan a = planOn(spiral, s0, "DS", 0.5, &pa);
  const Plan b = planOn(spiral, s0, "DS", kScanCell, &pb);
  expectSamePlan(a, b);
  ASSERT_EQ(pa.size(), pb.size());
  ASSERT_FALSE(pa.empty()) << "the spiral's torso path";
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].position, pb[i].position);
    EXPECT_EQ(pa[i].yaw, pb[i].yaw);
  }
}
