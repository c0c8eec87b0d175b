#include "polygmap/foothold/foothold_generator.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

using namespace polygmap;
using namespace polygmap::foothold;

namespace {

Polygon3 rect(double x0, double y0, double x1, double y1, double z) {
  Polygon3 p;
  p.vertices = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
  p.offset = z;
  p.area = (x1 - x0) * (y1 - y0);
  return p;
}

// A polygon given in a frame at (bx, by) with heading psi, returned in the world.
Polygon3 inFrame(const Polygon3& p, double bx, double by, double psi) {
  Polygon3 q = p;
  for (auto& v : q.vertices) {
    const double x = v.x(), y = v.y();
    v.x() = bx + std::cos(psi) * x - std::sin(psi) * y;
    v.y() = by + std::sin(psi) * x + std::cos(psi) * y;
  }
  q.offset = p.vertices[0].z();
  return q;
}

const FootGeometry kFoot;  // 0.26 x 0.096 m (KUAVO)
const Pose kBase = Pose::fromXYZYaw(0, 0, 0.8, 0);

int cellsAt(const cv::Mat1b& m) { return cv::countNonZero(m); }

}  // namespace

TEST(FootholdGenerator, KernelIsSizedFromTheFoot) {
  FootholdGenerator gen({}, kFoot);
  // 13 cells each way along the heading (0.13 m = L/2: the reference's 13 erosions), and
  // ceil((0.048 + 0.03) / 0.01) = 8 across.
  EXPECT_EQ(gen.kernel().cols, 27);
  EXPECT_EQ(gen.kernel().rows, 17);
  EXPECT_EQ(cellsAt(gen.kernel()), 27 * 17);
  FootholdParams sq;
  sq.erosion = "square";
  EXPECT_EQ(FootholdGenerator(sq, kFoot).kernel().rows, 27);
  EXPECT_EQ(FootholdGenerator(sq, kFoot).kernel().cols, 27);
  // A yaw tolerance widens the kernel, symmetrically, and contains the straight one.
  FootholdParams yawed;
  yawed.yaw_tolerance_deg = 10;
  const FootholdGenerator yawed_gen(yawed, kFoot);
  const cv::Mat1b& k = yawed_gen.kernel();
  const int cr = k.rows / 2, cc = k.cols / 2;
  for (int r = -8; r <= 8; ++r) {
    for (int c = -13; c <= 13; ++c) EXPECT_TRUE(k(cr + r, cc + c)) << r << "," << c;
  }
  for (int r = 0; r < k.rows; ++r) {
    for (int c = 0; c < k.cols; ++c) EXPECT_EQ(k(r, c), k(k.rows - 1 - r, k.cols - 1 - c));
  }
  // The rotated foot's corner (0.13 cos 10 + 0.048 sin 10 ~ 0.136 along) needs more than 13 cells.
  EXPECT_GT(cellsAt(k), 27 * 17);
}

TEST(FootholdGenerator, RasterisesTheConvexHullWithPlaneHeights) {
  FootholdParams p;
  p.g_z = 1.0;
  FootholdGenerator gen(p, kFoot);
  // An L-shaped polygon: its convex hull (the paper's H_i) fills the notch.
  Polygon3 L;
  L.vertices = {{0.1, 0.1, 0.3}, {0.5, 0.1, 0.3}, {0.5, 0.2, 0.3}, {0.2, 0.2, 0.3}, {0.2, 0.5, 0.3}, {0.1, 0.5, 0.3}};
  L.offset = 0.3;
  const auto res = gen.generate({L}, kBase, 0.0);
  EXPECT_EQ(res.half, 80);
  EXPECT_EQ(res.height.rows, 161);
  auto at = [&](double x, double y) {
    return res.height(static_cast<int>(std::lround(y / 0.01)) + 80, static_cast<int>(std::lround(x / 0.01)) + 80);
  };
  EXPECT_FLOAT_EQ(at(0.15, 0.15), 0.3f);
  EXPECT_FLOAT_EQ(at(0.3, 0.3), 0.3f);  // inside the hull, outside the L
  EXPECT_TRUE(std::isnan(at(0.45, 0.45)));  // outside the hull
  // Hull = square 0.4 x 0.4 minus the triangle (0.5,0.2)-(0.2,0.5)-(0.5,0.5): cell centres inside.
  int expect = 0;
  for (int i = 10; i <= 50; ++i) {
    for (int j = 10; j <= 50; ++j) {
      if (i + j <= 70) ++expect;
    }
  }
  EXPECT_EQ(cv::countNonZero(res.height == res.height), expect);  // non-NaN cells
  // A tilted plane: z = 0.1 + 0.2 x.
  Polygon3 t = rect(0.2, -0.2, 0.6, 0.2, 0.0);
  t.normal = Eigen::Vector3d(-0.2, 0, 1).normalized();
  t.offset = 0.1 * t.normal.z();
  for (auto& v : t.vertices) v.z() = 0.1 + 0.2 * v.x();
  const auto rt = gen.generate({t}, kBase, 0.0);
  EXPECT_NEAR(rt.height(80, 80 + 30), 0.1 + 0.2 * 0.30, 1e-6);
  EXPECT_NEAR(rt.height(80 + 20, 80 + 55), 0.1 + 0.2 * 0.55, 1e-6);
}

TEST(FootholdGenerator, RangeFilterMaxHeightAndFootHeightFilter) {
  FootholdGenerator gen({}, kFoot);
  // A big floor (range-cut at |x|, |y| <= 0.8), a box at 0.1 on top of it (max wins), and a
  // wall-top at 0.5 (> z_foot + g_z = 0.2: removed).
  const auto res = gen.generate({rect(-3, -3, 3, 3, 0.0), rect(0.2, -0.1, 0.4, 0.1, 0.1), rect(-0.5, -0.5, -0.3, 0.5, 0.5)}, kBase,
                                0.0);
  EXPECT_EQ(res.polygons_used, 3);
  const int valid = cv::countNonZero(res.height == res.height);
  EXPECT_EQ(valid, 161 * 161 - 21 * 101);  // all but the removed wall-top cells
  EXPECT_FLOAT_EQ(res.height(80, 80 + 30), 0.1f);
  EXPECT_FLOAT_EQ(res.height(80, 80 + 50), 0.0f);
  EXPECT_TRUE(std::isnan(res.height(80, 80 - 40)));
}

TEST(FootholdGenerator, LayersAndErosionOnOneTread) {
  FootholdParams foot_sized;
  foot_sized.margin_along_preferred = 0.0;  // the foot-sized erosion alone (the preferred margin: below)
  FootholdGenerator gen(foot_sized, kFoot);
  // Floor at the sole height and one tread 0.15 up at x in [0.30, 0.60] (31 cell centres), y in
  // [-0.5, 0.5] (101 centres).
  const auto res = gen.generate({rect(-3, -3, 3, 3, 0.0), rect(0.30, -0.5, 0.60, 0.5, 0.15)}, kBase, 0.0);
  ASSERT_EQ(res.layers.size(), 2u);
  EXPECT_NEAR(res.layers[0].z_max, 0.0, 1e-6);
  EXPECT_NEAR(res.layers[1].z_min, 0.15, 1e-6);
  EXPECT_EQ(res.layers[1].cells, 31 * 101);
  // Eroded by 13 along and 8 across: x centres 0.43..0.47, y -0.42..0.42.
  EXPECT_EQ(res.layers[1].eroded_cells, 5 * 85);
  EXPECT_TRUE(res.layers[1].eroded(80, 80 + 43));
  EXPECT_FALSE(res.layers[1].eroded(80, 80 + 42));
  EXPECT_TRUE(res.layers[1].eroded(80 + 42, 80 + 45));
  EXPECT_FALSE(res.layers[1].eroded(80 + 43, 80 + 45));
  ASSERT_TRUE(res.found()) << res.reason;
  // p*: nearest eroded cell (0.43, 0); centred along the heading to 0.45 — the tread's middle.
  EXPECT_NEAR(res.primary->nearest_cell.x(), 0.43, 1e-9);
  EXPECT_NEAR(res.primary->position.x(), 0.45, 1e-9);
  EXPECT_NEAR(res.primary->position.y(), 0.0, 1e-9);
  EXPECT_NEAR(res.primary->position.z(), 0.15, 1e-6);
  EXPECT_NEAR(res.theta_rel, 0.0, 1e-12);
  // Clearance: 0.15 m to the tread's front and back edges (raster: +-half a cell), foot 0.02 m.
  EXPECT_NEAR(res.primary->edge_distance, 0.15, 0.01);
  EXPECT_NEAR(res.primary->foot_margin, 0.02, 0.01);
  EXPECT_FALSE(res.secondary.has_value());  // nothing higher within g_z
  // The sole layer (|z - z_foot| <= 0.04) is the floor, eroded on its own: the floor cells a
  // foot fits on (away from the raster border and from the tread).
  EXPECT_EQ(cellsAt(res.sole_layer), 161 * 161 - 31 * 101);
  EXPECT_TRUE(res.sole_layer_eroded(80, 80));
  EXPECT_FALSE(res.sole_layer_eroded(80, 80 + 20));  // toe would be at 0.33, on the tread
  EXPECT_TRUE(res.sole_layer_eroded(80, 80 + 16));   // toe at 0.29
  EXPECT_FALSE(res.sole_layer_eroded(80, 80 - 68));  // heel beyond the raster

  // With the default preferred margin (1 cm ahead and behind) the 0.30 m tread has room for it:
  // eroded by 14 along, x centres 0.44..0.46; the candidate is the same middle, and the floor
  // (the sole layer) too is eroded with the foot-sized kernel as before.
  const auto pref = FootholdGenerator({}, kFoot).generate({rect(-3, -3, 3, 3, 0.0), rect(0.30, -0.5, 0.60, 0.5, 0.15)}, kBase, 0.0);
  ASSERT_EQ(pref.layers.size(), 2u);
  EXPECT_DOUBLE_EQ(pref.layers[1].margin_along, 0.01);
  EXPECT_EQ(pref.layers[1].eroded_cells, 3 * 85);
  EXPECT_FALSE(pref.layers[1].eroded(80, 80 + 43));
  EXPECT_TRUE(pref.layers[1].eroded(80, 80 + 44));
  ASSERT_TRUE(pref.found()) << pref.reason;
  EXPECT_NEAR(pref.primary->position.x(), 0.45, 1e-9);
  EXPECT_EQ(cv::countNonZero(pref.sole_layer_eroded != res.sole_layer_eroded), 0);
}

// A tread the range window cuts (0.50-0.83 m ahead, window to 0.80 m): its eroded run ends where
// the window stops the foot, and centred it would sit at 0.65, 2 cm from the near edge and 5 cm
// from the far one, as if the tread ended at the window: no candidate. 5 cm later the whole tread
// is in range and the candidate is its middle, 3.5 cm from either edge.
TEST(FootholdGenerator, ATreadTheWindowCutsIsNoCandidateUntilItIsWhole) {
  FootholdGenerator gen({}, kFoot);
  const std::vector<Polygon3> map{rect(-3, -3, 0.5, 3, 0.0), rect(0.50, -0.5, 0.83, 0.5, 0.15)};
  const auto cut = gen.generate(map, kBase, 0.0);
  EXPECT_FALSE(cut.found()) << cut.primary->position.transpose();
  EXPECT_NE(cut.reason.find("beyond g_range"), std::string::npos) << cut.reason;
  const auto whole = gen.generate(map, Pose::fromXYZYaw(0.05, 0, 0.8, 0), 0.0);
  ASSERT_TRUE(whole.found()) << whole.reason;
  EXPECT_NEAR(whole.primary->position.x(), 0.665, 0.0051);
  EXPECT_NEAR(whole.primary->position.z(), 0.15, 1e-6);
  EXPECT_GE(whole.primary->position.x() - 0.5 * kFoot.length - 0.50, 0.03);
  EXPECT_GE(0.83 - whole.primary->position.x() - 0.5 * kFoot.length, 0.03);
}

// A surface that runs on beyond the window (0.5 m ahead to 1.5 m, a landing) gives no candidate
// either, whatever the robot's position; without centring it is the nearest cell again.
TEST(FootholdGenerator, ASurfaceRunningOnBeyondTheWindowIsNoCandidate) {
  const std::vector<Polygon3> map{rect(-3, -3, 0.5, 3, 0.0), rect(0.50, -0.5, 1.50, 0.5, 0.15)};
  const auto res = FootholdGenerator({}, kFoot).generate(map, kBase, 0.0);
  EXPECT_FALSE(res.found());
  EXPECT_NE(res.reason.find("beyond g_range"), std::string::npos) << res.reason;
  EXPECT_GT(res.layers.at(1).eroded_cells, 0);  // the foot does fit there
  FootholdParams p;
  p.centre_along_heading = false;
  const auto nearest = FootholdGenerator(p, kFoot).generate(map, kBase, 0.0);
  ASSERT_TRUE(nearest.found()) << nearest.reason;
  EXPECT_NEAR(nearest.primary->position.x(), 0.64, 1e-9);  // heel 1 cm (the preferred margin) from the near edge
}

// Smallest distance from the foot rectangle (centre c, along the heading psi) to the boundary of
// a convex polygon given counter-clockwise; negative when a corner lies outside.
double footClearance(const Polygon3& poly, const Eigen::Vector3d& c, double psi) {
  double m = std::numeric_limits<double>::infinity();
  const size_t n = poly.vertices.size();
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      const double lx = sx * 0.5 * kFoot.length, ly = sy * 0.5 * kFoot.width;
      const Eigen::Vector2d q(c.x() + std::cos(psi) * lx - std::sin(psi) * ly, c.y() + std::sin(psi) * lx + std::cos(psi) * ly);
      for (size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d a = poly.vertices[i].head<2>(), b = poly.vertices[(i + 1) % n].head<2>();
        const Eigen::Vector2d e = (b - a).normalized();
        m = std::min(m, e.x() * (q.y() - a.y()) - e.y() * (q.x() - a.x()));  // left of the edge: inside
      }
    }
  }
  return m;
}

// A wedge-shaped tread (a spiral's): the back edge square to the heading, the front edge oblique,
// 0.55 m deep at one side and 0.05 m at the other. Near the robot's line the foot-sized erosion
// leaves runs one cell long, where the oblique edge meets the 3 cm across margin: the nearest of
// them is a foothold whose heel is < 1 cm from the back edge (centring has nothing to split).
// With the preferred 1 cm ahead and behind, the candidate is the nearest cell with that room.
TEST(FootholdGenerator, AWedgeTreadGivesAFootholdWithRoomAheadAndBehind) {
  Polygon3 wedge;
  wedge.vertices = {{0.5, -0.5, 0.15}, {1.05, -0.5, 0.15}, {0.55, 0.5, 0.15}, {0.5, 0.5, 0.15}};
  wedge.offset = 0.15;
  wedge.area = 0.3;
  const std::vector<Polygon3> map{rect(-3, -3, 0.5, 3, 0.0), wedge};
  const Pose base = Pose::fromXYZYaw(0.3, 0.0, 0.8, 0.0);
  FootholdParams foot_sized;
  foot_sized.margin_along_preferred = 0.0;
  const auto tight = FootholdGenerator(foot_sized, kFoot).generate(map, base, 0.0);
  ASSERT_TRUE(tight.found()) << tight.reason;
  EXPECT_LT(footClearance(wedge, tight.primary->position, 0.0), 0.006);
  const auto roomy = FootholdGenerator({}, kFoot).generate(map, base, 0.0);
  ASSERT_TRUE(roomy.found()) << roomy.reason;
  EXPECT_DOUBLE_EQ(roomy.layers.at(roomy.primary->layer).margin_along, 0.01);
  // 1 cm behind the heel; to the oblique front edge (normal at 26.6 deg to the heading) at least
  // 1 cm x cos 26.6 deg.
  EXPECT_GE(footClearance(wedge, roomy.primary->position, 0.0), 0.01 * std::cos(std::atan(0.5)) - 1e-9);
  EXPECT_GE(roomy.primary->foot_margin, 0.0095);
  EXPECT_LT(roomy.primary->position.y(), tight.primary->position.y());  // towards the wide end
}

// The paper's 0.28 m tread has 29 cell centres along the heading: a 0.26 m sole with 1 cm ahead
// and behind needs 29 around its centre, and the tread at 0.305..0.585 holds only 28 (its centres
// 0.31..0.58); so the layer keeps the foot-sized erosion and the candidate is centred on it.
TEST(FootholdGenerator, ATreadTooShortForThePreferredMarginIsCentredOn) {
  const auto res = FootholdGenerator({}, kFoot).generate({rect(-3, -3, 0.305, 3, 0.0), rect(0.305, -0.5, 0.585, 0.5, 0.13)}, kBase, 0.0);
  ASSERT_TRUE(res.found()) << res.reason;
  EXPECT_DOUBLE_EQ(res.layers.at(res.primary->layer).margin_along, 0.0);
  EXPECT_NEAR(res.primary->position.x(), 0.445, 1e-9);  // the middle of the centres 0.31..0.58
  EXPECT_GE(footClearance(rect(0.305, -0.5, 0.585, 0.5, 0.13), res.primary->position, 0.0), 0.01 - 1e-9);
}

// The candidate is the middle of the tread, not of its cell centres (up to half a cell apart):
// a tread at any sub-cell offset, in a base frame at any heading, gives the foot the same room
// ahead and behind — on the paper's 0.28 m tread exactly 1 cm each. A higher tread overlapping
// the back of the lower one ends it where the higher begins; the floor under both ends nothing.
TEST(FootholdGenerator, ACandidateIsCentredOnTheTreadNotOnItsCells) {
  const FootholdGenerator gen({}, kFoot);
  for (double psi : {0.0, 0.7}) {
    const double bx = 1.0, by = -2.0;
    const Pose base = Pose::fromXYZYaw(bx, by, 0.8, psi);
    for (double depth : {0.28, 0.30, 0.333}) {
      for (int k = 0; k < 10; ++k) {
        const double x0 = 0.3 + 0.001 * k + 0.0003;
        const Polygon3 tread = inFrame(rect(x0, -0.5, x0 + depth, 0.5, 0.13), bx, by, psi);
        const Polygon3 floor = inFrame(rect(-3, -3, 3, 3, 0.0), bx, by, psi);
        const auto res = gen.generate({floor, tread}, base, 0.0);
        ASSERT_TRUE(res.found()) << res.reason << " " << depth << " " << x0;
        EXPECT_NEAR(res.primary->position_base.x(), x0 + 0.5 * depth, 1e-9) << depth << " " << x0 << " " << psi;
        EXPECT_NEAR(footClearance(tread, res.primary->position, psi), 0.5 * (depth - kFoot.length), 1e-9);  // (the sides: 0.45 m)
        // The next tread 0.13 higher begins 4 mm before the lower one's polygon ends.
        const double x1 = x0 + depth - 0.004;
        const Polygon3 next = inFrame(rect(x1, -0.5, x1 + 0.3, 0.5, 0.26), bx, by, psi);
        const auto two = gen.generate({floor, tread, next}, base, 0.0);
        ASSERT_TRUE(two.found()) << two.reason;
        EXPECT_NEAR(two.primary->position_base.x(), 0.5 * (x0 + x1), 1e-9) << depth << " " << x0 << " " << psi;
      }
    }
  }
}

TEST(FootholdGenerator, SecondCandidateIsTheNextHigherTread) {
  FootholdParams p;
  p.g_range = 1.2;
  FootholdGenerator gen(p, kFoot);
  const auto res = gen.generate({rect(-3, -3, 3, 3, 0.0), rect(0.30, -0.5, 0.60, 0.5, 0.10), rect(0.60, -0.5, 0.90, 0.5, 0.20),
                                 rect(0.90, -0.5, 1.20, 0.5, 0.30)},
                                kBase, 0.0);
  ASSERT_TRUE(res.found()) << res.reason;
  ASSERT_TRUE(res.secondary.has_value());
  // Shared edges: the cell centred on x = 0.60 belongs to the higher tread (per-cell maximum),
  // so tread 1 holds centres 0.30..0.59 (their middle 0.445), tread 2 0.60..0.89 (0.90 is tread
  // 3, above z_foot + g_z, removed); but tread 1's surface ends where tread 2's begins, at 0.60,
  // and tread 2's where tread 3's does: the candidates are the treads' middles.
  EXPECT_NEAR(res.primary->position.x(), 0.45, 1e-9);
  EXPECT_NEAR(res.primary->position.z(), 0.10, 1e-6);
  EXPECT_NEAR(res.secondary->position.x(), 0.75, 1e-9);
  EXPECT_NEAR(res.secondary->position.z(), 0.20, 1e-6);
  EXPECT_EQ(res.layers.size(), 3u);  // 0.30 > z_foot + g_z is removed
}

TEST(FootholdGenerator, ThetaRelIsTheBearingRelativeToTheHeading) {
  FootholdGenerator gen({}, kFoot);
  for (double psi : {0.0, 1.0, 3.0, -2.5}) {
    const double bx = 2.0, by = -1.0;
    // In the base frame: tread x in [0.3, 0.6], y in [0.1, 0.5] -> eroded y from 0.18: p* at
    // (0.43, 0.18), centred to (0.45, 0.18).
    const Polygon3 t = inFrame(rect(0.3, 0.1, 0.6, 0.5, 0.15), bx, by, psi);
    const Polygon3 floor = inFrame(rect(-2, -2, 2, 2, 0.0), bx, by, psi);
    const auto res = gen.generate({floor, t}, Pose::fromXYZYaw(bx, by, 0.8, psi), 0.0);
    ASSERT_TRUE(res.found()) << res.reason;
    EXPECT_NEAR(res.primary->position_base.x(), 0.45, 1e-6);
    EXPECT_NEAR(res.primary->position_base.y(), 0.18, 1e-6);
    EXPECT_NEAR(res.theta_rel, std::atan2(0.18, 0.45), 1e-6) << psi;
    EXPECT_NEAR(res.primary->yaw, psi, 1e-9);
  }
}

TEST(FootholdGenerator, LayeringOneTreadOneLayer) {
  FootholdGenerator gap({}, kFoot);
  // Two polygons of one tread 4 mm apart share a layer; 2 cm apart they do not.
  auto near = gap.generate({rect(0.3, -0.5, 0.45, 0.5, 0.150), rect(0.45, -0.5, 0.6, 0.5, 0.154)}, kBase, 0.0);
  EXPECT_EQ(near.layers.size(), 1u);
  ASSERT_TRUE(near.found());
  EXPECT_NEAR(near.primary->position.x(), 0.45, 1e-9);
  auto apart = gap.generate({rect(0.3, -0.5, 0.45, 0.5, 0.15), rect(0.45, -0.5, 0.6, 0.5, 0.17)}, kBase, 0.0);
  EXPECT_EQ(apart.layers.size(), 2u);
  EXPECT_FALSE(apart.found());  // each half is only 0.15 m deep
  // The paper's floor(z_base / h_layer) binning splits a tread whose height sits on a boundary
  // (z_base = 0.10 - 0.8 = -0.70 = -14 h_layer): gap layering does not.
  FootholdParams fp;
  fp.layering = "floor";
  FootholdGenerator floor(fp, kFoot);
  auto split = floor.generate({rect(0.3, -0.5, 0.45, 0.5, 0.0999), rect(0.45, -0.5, 0.6, 0.5, 0.1001)}, kBase, 0.0);
  EXPECT_EQ(split.layers.size(), 2u);
  auto whole = gap.generate({rect(0.3, -0.5, 0.45, 0.5, 0.0999), rect(0.45, -0.5, 0.6, 0.5, 0.1001)}, kBase, 0.0);
  EXPECT_EQ(whole.layers.size(), 1u);
}

TEST(FootholdGenerator, FootAtEveryCandidateIsFullyOnTheTread) {
  // Treads of several depths and orientations relative to the robot: wherever a candidate is
  // chosen, the foot rectangle (along the heading) lies inside the true tread.
  FootholdGenerator gen({}, kFoot);
  int found = 0;
  for (double depth : {0.27, 0.28, 0.30, 0.35}) {
    for (double rot : {0.0, 0.05, -0.08}) {
      for (double shift : {0.0, 0.003, 0.0071}) {
        const double x0 = 0.3 + shift;
        const Polygon3 t = inFrame(rect(x0, -0.4, x0 + depth, 0.4, 0.13), 0.0, 0.0, rot);
        const auto res = gen.generate({rect(-2, -2, 2, 2, 0.0), t}, kBase, 0.0);
        if (!res.found()) continue;
        ++found;
        std::vector<Eigen::Vector2d> ring;
        for (const auto& v : t.vertices) ring.emplace_back(v.x(), v.y());
        const auto& c = *res.primary;
        for (double sx : {-1.0, 1.0}) {
          for (double sy : {-1.0, 1.0}) {
            const Eigen::Vector2d corner(c.position.x() + sx * 0.13, c.position.y() + sy * 0.048);
            EXPECT_TRUE(pointInPolygon(ring, corner)) << depth << " " << rot << " " << shift;
          }
        }
        EXPECT_GE(c.foot_margin, -0.005);
      }
    }
  }
  EXPECT_GE(found, 18);  // 0.28 m and deeper aligned treads always give a foothold
}

TEST(FootholdGenerator, NoSafeFootholdSaysWhy) {
  FootholdGenerator gen({}, kFoot);
  auto empty = gen.generate({}, kBase, 0.0);
  EXPECT_FALSE(empty.found());
  EXPECT_NE(empty.reason.find("no map polygon"), std::string::npos);
  auto flat = gen.generate({rect(-2, -2, 2, 2, 0.0)}, kBase, 0.0);
  EXPECT_FALSE(flat.found());
  EXPECT_NE(flat.reason.find("no surface higher"), std::string::npos);
  EXPECT_GT(cellsAt(flat.sole_layer_eroded), 0);
  auto narrow = gen.generate({rect(-2, -2, 2, 2, 0.0), rect(0.3, -0.5, 0.5, 0.5, 0.15)}, kBase, 0.0);  // 0.20 m < foot
  EXPECT_FALSE(narrow.found());
  EXPECT_NE(narrow.reason.find("fits the foot"), std::string::npos);
  auto high = gen.generate({rect(0.3, -0.5, 0.7, 0.5, 0.5)}, kBase, 0.0);
  EXPECT_FALSE(high.found());
  EXPECT_NE(high.reason.find("higher than z_foot + g_z"), std::string::npos);
  Pose bad = kBase;
  bad.translation.x() = std::numeric_limits<double>::quiet_NaN();
  auto nan = gen.generate({rect(0.3, -0.5, 0.7, 0.5, 0.1)}, bad, 0.0);
  EXPECT_FALSE(nan.found());
  EXPECT_NE(nan.reason.find("invalid input"), std::string::npos);
  EXPECT_FALSE(gen.generate({rect(0.3, -0.5, 0.7, 0.5, 0.1)}, kBase, std::numeric_limits<double>::quiet_NaN()).found());
  // Degenerate polygons are skipped and counted.
  Polygon3 line = rect(0.3, 0.0, 0.7, 0.0, 0.1);
  auto deg = gen.generate({line, rect(0.3, -0.5, 0.7, 0.5, 0.1)}, kBase, 0.0);
  EXPECT_EQ(deg.polygons_rejected, 1);
  EXPECT_TRUE(deg.found());
}

TEST(FootholdGenerator, FootHeightFromSolePoses) {
  FootholdGenerator gen({}, kFoot);
  // Left sole flat at 0.05; right sole pitched toe-down by 0.1 rad at 0.06: its toe is lowest,
  // z = 0.06 - 0.15 sin 0.1.
  const Pose left = Pose::fromXYZYaw(0, 0.1, 0.05, 0);
  const Pose right = Pose::fromXYZRPY(0, -0.1, 0.06, 0, 0.1, 0);
  const auto res = gen.generate({rect(0.3, -0.5, 0.7, 0.5, 0.2)}, kBase, left, right);
  EXPECT_NEAR(res.z_foot, 0.06 - 0.15 * std::sin(0.1), 1e-9);
  EXPECT_TRUE(res.found());
}

TEST(FootholdGenerator, SquareErosionIsTheReference) {
  FootholdParams p;
  p.erosion = "square";
  FootholdGenerator gen(p, kFoot);
  const auto res = gen.generate({rect(-3, -3, 3, 3, 0.0), rect(0.30, -0.5, 0.60, 0.5, 0.15)}, kBase, 0.0);
  ASSERT_EQ(res.layers.size(), 2u);
  EXPECT_EQ(res.layers[1].eroded_cells, 5 * (101 - 26));
}
