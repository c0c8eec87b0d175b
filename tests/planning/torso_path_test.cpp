// The torso path along a turning staircase (stairTorsoPath) on hand-built maps: the stance-pair
// clearance against rectangle and wedge geometry; a left spiral of wedge treads gets a path on
// the tread bisectors, at the radius where both soles of a pair fit (analytic), turning by the
// wedge angle per tread, and the planner walks it with every whole sole on its tread; straight
// stairs keep the straight path.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "polygmap/planning/footstep_planner.hpp"
#include "polygmap/planning/torso_path.hpp"
#include "stair_polygons.hpp"

using namespace polygmap;
using namespace polygmap::planning;

namespace {

using test::spiralPolygons;

TorsoPose startAt(double x, double y = 0.0, double yaw = 0.0) {
  TorsoPose t;
  t.position = {x, y, 0.72};
  t.yaw = yaw;
  return t;
}

/// Analytic clearance of a sole inflated by c on a wedge of angle a (apex at the centre), sole
/// centre line perpendicular to the bisector at radius rho_line, the wedge unbounded outside:
/// the inflated sole's inner edge, at rho = rho_line - w/2 - c, has the run 2 rho tan(a/2)
/// between the radial edges; it must be L + 2c.
double wedgeInnerClearance(double rho_line, double a, const FootGeometry& f) {
  const double t = std::tan(a / 2);
  return (2.0 * (rho_line - 0.5 * f.width) * t - f.length) / (2.0 + 2.0 * t);
}

/// Analytic clearance of a sole inflated by c at the outer arc R_out of a wide wedge (the radial
/// edges far): the inflated outer edge, at rho = rho_line + w/2 + c, has the chord
/// 2 sqrt(R_out^2 - rho^2); it must be L + 2c (bisection on c).
double arcOuterClearance(double rho_line, double r_out, const FootGeometry& f) {
  double lo = -0.04, hi = 0.3;
  for (int i = 0; i < 60; ++i) {
    const double c = 0.5 * (lo + hi), rho = rho_line + 0.5 * f.width + c;
    const bool fits = rho < r_out && 2.0 * std::sqrt(r_out * r_out - rho * rho) >= f.length + 2.0 * c;
    (fits ? lo : hi) = c;
  }
  return lo;
}

/// The torso standing on a surface at height z (x along the flight, y 0, heading +x).
TorsoPose standingOn(double x, double z) {
  TorsoPose t = startAt(x);
  t.position.z() = z + 0.72;
  return t;
}

/// stairTorsoPath keeps the straight path ("does not turn") for `polys` from `start`.
void expectStraightPath(const std::vector<Polygon3>& polys, const TorsoPose& start, const StairPathOptions& o = {}) {
  std::string why;
  EXPECT_TRUE(stairTorsoPath(polys, start, PlanningParams(), o, &why).empty()) << why;
  EXPECT_NE(why.find("does not turn"), std::string::npos) << why;
}

std::vector<Eigen::Vector2d> ringOf(const Polygon3& p) {
  std::vector<Eigen::Vector2d> r;
  for (const auto& v : p.vertices) r.push_back(v.head<2>());
  return r;
}

}  // namespace

TEST(TorsoPath, StancePairClearanceMatchesTheGeometry) {
  const FootGeometry f;
  // A 0.40 x 0.60 m rectangular tread, the pair centred, heading +x: the sole has (0.40 - L) / 2
  // ahead and behind, and 0.30 - y_b - w/2 to the side edges.
  const std::vector<Eigen::Vector2d> rect{{0.0, -0.3}, {0.4, -0.3}, {0.4, 0.3}, {0.0, 0.3}};
  EXPECT_NEAR(stancePairClearance(rect, {0.2, 0.0}, 0.0, 0.10, f), std::min(0.5 * (0.40 - f.length), 0.30 - 0.10 - 0.5 * f.width), 1e-3);
  // Shifted 0.1 m to the left: the left sole is 0.3 - 0.2 - w/2 = 0.052 from the left edge.
  EXPECT_NEAR(stancePairClearance(rect, {0.2, 0.1}, 0.0, 0.10, f), 0.30 - 0.20 - 0.5 * f.width, 1e-3);
  // Too short for the sole: negative (only a shrunk sole fits), still exact.
  const std::vector<Eigen::Vector2d> shortr{{0.0, -0.3}, {0.22, -0.3}, {0.22, 0.3}, {0.0, 0.3}};
  EXPECT_NEAR(stancePairClearance(shortr, {0.11, 0.0}, 0.0, 0.10, f), 0.5 * (0.22 - f.length), 1e-3);
  // A 22 deg wedge reaching far out (r 0.25 .. 5 m), the pair across the bisector at radius R:
  // the inner sole (centre line at R - y_b) sets the clearance; R = 0.79 (the centroid of the
  // 0.25..1.15 m tread) leaves it shorter of tread than the sole.
  const double a = 22.0 * M_PI / 180.0;
  const auto wedge = ringOf(spiralPolygons(1, 22.0, 0.15, 0.25, 4.75)[1]);
  const Eigen::Vector2d centre(0.0, 0.25 + 0.5 * 4.75);
  const double bis = -M_PI / 2 + a / 2;
  for (double R : {0.79, 0.90, 1.20}) {
    const Eigen::Vector2d q = centre + R * Eigen::Vector2d(std::cos(bis), std::sin(bis));
    EXPECT_NEAR(stancePairClearance(wedge, q, bis + M_PI / 2, 0.10, f), wedgeInnerClearance(R - 0.10, a, f), 1e-3) << R;
  }
  EXPECT_LT(wedgeInnerClearance(0.79 - 0.10, a, f), 0.0);
  // Off the tread, or bad input: -inf.
  EXPECT_EQ(stancePairClearance(rect, {2.0, 0.0}, 0.0, 0.10, f), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(stancePairClearance(rect, {0.2, std::nan("")}, 0.0, 0.10, f), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(stancePairClearance({}, {0.2, 0.0}, 0.0, 0.10, f), -std::numeric_limits<double>::infinity());
}

TEST(TorsoPath, FollowsASpiralOnTheWalkingLineWhereBothSolesFit) {
  const auto polys = spiralPolygons(8, 22.0, 0.15, 0.25, 0.9);
  const PlanningParams pp;
  const FootGeometry f;
  std::string why;
  // Where the clearance is best, without the per-tread limit on the sideways move (tested in
  // PosesMoveOutwardAtMostMaxLateralStepPerTread): from a start 0.8 m away the limit keeps the
  // first poses nearer the start's line.
  StairPathOptions unlimited;
  unlimited.max_lateral_step = 0.0;
  const auto path = stairTorsoPath(polys, startAt(-0.8), pp, unlimited, &why);
  ASSERT_EQ(path.size(), 8u) << why;  // one pose per tread (no tail by default)
  const Eigen::Vector2d centre(0.0, 0.7);
  const double a = 22.0 * M_PI / 180.0;
  // On these wedges (r 0.25..1.15 m) no radius gives both soles the wanted 3 cm, so the poses go
  // where the smaller clearance is largest: the inner sole's room between the risers equals the
  // outer sole's room to the outer arc. Analytic, by bisection on the radius.
  double lo = 0.6, hi = 1.1;
  for (int i = 0; i < 60; ++i) {
    const double R = 0.5 * (lo + hi);
    (wedgeInnerClearance(R - pp.y_b, a, f) < arcOuterClearance(R + pp.y_b, 1.15, f) ? lo : hi) = R;
  }
  const double R_star = 0.5 * (lo + hi), c_star = wedgeInnerClearance(R_star - pp.y_b, a, f);
  EXPECT_GT(c_star, pp.tread_margin);    // the sole fits with the planner's margin ...
  EXPECT_LT(c_star, 0.03);               // ... but not with the wanted clearance
  // The centroid radius, where the inner sole is short of tread (the old path).
  const double rc = 2.0 / 3.0 * (std::pow(1.15, 3) - std::pow(0.25, 3)) / (1.15 * 1.15 - 0.25 * 0.25) * std::sin(a / 2) / (a / 2);
  EXPECT_LT(wedgeInnerClearance(rc - pp.y_b, a, f), 0.0);
  // Interior poses (the first one's heading comes from the start, the last one's from a chord):
  // on the tread's bisector at R*, heading tangent to the circle, turning a per tread. R* within
  // the 5 mm search step and the polygonal outer arc (1.3 mm inside the circle).
  for (int k = 1; k + 1 < 8; ++k) {
    const Eigen::Vector2d q = path[k].position.head<2>() - centre;
    EXPECT_NEAR(q.norm(), R_star, 6e-3) << k;
    EXPECT_NEAR(std::remainder(std::atan2(q.y(), q.x()) - (-M_PI / 2 + (k + 0.5) * a), 2 * M_PI), 0.0, 2e-3) << k;
    EXPECT_NEAR(std::remainder(path[k].yaw - (std::atan2(q.y(), q.x()) + M_PI / 2), 2 * M_PI), 0.0, 2e-3) << k;
    if (k >= 2) {
      EXPECT_NEAR(std::remainder(path[k].yaw - path[k - 1].yaw, 2 * M_PI), a, 2e-3) << k;
    }
  }
  // Every pose: both soles of the pair fit their tread with more than the planner's margin.
  for (int k = 0; k < 8; ++k) {
    EXPECT_GT(stancePairClearance(ringOf(polys[k + 1]), path[k].position.head<2>(), path[k].yaw, pp.y_b, f), pp.tread_margin) << k;
    EXPECT_NEAR(path[k].position.z(), (k + 1) * 0.15 + pp.torso_height, 1e-9) << k;
  }
  // foot_clearance 0: the poses stay at the centroids.
  StairPathOptions o0 = unlimited;
  o0.foot_clearance = 0.0;
  const auto at_centroids = stairTorsoPath(polys, startAt(-0.8), pp, o0);
  ASSERT_EQ(at_centroids.size(), 8u);
  for (int k = 0; k < 8; ++k) EXPECT_NEAR((at_centroids[k].position.head<2>() - centre).norm(), rc, 2e-3) << k;
  // A wide spiral (r 0.25..2.25 m): the centroids already give the clearance; they are kept.
  const auto wide = spiralPolygons(8, 22.0, 0.15, 0.25, 2.0);
  const auto wpath = stairTorsoPath(wide, startAt(-0.8), pp, unlimited);
  ASSERT_EQ(wpath.size(), 8u);
  const auto wide_centroids = stairTorsoPath(wide, startAt(-0.8), pp, o0);
  ASSERT_EQ(wide_centroids.size(), 8u);
  for (int k = 0; k < 8; ++k) EXPECT_LT((wpath[k].position - wide_centroids[k].position).norm(), 1e-9) << k;
  // A medium one (r 0.25..1.35 m): at the centroids (r 0.92 m) the inner sole has 1.7 cm; the
  // poses move out to the nearest radius giving 3 cm (within the 5 mm step).
  const auto mid = spiralPolygons(8, 22.0, 0.15, 0.25, 1.1);
  const Eigen::Vector2d mc(0.0, 0.25 + 0.55);
  const auto mpath = stairTorsoPath(mid, startAt(-0.8), pp, unlimited);
  ASSERT_EQ(mpath.size(), 8u);
  lo = 0.6, hi = 1.3;
  for (int i = 0; i < 60; ++i) {
    const double R = 0.5 * (lo + hi);
    (wedgeInnerClearance(R - pp.y_b, a, f) < 0.03 ? lo : hi) = R;
  }
  for (int k = 1; k + 1 < 8; ++k) {
    const double R = (mpath[k].position.head<2>() - mc).norm();
    EXPECT_GE(R, hi - 1e-3) << k;  // at least the clearance ...
    EXPECT_LE(R, hi + 6e-3) << k;  // ... at the first 5 mm step from the centroid giving it
  }
  // With a tail, the path continues straight along the last heading.
  StairPathOptions o;
  o.tail = 0.5;
  const auto tailed = stairTorsoPath(polys, startAt(-0.8), pp, o);
  ASSERT_EQ(tailed.size(), 9u);
  EXPECT_NEAR((tailed[8].position - tailed[7].position).head<2>().norm(), 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(tailed[8].yaw, tailed[7].yaw);
}

TEST(TorsoPath, OnATreadWithOneTreadMappedAheadTheTurnIsSeen) {
  // The map of a spiral up to tread 4, the robot on tread 3's walking line: one tread ahead,
  // whose heading alone does not turn; with the tread under the robot, it turns by a.
  const auto polys = spiralPolygons(4, 22.0, 0.15, 0.25, 0.9);
  const double a = 22.0 * M_PI / 180.0, bis = -M_PI / 2 + 2.5 * a;
  TorsoPose st = startAt(0.0);
  st.position.head<2>() = Eigen::Vector2d(0.0, 0.7) + 0.95 * Eigen::Vector2d(std::cos(bis), std::sin(bis));
  st.position.z() = 3 * 0.15 + 0.72;
  st.yaw = bis + M_PI / 2;
  std::string why;
  const auto path = stairTorsoPath(polys, st, PlanningParams(), {}, &why);
  ASSERT_EQ(path.size(), 1u) << why;
  EXPECT_NEAR(path[0].position.z(), 4 * 0.15 + 0.72, 1e-9);
  // Straight stairs, the robot on a tread: still straight.
  test::Stairs s;
  const auto sp = test::stairPolygons(s);
  TorsoPose on = startAt(0.0);
  const StairTerrain terrain(sp);
  bool found = false;
  for (const auto& surf : terrain.surfaces()) {
    if (surf.polygon->vertices[0].z() > 0.05 && !found) {
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      for (const auto& v : surf.ring) c += v;
      on.position.head<2>() = c / surf.ring.size();
      on.position.z() = surf.polygon->vertices[0].z() + 0.72;
      found = true;
    }
  }
  ASSERT_TRUE(found);
  EXPECT_TRUE(stairTorsoPath(sp, on, PlanningParams(), {}, &why).empty());
  EXPECT_NE(why.find("does not turn"), std::string::npos) << why;
}

TEST(TorsoPath, SteppingOffTheLastTreadOntoAFloorWhoseCentroidIsAsideIsNoTurn) {
  // Straight stairs going down: the robot on the last tread (x 0..0.3, z 0.15), ahead the floor,
  // a 3 m x 4 m polygon whose centroid lies 1.5 m to the side. The heading towards that centroid
  // is 78 deg off the robot's, but the stairs do not turn: the straight path is kept.
  const std::vector<Polygon3> polys{test::rect(0.0, 0.3, -0.5, 0.5, 0.15, 2), test::rect(0.3, 3.3, -0.5, 3.5, 0.0, 1)};
  TorsoPose on = startAt(0.15);
  on.position.z() = 0.15 + 0.72;
  std::string why;
  EXPECT_TRUE(stairTorsoPath(polys, on, PlanningParams(), {}, &why).empty()) << why;
  EXPECT_NE(why.find("does not turn"), std::string::npos) << why;
  // With every surface counted as a tread (the previous rule) and its centroid as its pose, the
  // floor's centroid made a turn.
  StairPathOptions all;
  all.max_tread_area = 1e9;
  all.max_top_offset = 0.0;
  EXPECT_FALSE(stairTorsoPath(polys, on, PlanningParams(), all, &why).empty());
}

TEST(TorsoPath, PosesMoveOutwardAtMostMaxLateralStepPerTread) {
  // The 22 deg wedges of r 0.25..1.15 m want their pairs at R* ~ 0.97 m; the robot stands at the
  // first riser at radius 0.7 m (no walkway left to shift on). Each pose's radius differs from
  // the previous one's (the start's for the first) by at most max_lateral_step (+ the tangent vs
  // radius difference of the 5 mm grid), reaching R* after a few treads; without the limit the
  // first pose jumps the whole way, which no single step from the start reaches.
  const auto polys = spiralPolygons(8, 22.0, 0.15, 0.25, 0.9);
  const Eigen::Vector2d centre(0.0, 0.7);
  const PlanningParams pp;
  const TorsoPose start = startAt(-0.15);
  StairPathOptions o;
  ASSERT_DOUBLE_EQ(o.max_lateral_step, 0.08);
  const auto path = stairTorsoPath(polys, start, pp, o);
  ASSERT_EQ(path.size(), 8u);
  double r_prev = (start.position.head<2>() - centre).norm();
  for (size_t k = 0; k < path.size(); ++k) {
    const double r = (path[k].position.head<2>() - centre).norm();
    EXPECT_LE(std::abs(r - r_prev), o.max_lateral_step + 0.01) << k;
    r_prev = r;
  }
  EXPECT_NEAR((path[5].position.head<2>() - centre).norm(), (path[6].position.head<2>() - centre).norm(), 6e-3);
  EXPECT_GT((path[5].position.head<2>() - centre).norm(), 0.95);
  o.max_lateral_step = 0.0;  // unlimited
  const auto jump = stairTorsoPath(polys, start, pp, o);
  ASSERT_EQ(jump.size(), 8u);
  EXPECT_GT((jump[0].position.head<2>() - centre).norm() - (start.position.head<2>() - centre).norm(), 0.2);
}

TEST(TorsoPath, StraightStairsKeepTheStraightPath) {
  test::Stairs s;
  std::string why;
  EXPECT_TRUE(stairTorsoPath(test::stairPolygons(s), startAt(-0.5), PlanningParams(), {}, &why).empty());
  EXPECT_NE(why.find("does not turn"), std::string::npos) << why;
  // Bad input: an explicit reason, no path.
  EXPECT_TRUE(stairTorsoPath({}, startAt(-0.5), PlanningParams(), {}, &why).empty());
  EXPECT_NE(why.find("no surface"), std::string::npos) << why;
  EXPECT_TRUE(stairTorsoPath(test::stairPolygons(s), startAt(std::nan("")), PlanningParams(), {}, &why).empty());
  EXPECT_NE(why.find("not finite"), std::string::npos) << why;
}

TEST(TorsoPath, ThePlannerClimbsTheSpiralAlongItWithEveryFootOnItsTread) {
  const auto polys = spiralPolygons(8, 22.0, 0.15, 0.25, 0.9);
  for (const char* gait : {"DS", "SS"}) {
    PlanningParams pp;
    pp.gait = gait;
    const FootstepPlanner planner(pp, HumanoidDimensions());
    const TorsoPose start = startAt(-0.5);
    const auto path = stairTorsoPath(polys, start, pp);
    ASSERT_FALSE(path.empty());
    const Plan p = planner.plan(polys, start, path);
    ASSERT_TRUE(p.ok) << gait << ": " << p.message();
    // Every tread 2..9 (ids) is stepped on, in order, and every sole's centre is on its tread.
    int last_id = 1;
    const StairTerrain terrain(polys);
    for (const auto& s : p.steps) {
      EXPECT_GE(s.footstep.tread_id, last_id) << gait << " step " << s.index;
      last_id = std::max(last_id, s.footstep.tread_id);
      const auto r = footprint(FootGeometry(), s.footstep.position.head<2>(), s.footstep.yaw);
      const int k = terrain.surfaceAt(r.centre);
      ASSERT_GE(k, 0);
      EXPECT_EQ(terrain.surfaces()[k].id, s.footstep.tread_id) << gait << " step " << s.index;
      // The whole sole on its tread, the inner one too (at the centroids the inner sole had
      // 0.25 m of tread along the heading, less than its 0.26 m: the heel overhung 1-2 cm) —
      // except the heel's deliberate overhang for riser_toe_margin at the toe (<= 1 cm here,
      // the planner reports it; up to its max_heel_overhang here: from the start 0.5 m before
      // the first tread the poses move out towards R* by at most max_lateral_step per tread, so
      // the first treads' inner soles have less room): the toe corners on the tread, the heel
      // ones within it.
      EXPECT_LE(s.heel_overhang, PlanningParams().max_heel_overhang + 1e-9) << gait << " step " << s.index;
      EXPECT_EQ(s.toe_overhang, 0.0) << gait << " step " << s.index;
      const Eigen::Vector2d heading(std::cos(s.footstep.yaw), std::sin(s.footstep.yaw));
      for (const auto& corner : r.corners()) {
        const bool heel = heading.dot(corner - s.footstep.position.head<2>()) < 0;
        const Eigen::Vector2d probe = heel ? Eigen::Vector2d(corner + (s.heel_overhang + 1e-6) * heading) : corner;
        EXPECT_TRUE(pointInPolygon(terrain.surfaces()[k].ring, probe)) << gait << " step " << s.index;
      }
    }
    EXPECT_EQ(last_id, 9) << gait;
  }
}

namespace {
Polygon3 mapPolygon(int id, double z, const std::vector<Eigen::Vector2d>& xy) {
  Polygon3 p;
  for (const auto& q : xy) p.vertices.emplace_back(q.x(), q.y(), z);
  p.normal = Eigen::Vector3d::UnitZ();
  p.offset = z;
  p.id = id;
  return p;
}
}  // namespace

TEST(TorsoPath, OnTheLastTreadButOneTheTopTreadRoundTheTurnDoesNotTurnTheFeetAway) {
  // Suite case 24 (seed 100027, DS, 10.8 deg spiral, 0.9 m wide): the map a run built (ids as
  // in its map.json; the floor as a rectangle), the robot standing square (yaw 0.269) on tread 4
  // with the two treads above mapped. The top tread's outline (merged with the central column's
  // top, 0.52 m^2) reaches 0.5 m round the turn: the first pose's central difference towards its
  // centroid pointed 80 deg (for a tread square at about 26), the left foot went 0.45 m wide
  // ("step too wide"), and the pose on the top tread headed back across it. Now the plan climbs
  // both treads with every sole's centre on its tread and each pair turned by less than 25 deg.
  using V = Eigen::Vector2d;
  const std::vector<Polygon3> polys = {
      test::rect(-0.44, 4.07, -1.82, 3.09, 0.002, 1),
      mapPolygon(2, 0.468, {V(1.179, -0.048), V(1.189, -0.028), V(1.342, 0.094), V(1.289, 0.168), V(1.059, 0.418),
                            V(0.770, 0.707), V(0.760, 0.754), V(0.990, 1.043), V(0.990, 1.063), V(1.061, 1.134),
                            V(1.057, 1.141), V(0.953, 1.099), V(0.854, 1.040), V(0.834, 1.040), V(0.764, 1.000),
                            V(0.744, 1.000), V(0.674, 0.960), V(0.654, 0.960), V(0.334, 0.810), V(0.314, 0.810),
                            V(-0.351, 0.508), V(-0.349, 0.500), V(-0.177, 0.480), V(-0.167, 0.470), V(-0.087, 0.470),
                            V(-0.077, 0.460), V(0.086, 0.460), V(0.437, 0.550), V(0.537, 0.600), V(0.604, 0.619),
                            V(0.651, 0.572), V(1.084, -0.112)}),
      mapPolygon(3, 0.118, {V(0.370, -0.399), V(0.370, -0.334), V(0.310, -0.074), V(0.310, -0.023), V(0.300, -0.013),
                            V(0.280, 0.137), V(0.270, 0.147), V(0.209, 0.472), V(0.184, 0.460), V(0.013, 0.450),
                            V(0.000, 0.437), V(0.000, -0.427), V(0.013, -0.440)}),
      mapPolygon(4, 0.234, {V(0.507, -0.370), V(0.537, -0.350), V(0.567, -0.350), V(0.597, -0.330), V(0.626, -0.330),
                            V(0.686, -0.300), V(0.717, -0.300), V(0.741, -0.276), V(0.500, 0.316), V(0.490, 0.367),
                            V(0.460, 0.417), V(0.450, 0.467), V(0.418, 0.520), V(0.344, 0.510), V(0.220, 0.469),
                            V(0.220, 0.414), V(0.270, 0.204), V(0.270, 0.154), V(0.320, -0.056), V(0.320, -0.107),
                            V(0.330, -0.117), V(0.381, -0.401)}),
      mapPolygon(5, 0.352, {V(1.036, -0.130), V(1.059, -0.130), V(1.070, -0.084), V(0.829, 0.278), V(0.789, 0.357),
                            V(0.639, 0.588), V(0.596, 0.621), V(0.430, 0.538), V(0.430, 0.484), V(0.710, -0.217),
                            V(0.753, -0.292)})};
  PlanningParams pp;
  pp.gait = "DS";
  TorsoPose start;
  start.position = {0.4717, -0.111, 0.2346 + pp.torso_height};
  start.yaw = 0.269;
  StartFeet feet;
  feet.left = {0.441, -0.0157, 0.2345};
  feet.right = {0.5025, -0.2062, 0.2348};
  feet.left_yaw = feet.right_yaw = 0.269;
  const auto path = stairTorsoPath(polys, start, pp);
  ASSERT_FALSE(path.empty());
  const Plan p = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, start, path, 8, nullptr, &feet);
  ASSERT_TRUE(p.ok) << p.message();
  const StairTerrain terrain(polys);
  std::vector<int> ids;
  double yaw_prev = start.yaw;
  for (const auto& s : p.steps) {
    if (ids.empty() || ids.back() != s.footstep.tread_id) ids.push_back(s.footstep.tread_id);
    const auto r = footprint(FootGeometry(), s.footstep.position.head<2>(), s.footstep.yaw);
    const int k = terrain.surfaceAt(r.centre);
    ASSERT_GE(k, 0);
    EXPECT_EQ(terrain.surfaces()[k].id, s.footstep.tread_id) << "step " << s.index;
    EXPECT_LT(std::abs(std::remainder(s.footstep.yaw - yaw_prev, 2 * M_PI)), 25.0 * M_PI / 180.0) << "step " << s.index;
    if (s.index % 2 == 1) yaw_prev = s.footstep.yaw;  // a DS pair shares its heading
  }
  EXPECT_EQ(ids, (std::vector<int>{5, 2}));
}

TEST(TorsoPath, ATopSeenOnlyInPartToOneSideDoesNotTurnThePath) {
  // Suite n200 seed 1 case 26 (DS, 5 deg spiral, 0.88 m wide): the robot square on the last tread
  // (x 0..0.3, z 0.30), the top (z 0.45) mapped only where the camera saw it, mostly to the
  // left (x 0.3..0.7, y -0.2..1.2: its centroid 0.5 m aside). Towards that centroid the pose
  // turned 29 deg (the first pose's limit) and the path swung 0.5 m left: "step too wide
  // (0.66 m > 0.40 m)". The top's pose is on the line ahead, half a tread spacing inside it
  // (x 0.45): no turn, the straight path.
  const std::vector<Polygon3> polys{test::rect(-2.0, 0.0, -1.0, 1.0, 0.15, 1), test::rect(0.0, 0.3, -0.44, 0.44, 0.30, 2),
                                    test::rect(0.3, 0.7, -0.2, 1.2, 0.45, 3)};
  const TorsoPose on = standingOn(0.15, 0.30);
  expectStraightPath(polys, on);
  std::string why;
  // The centroid as the top's pose (max_top_offset 0): the path turns towards it.
  StairPathOptions centroids;
  centroids.max_top_offset = 0.0;
  const auto turned = stairTorsoPath(polys, on, PlanningParams(), centroids, &why);
  ASSERT_FALSE(turned.empty()) << why;
  EXPECT_GT(turned.back().position.y(), 0.3);
}

TEST(TorsoPath, AGentleSpiralSeenThroughANarrowViewIsSeenFromTheTreadsOwnHeadings) {
  // A 4.5 deg spiral (r 1.0..2.2 m) seen from the floor with four treads mapped, each only where
  // a narrow view reaches (|y| <= 0.4 m, as the camera's field of view cuts a wide flight): the
  // cut treads' centroids lie on a straight line, so the chords between them turn 3 deg, under
  // min_turn (10); the treads' own headings (across their long axes) turn about 3 x 4.5 deg: a
  // turning staircase. (Suite n200 seed 1 case 60: walked straight up this way, at the top, 27 deg
  // round, the step onto it came out too long.)
  auto polys = spiralPolygons(4, 4.5, 0.15, 1.0, 1.2);
  auto clipY = [](const Polygon3& p, double lim, double sgn) {  // keep sgn * y <= lim
    Polygon3 o = p;
    o.vertices.clear();
    for (size_t i = 0; i < p.vertices.size(); ++i) {
      const Eigen::Vector3d& a = p.vertices[i];
      const Eigen::Vector3d& b = p.vertices[(i + 1) % p.vertices.size()];
      const bool ia = sgn * a.y() <= lim, ib = sgn * b.y() <= lim;
      if (ia) o.vertices.push_back(a);
      if (ia != ib) o.vertices.push_back(a + (lim - sgn * a.y()) / (sgn * (b.y() - a.y())) * (b - a));
    }
    return o;
  };
  for (size_t k = 1; k < polys.size(); ++k) polys[k] = clipY(clipY(polys[k], 0.4, 1.0), 0.4, -1.0);
  std::string why;
  StairPathOptions chords;
  chords.min_tread_aspect = 0.0;
  expectStraightPath(polys, startAt(-0.5), chords);
  const auto path = stairTorsoPath(polys, startAt(-0.5), PlanningParams(), {}, &why);
  ASSERT_EQ(path.size(), 4u) << why;
  // Standing on tread 2 (its middle, z 0.30) still heading 0 (the flight walked straight so far),
  // with treads 3 and 4 ahead: tread 4 lies 15.75 deg round from the robot's heading.
  const Eigen::Vector2d mid2 = Eigen::Vector2d(0.0, 1.6) + 1.6 * Eigen::Vector2d(std::sin(6.75 * M_PI / 180), -std::cos(6.75 * M_PI / 180));
  TorsoPose on2 = startAt(mid2.x(), mid2.y());
  on2.position.z() = 0.30 + 0.72;
  const std::vector<Polygon3> ahead(polys.begin() + 2, polys.end());  // treads 2-4
  EXPECT_TRUE(stairTorsoPath(ahead, on2, PlanningParams(), chords, &why).empty()) << why;
  EXPECT_FALSE(stairTorsoPath(ahead, on2, PlanningParams(), {}, &why).empty()) << why;
  // Straight stairs stay straight (their outlines' axes agree), also cut the same way.
  test::Stairs s;
  s.steps = 6;
  auto straight = test::stairPolygons(s);
  for (size_t k = 1; k < straight.size(); ++k) straight[k] = clipY(clipY(straight[k], 0.4, 1.0), 0.4, -1.0);
  EXPECT_TRUE(stairTorsoPath(straight, startAt(-0.5), PlanningParams(), {}, &why).empty()) << why;
}

TEST(TorsoPath, TheFloorAfterTheLastTreadDownIsAheadSquareToThatTread) {
  // Suite n200 seed 1 case 101 (SS, straight stairs down): the torso over the back of the last
  // tread but one (x 2.23..2.50, z 0.18), the last tread (x 2.50..2.80, z 0.09) mapped with its
  // centroid 6 cm to the right, then the floor (large). The floor's pose continued the 0.17 m
  // chord from the torso to that centroid: 2 cm onto the floor, heading -21 deg — a "turn", and
  // the turning path left no station off the last tread ("walkway too short"). The floor's pose
  // is on the line square to the last tread, 0.15 m onto the floor: no turn.
  const std::vector<Polygon3> polys{test::rect(2.23, 2.50, -0.47, 0.47, 0.18, 7), test::rect(2.50, 2.80, -0.47, 0.35, 0.09, 8),
                                    test::rect(2.80, 5.50, -1.0, 3.0, 0.0, 9)};
  const TorsoPose on = standingOn(2.49, 0.18);
  expectStraightPath(polys, on);
  // The planner then walks straight off the last tread onto the floor.
  PlanningParams pp;
  pp.gait = "SS";
  const Plan p = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, on, {}, 6);
  ASSERT_TRUE(p.ok) << p.message();
  bool on_floor = false;
  for (const auto& s : p.steps) on_floor = on_floor || s.footstep.tread_id == 9;
  EXPECT_TRUE(on_floor);
}
