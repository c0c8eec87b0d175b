// Outline refinement never folds an outline: the corner refinement (refinePolygon) and the edge
// growth (EdgeGrowth) undo, vertex by vertex, a move that would make the outline cross itself.
// Cases: the real tunnel frame's regions (whose corner refinement folds one of them), and
// synthetic worst cases (two edges across a narrow gap; a corner and a notch at the image border).
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "polygmap/core/simple_polygon.hpp"
#include "polygmap/perception/contour_extractor.hpp"
#include "polygmap/perception/edge_growth.hpp"
#include "polygmap/perception/normal_map.hpp"
#include "polygmap/perception/plane_extractor.hpp"

namespace polygmap::perception {
namespace {

bool simple(const std::vector<cv::Point2f>& p) {
  return isSimplePolygon(p.size(), [&](size_t k) { return Eigen::Vector2d(p[k].x, p[k].y); });
}
bool simple(const std::vector<cv::Point>& p) {
  return isSimplePolygon(p.size(), [&](size_t k) { return Eigen::Vector2d(p[k].x, p[k].y); });
}
int differing(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  int n = 0;
  for (size_t k = 0; k < a.size(); ++k) n += a[k] != b[k];
  return n;
}

TEST(SimplePolygon, CrossingsTouchesAndFoldsAreFound) {
  using V = std::vector<Eigen::Vector2d>;
  EXPECT_TRUE(isSimplePolygon(V{{0, 0}, {10, 0}, {10, 10}, {0, 10}}));
  EXPECT_TRUE(isSimplePolygon(V{{0, 0}, {10, 0}, {10, 0}, {10, 10}, {0, 10}, {0, 0}}));  // repeats ignored
  EXPECT_FALSE(isSimplePolygon(V{{0, 0}, {10, 10}, {10, 0}, {0, 10}}));                  // bow tie
  EXPECT_FALSE(isSimplePolygon(V{{0, 0}, {10, 0}, {5, 0}, {5, 10}}));                    // a spike back along an edge
  EXPECT_FALSE(isSimplePolygon(V{{0, 0}, {10, 0}, {10, 10}, {5, 0}, {0, 10}}));          // a vertex on an edge
  EXPECT_FALSE(isSimplePolygon(V{{0, 0}, {10, 0}}));
}

TEST(SimplePolygon, OnlyTheFoldingMovesAreUndone) {
  using V = std::vector<Eigen::Vector2d>;
  const auto id = [](const Eigen::Vector2d& p) { return p; };
  const V square{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  // Vertex 2 pulled across the opposite edge (the outline crosses itself), vertex 0 moved a
  // little outward (harmless): only vertex 2 goes back.
  V moved{{-1, -1}, {10, 0}, {5, -3}, {0, 10}};
  EXPECT_FALSE(isSimplePolygon(moved));
  EXPECT_EQ(undoFoldingMoves(square, moved, id), 1);
  EXPECT_EQ(moved, (V{{-1, -1}, {10, 0}, {10, 10}, {0, 10}}));
  EXPECT_TRUE(isSimplePolygon(moved));
  // Nothing folds: nothing is undone.
  V fine{{-1, -1}, {11, -1}, {11, 11}, {-1, 11}};
  EXPECT_EQ(undoFoldingMoves(square, fine, id), 0);
  EXPECT_EQ(fine[2], Eigen::Vector2d(11, 11));
  // A start that folds already cannot be repaired by undoing moves.
  const V bowtie{{0, 0}, {10, 10}, {10, 0}, {0, 10}};
  V same = bowtie;
  EXPECT_EQ(undoFoldingMoves(bowtie, same, id), -1);
}

// The regions of the real tunnel frame (tests/data/real/cape_tunnel) at the default parameters,
// their contours and Douglas-Peucker polygons as the contour stage makes them.
std::vector<ImageRegion> tunnelRegions() {
  const cv::Mat raw = cv::imread(std::string(POLYGMAP_SOURCE_DIR) + "/tests/data/real/cape_tunnel/depth_0.png",
                                 cv::IMREAD_UNCHANGED);
  EXPECT_FALSE(raw.empty());
  CameraIntrinsics K;
  K.fx = 575.927, K.fy = 576.408, K.cx = 315.150, K.cy = 230.586;
  const PerceptionParams p;
  PlaneExtractor ex(p, K);
  (void)ex.extract(DepthImage::fromRaw16(raw, 0.001), Pose());
  cv::Mat3b colour;
  cv::Mat1b nvalid;
  NormalMap::computeColour(ex.filteredDepth(), ex.processingValid(), ex.processingIntrinsics(), colour, nvalid);
  ContourExtractor contours(p.contours);
  std::vector<ImageRegion> regions;
  contours.extract(colour, nvalid, regions);
  return regions;
}

TEST(OutlineFolds, TheRealTunnelFramesCornerRefinementFoldsAndIsUndone) {
  const std::vector<ImageRegion> regions = tunnelRegions();
  ASSERT_GE(regions.size(), 2u);
  int folded_raw = 0, undone_total = 0;
  for (const ImageRegion& r : regions) {
    ASSERT_TRUE(simple(r.polygon));
    const double eps = std::max(2.0, 2.0 * ContourParams{}.approx_epsilon * cv::arcLength(r.contour, true));
    std::vector<cv::Point2f> raw, guarded;
    refineCorners(r.contour, r.polygon, eps, raw);
    const int undone = refinePolygon(r.contour, r.polygon, eps, guarded);
    folded_raw += !simple(raw);
    undone_total += undone;
    EXPECT_TRUE(simple(guarded));
    // The guarded polygon is the raw refinement except at the vertices put back, which are the
    // Douglas-Peucker ones.
    EXPECT_EQ(differing(raw, guarded), undone);
    for (size_t k = 0; k < guarded.size(); ++k) {
      if (guarded[k] != raw[k]) {
        EXPECT_EQ(guarded[k], cv::Point2f(r.polygon[k]));
      }
    }
    // And the region as the contour stage gave it is that polygon.
    EXPECT_EQ(r.moves_undone, undone);
    EXPECT_EQ(differing(guarded, r.refined), 0);
  }
  std::printf("tunnel frame: %zu regions, %d refined outlines folded before the check, %d vertices put back\n",
              regions.size(), folded_raw, undone_total);
  EXPECT_GE(folded_raw, 1);  // the real frame has the defect
  EXPECT_GE(undone_total, 1);
}


// A plane z = 2 m facing the camera, 200 x 160 px.
struct FlatScene {
  CameraIntrinsics K;
  cv::Mat1f depth;
  FlatScene() {
    K.width = 200, K.height = 160, K.fx = K.fy = 200, K.cx = 99.5, K.cy = 79.5;
    depth = cv::Mat1f(K.height, K.width, 2.0f);
  }
};

TEST(OutlineFolds, EdgesGrownAcrossANarrowGapAreUndone) {
  // A U whose arms face each other across a 4 px gap, on a plane that continues everywhere:
  // every edge grows by edge_growth_px (8), so the arms' facing edges would cross inside the gap.
  // Their vertices go back; the outer edges keep their growth.
  const FlatScene s;
  PerceptionParams p;
  EdgeGrowth growth(p, s.K);
  const std::vector<cv::Point2f> u{{40, 40}, {160, 40}, {160, 120}, {102, 120}, {102, 60}, {98, 60}, {98, 120}, {40, 120}};
  std::vector<cv::Point2f> poly = u;
  const int undone = growth.grow(poly, Eigen::Vector3d(0, 0, -1), -2.0, s.depth);
  EXPECT_TRUE(simple(poly));
  EXPECT_GE(undone, 2);
  // The gap's four vertices stay where they were.
  for (int k : {3, 4, 5, 6}) EXPECT_EQ(poly[k], u[k]) << k;
  // The outer corners moved out by 8 px in x and y.
  EXPECT_NEAR(poly[0].x, 32.0f, 0.01f);
  EXPECT_NEAR(poly[0].y, 32.0f, 0.01f);
  EXPECT_NEAR(poly[1].x, 168.0f, 0.01f);
  EXPECT_NEAR(poly[1].y, 32.0f, 0.01f);
}

TEST(OutlineFolds, AtTheImageBorderOnlyAFoldingMoveIsUndone) {
  // A corner 4 px from the right image border: its grown edges meet beyond the border, which
  // folds nothing (the surface goes on there): kept. A notch opening at the border, its two
  // sides 6 px apart at the mouth: grown towards each other they cross, and their vertices go
  // back; the other edges keep their growth.
  const FlatScene s;
  PerceptionParams p;
  EdgeGrowth growth(p, s.K);
  std::vector<cv::Point2f> tri{{60, 40}, {196, 79}, {60, 120}};
  EXPECT_EQ(growth.grow(tri, Eigen::Vector3d(0, 0, -1), -2.0, s.depth), 0);
  EXPECT_GT(tri[1].x, s.K.width - 0.5f);  // beyond the border
  EXPECT_TRUE(simple(tri));
  const std::vector<cv::Point2f> notch{{60, 40}, {196, 40}, {196, 76}, {150, 79}, {196, 82}, {196, 120}, {60, 120}};
  std::vector<cv::Point2f> poly = notch;
  const int undone = growth.grow(poly, Eigen::Vector3d(0, 0, -1), -2.0, s.depth);
  EXPECT_GE(undone, 1);
  EXPECT_TRUE(simple(poly));
  EXPECT_NEAR(poly[0].x, 52.0f, 0.01f);  // the far corners grew by 8 px
  EXPECT_NEAR(poly[0].y, 32.0f, 0.01f);
  EXPECT_NEAR(poly[6].y, 128.0f, 0.01f);
}

}  // namespace
}  // namespace polygmap::perception
