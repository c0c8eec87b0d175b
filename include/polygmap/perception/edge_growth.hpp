#pragma once
/// @file Growing a region's polygon to its surface's edge (PerceptionParams::edge_growth_px): the
/// contour of a region lies 2-3 processing pixels inside its surface's edge, because the normals
/// beside an edge are blurred across it (the diffusion, the normal's difference stencil) and
/// Canny marks them; each polygon edge is moved outward over the full-resolution pixels beyond
/// it whose measured depth still lies on the fitted plane.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "polygmap/core/camera.hpp"
#include "polygmap/perception/perception_params.hpp"

namespace polygmap::perception {

/// Moves each edge of an image polygon outward to where its surface ends (input-resolution
/// pixels of the camera `K`; the plane n . p = d in the camera optical frame, m).
///
/// Per edge, samples along its middle 70 % (at most 24, one per 4 px) each take the run of pixels
/// straight out from the edge (its outward normal) whose measured depth lies within
/// `edge_growth_tolerance` of the plane, stepping over at most `edge_growth_max_gap` pixels
/// without depth in a row, at most `edge_growth_px` pixels. The runs r_i at positions f_i along
/// the edge (0 = start vertex, 1 = end) are fitted as a straight line by Theil-Sen (the median of
/// the pairwise slopes, then the median intercept; robust to ~29 % outlying runs), each end's shift
/// clamped to [0, edge_growth_px], and each vertex becomes the intersection of its two moved edges
/// (the mean of their moved ends where they are nearly parallel), at most 2 edge_growth_px away.
/// A move that folds the outline is undone for that vertex: while the grown polygon crosses
/// itself, the farthest-moved vertex of the crossing edges goes back (undoFoldingMoves). So a
/// simple polygon stays simple.
///
/// Keeps its scratch between calls (no allocation once warm). Not thread-safe: one per thread.
class EdgeGrowth {
 public:
  EdgeGrowth(const PerceptionParams& params, const CameraIntrinsics& K);

  /// Grows `poly` (vertices in input-resolution pixels, either orientation) over `depth` (the
  /// frame, m, the size of K). Returns the number of vertex moves undone because they folded the
  /// outline.
  int grow(std::vector<cv::Point2f>& poly, const Eigen::Vector3d& normal, double d, const cv::Mat1f& depth);

 private:
  struct Edge {
    float shift0 = 0.0f, shift1 = 0.0f;  // px, outward, at the edge's start and end vertex
    cv::Point2f normal;                  // unit, outward
  };
  int max_px_, max_gap_;
  float tolerance_, min_range_, max_range_;
  int width_, height_;
  std::vector<float> ray_x_, ray_y_;  // (u - cx) / fx, (v - cy) / fy
  std::vector<Edge> edges_;           // per polygon edge
  std::vector<float> runs_;           // per sample along an edge
  std::vector<float> fit_;            // the runs' pairwise slopes, then intercepts
  std::vector<cv::Point2f> before_;   // the polygon before the move
};

}  // namespace polygmap::perception
