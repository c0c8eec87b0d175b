// Swept-volume edge clearance: on the nosing scenario's stairs every swing keeps its foot box
// (toe and heel) >= swing_clearance from every tread edge, nosing included, checked here by brute
// force independently of the solver; the lift is the lowest that does it.
#include <cmath>

#include <gtest/gtest.h>

#include "polygmap/planning/footstep_planner.hpp"
#include "polygmap/planning/swing_clearance.hpp"
#include "stair_polygons.hpp"

using namespace polygmap;
using namespace polygmap::planning;

namespace {

struct Edge {
  double x, z, y0, y1;  // a tread front edge (nosing): x, height, lateral extent
};
struct Tread {
  double x0, x1, y0, y1, z;
};

// The nosing scenario: 5 steps of 0.15 x 0.28 m, 0.03 m nosing, 1 m wide.
test::Stairs nosingStairs() {
  test::Stairs s;
  s.steps = 5;
  s.rise = 0.15;
  s.run = 0.28;
  s.nosing = 0.03;
  return s;
}

// Independent geometry: every tread's front edge (the nosing line) and its top rectangle.
void treadsOf(const test::Stairs& s, std::vector<Edge>& edges, std::vector<Tread>& treads) {
  for (int k = 1; k <= s.steps; ++k) {
    const double x0 = (k - 1) * s.run - s.nosing, x1 = k == s.steps ? k * s.run : k * s.run - s.nosing;
    edges.push_back({x0, k * s.rise, -0.5 * s.width, 0.5 * s.width});
    treads.push_back({x0, x1, -0.5 * s.width, 0.5 * s.width, k * s.rise});
  }
}

bool onTread(const Tread& t, const Eigen::Vector2d& p) { return p.x() >= t.x0 && p.x() <= t.x1 && p.y() >= t.y0 && p.y() <= t.y1; }

/// Brute force: distance from the foot box (rectangle r, sole z, height H) to the edge, sampling
/// the edge every 1 mm near the foot.
double boxEdgeDistance(const RotatingRectangle& r, double z, double H, const Edge& e) {
  double best = 1e9;
  const double c = std::cos(r.theta), s = std::sin(r.theta);
  for (double y = std::max(e.y0, r.centre.y() - 0.25); y <= std::min(e.y1, r.centre.y() + 0.25); y += 0.001) {
    const double dx = e.x - r.centre.x(), dy = y - r.centre.y();
    const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
    const double ex = std::max(0.0, std::abs(lx) - 0.5 * r.length), ey = std::max(0.0, std::abs(ly) - 0.5 * r.width);
    const double ez = std::max({0.0, z - e.z, e.z - (z + H)});
    best = std::min(best, std::sqrt(ex * ex + ey * ey + ez * ez));
  }
  return best;
}

struct SweepResult {
  double min_clearance = 1e9;  // while moving horizontally, edges of treads the foot is not wholly over
  double worst_penetration = 0.0;  // sole below a tread its footprint overlaps (any time)
};

SweepResult sweep(const PlannedStep& st, const std::vector<Edge>& edges, const std::vector<Tread>& treads, double H,
                  const SwingSolution& sol) {
  const FootGeometry foot;
  SweepResult out;
  const double T = st.request.t_lift + st.request.t_land;
  for (double t = 0.0; t <= T + 1e-12; t += 0.0005) {
    const Eigen::Vector3d p = swingPosition(st.request, sol, t);
    const RotatingRectangle r = footprint(foot, p.head<2>(), swingYaw(st.request, sol, t));
    const double u = swingProgress(t, st.request.t_lift, st.request.t_land, sol.rho);
    const auto corners = r.corners();
    for (size_t k = 0; k < treads.size(); ++k) {
      int in = 0;
      for (const auto& c : corners) in += onTread(treads[k], c);
      // Overlap of the footprint with the tread rectangle (corner tests both ways suffice here).
      bool overlap = in > 0;
      for (const auto& q : {Eigen::Vector2d(treads[k].x0, r.centre.y()), Eigen::Vector2d(treads[k].x1, r.centre.y())}) {
        overlap = overlap || r.contains(q);
      }
      if (overlap) out.worst_penetration = std::max(out.worst_penetration, treads[k].z - p.z());
      if (u > 0.0 && u < 1.0 && in < 4) out.min_clearance = std::min(out.min_clearance, boxEdgeDistance(r, p.z(), H, edges[k]));
    }
  }
  return out;
}

}  // namespace

TEST(SwingClearance, EverySwingClearsTheNosingByTheClearance) {
  const test::Stairs s = nosingStairs();
  const auto polys = test::stairPolygons(s);
  std::vector<Edge> edges;
  std::vector<Tread> treads;
  treadsOf(s, edges, treads);
  for (const char* gait : {"SS", "DS"}) {
    PlanningParams pp;
    pp.gait = gait;
    const Plan plan = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, [] {
      TorsoPose t;
      t.position = {-0.8, 0.0, 0.72};
      return t;
    }());
    ASSERT_TRUE(plan.ok) << plan.message();
    int climbing = 0;
    for (const auto& st : plan.steps) {
      const SweepResult r = sweep(st, edges, treads, pp.box_height, st.swing);
      EXPECT_GE(r.min_clearance, pp.swing_clearance) << gait << " step " << st.index;
      EXPECT_LE(r.worst_penetration, 0.002) << gait << " step " << st.index;
      if (st.footstep.position.z() > st.start.z() + 0.1) {
        ++climbing;
        // The lowest lift: tight on the edge (within 1 cm of c) ...
        EXPECT_LT(r.min_clearance, pp.swing_clearance + 0.01) << gait << " step " << st.index;
        // ... and 5 mm lower (same lift delay) it would not clear the edge or would hit a tread.
        SwingSolution lower = st.swing;
        lower.profile.z_apex -= 0.005;
        const SweepResult rl = sweep(st, edges, treads, pp.box_height, lower);
        EXPECT_TRUE(rl.min_clearance < pp.swing_clearance || rl.worst_penetration > 0.002) << gait << " step " << st.index;
      }
    }
    EXPECT_GE(climbing, 5) << gait;  // every tread is climbed onto
  }
}

TEST(SwingClearance, FlatGroundNeedsNoLiftDelayAndTheMinimumLift) {
  const std::vector<Polygon3> floor{test::rect(-3, 3, -3, 3, 0.0, 1)};
  const StairTerrain terrain(floor);
  ClearanceParams cp;
  const SwingClearanceSolver solver(cp, FootGeometry());
  SwingRequest req;
  req.start = {0, 0, 0};
  req.end = {0.5, 0, 0};
  const SwingSolution sol = solver.solve(terrain, req);
  ASSERT_TRUE(sol.ok) << sol.reason;
  EXPECT_NEAR(sol.lift, cp.min_lift, 1e-12);
  EXPECT_EQ(sol.rho, 0.0);  // the horizontal motion spans the whole swing
  EXPECT_EQ(sol.nearest_surface, -1);  // no edge near
}

TEST(SwingClearance, OneRiserNeedsTheEdgeHeightPlusClearance) {
  // Floor to x = 0, a 0.15 m step beyond; the foot goes from just before the riser onto the step.
  const std::vector<Polygon3> polys{test::rect(-3, 0, -1, 1, 0.0, 1), test::rect(0, 1, -1, 1, 0.15, 2)};
  const StairTerrain terrain(polys);
  ClearanceParams cp;
  const SwingClearanceSolver solver(cp, FootGeometry());
  SwingRequest req;
  req.start = {-0.17, 0, 0};   // toe 2 cm before the riser
  req.end = {0.13, 0, 0.15};   // heel 2 cm past the edge
  const SwingSolution sol = solver.solve(terrain, req);
  ASSERT_TRUE(sol.ok) << sol.reason;
  EXPECT_GE(sol.min_clearance, cp.clearance);
  EXPECT_EQ(sol.nearest_surface, 2);
  EXPECT_GT(sol.rho, 0.0);  // needs a vertical lift before moving towards the riser
  // Everywhere while moving the sole is above the edge + what the horizontal distance requires.
  EXPECT_GE(sol.profile.z_apex, 0.15 + cp.clearance);
  // A higher riser with the lift capped: no plan, with the reason.
  ClearanceParams capped = cp;
  capped.max_lift = 0.02;
  capped.min_lift = 0.0;
  const SwingSolution none = SwingClearanceSolver(capped, FootGeometry()).solve(terrain, req);
  EXPECT_FALSE(none.ok);
  EXPECT_EQ(none.reason, "no swing clears the stair edges by 0.03 m with a lift <= 0.02 m");
  // A landing inside the step's solid (below its top) is refused outright.
  req.end = {0.13, 0, 0.05};
  const SwingSolution inside = solver.solve(terrain, req);
  EXPECT_FALSE(inside.ok);
  EXPECT_EQ(inside.reason, "landing footprint is inside surface 2 (below its top)");
  // Non-finite input.
  req.end = {std::nan(""), 0, 0};
  EXPECT_FALSE(solver.solve(terrain, req).ok);
}
