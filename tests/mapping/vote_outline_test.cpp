#include "polygmap/mapping/vote_outline.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

using namespace polygmap;
using namespace polygmap::mapping;

namespace {

constexpr double kRes = 0.01;

Ring2 rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

// A raster of w x h cells from (x0, y0) (cells), every cell seen 10 times and inside
// 10 f(i, j) times.
template <typename F>
VoteRaster raster(int x0, int y0, int w, int h, F f) {
  VoteRaster r;
  r.x0 = x0, r.y0 = y0, r.width = w, r.height = h;
  r.inside.assign(static_cast<size_t>(w) * h, 0);
  r.seen.assign(r.inside.size(), 10);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) r.inside[static_cast<size_t>(j) * w + i] = static_cast<uint16_t>(std::lround(10 * f(i, j)));
  return r;
}

void expectRing(const Ring2& got, const Ring2& want, double tol) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t k = 0; k < want.size(); ++k) {
    EXPECT_NEAR(got[k].x(), want[k].x(), tol) << "vertex " << k;
    EXPECT_NEAR(got[k].y(), want[k].y(), tol) << "vertex " << k;
  }
}

}  // namespace

// Cells 0..19 of rows 2..17 inside in every vote, cell 20 in 8 of 10, the rest never: the
// consensus (threshold 0.5) keeps cells 0..20, traced to x in [0, 0.21]. The fraction falls from
// 0.8 at x = 0.205 to 0 at 0.215, crossing 0.5 at 0.205 + 0.3 / 0.8 cm; the other edges lie
// between a cell inside in every vote and one never inside, where the crossing is the cell
// edge: they stay.
TEST(SubCellOutline, MovesAnEdgeToWhereTheFractionCrossesTheThreshold) {
  const VoteRaster r = raster(0, 0, 30, 20, [](int i, int j) { return j < 2 || j > 17 ? 0.0 : i < 20 ? 1.0 : i == 20 ? 0.8 : 0.0; });
  const Ring2 traced = rect(0.0, 0.02, 0.21, 0.18);
  expectRing(subCellOutline(traced, r, kRes, 0.5, 16), rect(0.0, 0.02, 0.205 + 0.003 / 0.8, 0.18), 1e-9);
  // The threshold decides: at 0.75 the crossing is 0.05 / 0.8 cm past the centre at 0.205, and
  // between a cell always in and one never in a quarter of a cell from the one in (the cells'
  // quantile the threshold asks for, as the consensus does).
  expectRing(subCellOutline(traced, r, kRes, 0.75, 16), rect(0.0025, 0.0225, 0.205 + 0.0005 / 0.8, 0.1775), 1e-9);
}

// The same with the raster's origin elsewhere and a fraction profile over three cells (frames
// whose edge jittered by more than a cell): the median edge, where the profile crosses 0.5.
TEST(SubCellOutline, FollowsAGradualProfileAcrossSeveralCells) {
  const int x0 = -40, y0 = 25;
  const VoteRaster r = raster(x0, y0, 30, 20, [](int i, int j) {
    if (j < 2 || j > 17) return 0.0;
    const double f[] = {1.0, 0.9, 0.6, 0.3, 0.1, 0.0};
    return i < 15 ? 1.0 : i - 15 < 6 ? f[i - 15] : 0.0;
  });
  // Kept: cells to 17 (0.6); traced to its outer edge at (x0 + 18) cm. Crossing 0.5 between the
  // centres of cells 17 (0.6) and 18 (0.3): a third of a cell past cell 17's centre.
  const double xe = (x0 + 18) * kRes, ys = (y0 + 2) * kRes, yn = (y0 + 18) * kRes, xw = x0 * kRes;
  const Ring2 out = subCellOutline(rect(xw, ys, xe, yn), r, kRes, 0.5, 16);
  expectRing(out, rect(xw, ys, (x0 + 17.5 + 1.0 / 3.0) * kRes, yn), 1e-9);
}

// An edge with no crossing within a cell of it (the fraction stays above the threshold) stays;
// so does an edge shorter than two cells, whatever its cells say.
TEST(SubCellOutline, LeavesEdgesItCannotPlace) {
  const VoteRaster full = raster(0, 0, 40, 40, [](int, int) { return 1.0; });
  const Ring2 inner = rect(0.1, 0.1, 0.3, 0.3);
  expectRing(subCellOutline(inner, full, kRes, 0.5, 16), inner, 1e-12);
  // Cells x < 0.21, y < 0.15 always in, row 15 (y centre 0.155) in 8 of 10: the 1.5 cm top edge
  // of the strip x in [0.195, 0.21] would move to 0.155 + 0.3 / 0.8 cm, but is too short to tell.
  const VoteRaster r = raster(0, 0, 30, 20, [](int i, int j) { return i > 20 || j > 15 ? 0.0 : j == 15 ? 0.8 : 1.0; });
  const Ring2 strip = rect(0.195, 0.05, 0.21, 0.16);
  const Ring2 out = subCellOutline(strip, r, kRes, 0.5, 16);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_NEAR(out[2].y(), 0.16, 1e-12);
  EXPECT_NEAR(out[3].y(), 0.16, 1e-12);
  EXPECT_NEAR(out[1].x(), 0.21, 1e-12);  // the right edge lies between a cell in and one out: stays
  // A wide one there is moved: the same cells, the strip from x = 0.
  const Ring2 wide = subCellOutline(rect(0.0, 0.05, 0.21, 0.16), r, kRes, 0.5, 16);
  EXPECT_NEAR(wide[2].y(), 0.155 + 0.003 / 0.8, 1e-9);
  // A ring or raster it cannot use comes back as it was.
  expectRing(subCellOutline(inner, VoteRaster{}, kRes, 0.5, 16), inner, 0.0);
  expectRing(subCellOutline({{0, 0}, {1, 0}}, full, kRes, 0.5, 16), {{0, 0}, {1, 0}}, 0.0);
}

// An oblique edge (its normal 30 deg from the raster's x): frames whose edge line jitters by
// +-6 mm vote each cell centre inside in the fraction of them passing beyond it. A traced outline
// whose oblique edge lies 6 mm outside the line (simplified, the vote's outlines lie up to ~a
// cell off) is moved onto it within 2 mm, still one straight edge.
TEST(SubCellOutline, PlacesAnObliqueEdge) {
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  const double d0 = 0.2537;  // the line c x + s y = d0 bounds the region x, y >= 0, y <= 0.3
  auto fraction = [&](double x, double y) {
    if (y > 0.3) return 0.0;
    const double dist = d0 - (c * x + s * y);  // > 0 inside
    return std::clamp(0.5 + dist / 0.012, 0.0, 1.0);  // uniform jitter +-6 mm
  };
  const VoteRaster r = raster(0, 0, 40, 40, [&](int i, int j) { return fraction((i + 0.5) * kRes, (j + 0.5) * kRes); });
  const Eigen::Vector2d n(c, s);
  const double d = d0 + 0.006;
  const Ring2 traced = {{0.0, 0.0}, {d / c, 0.0}, {(d - 0.3 * s) / c, 0.3}, {0.0, 0.3}};
  const Ring2 out = subCellOutline(traced, r, kRes, 0.5, 16);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_NEAR(n.dot(out[1]), n.dot(out[2]), 1e-9);  // one line at 30 deg
  EXPECT_NEAR(n.dot(out[1]), d0, 0.002);
  EXPECT_NEAR(out[2].y(), 0.3, 1e-9);  // the top edge, between cells in and out, stays
}
