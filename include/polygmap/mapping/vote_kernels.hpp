#pragma once
// Raster kernels of the voted outline (merge_shape "vote"): the per-cell visibility vote with a
// depth view, one raster row at a time, and the "near the frame polygon" mask. Used by PolygonMap
// (src/mapping/polygon_map_vote.cpp states the rule); public so that their tests can hold them
// to the rule written plainly and to OpenCV.
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "polygmap/core/camera.hpp"

namespace polygmap::mapping {

/// The depth view as the vote reads it: the image (metres, row-major, `stride` floats per row,
/// intrinsics.width x intrinsics.height), the pinhole intrinsics of its optical frame, the valid
/// range and the vote's margins.
struct ViewCamera {
  const float* depth = nullptr;
  int stride = 0;
  CameraIntrinsics intrinsics;
  float min_range = 0.0f, max_range = 0.0f;
  float depth_margin = 0.0f;      ///< MapParams::vote_depth_margin, m
  float occlusion_margin = 0.0f;  ///< MapParams::vote_occlusion_margin, m
  /// The depth's axial noise sigma(z) = noise_sigma_a + noise_sigma_b z^2 (m; DepthView's model):
  /// at a plane depth z both margins are at least noise_sigmas sigma(z) (0: the fixed margins).
  float noise_sigma_a = 0.0f, noise_sigma_b = 0.0f, noise_sigmas = 0.0f;
  int border_px = 0;              ///< MapParams::vote_border_px
  int memory = 60000;             ///< counts are halved when `seen` reaches this (MapParams::vote_memory)
};

/// Votes rows of cells whose plane points, in the camera's optical frame, are p + i a + q for
/// cell i = 0 .. n-1 (p, a: the raster's origin and column step; q: the row's offset). Per cell:
/// the nearest pixel of its plane point, the measured depth there against the plane's, and its
/// masks (in the frame polygon / near it, 0 or 255) decide its vote: `seen` + 1 when it gets one,
/// `inside` + 1 when that vote is "inside". Keeps its scratch between rows (one per thread).
class ViewRowVoter {
 public:
  /// A voter reading `camera` (copied; its depth image must outlive the voter).
  explicit ViewRowVoter(const ViewCamera& camera) : c_(camera) {}

  /// Votes one row; returns the largest `seen` count among the cells that got a vote.
  uint16_t vote(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& q, int n,
                const uint8_t* in_poly, const uint8_t* near, uint16_t* inside, uint16_t* seen);

  /// Votes a block of `rows` rows of n cells, row j's offset q = j b, its masks mask_stride and
  /// its counts count_stride cells after row j - 1's: the same votes as vote() row by row. The
  /// whole block is projected first, each pixel's depth prefetched, then voted: the image is a
  /// megabyte read at scattered pixels, and the loads waiting on memory, row after row, were
  /// much of the vote's cost.
  uint16_t voteBlock(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, int n, int rows,
                     const uint8_t* in_poly, const uint8_t* near, size_t mask_stride, uint16_t* inside, uint16_t* seen,
                     size_t count_stride);

  /// Cells [i0, i1) of a row of n that can project into the image within range: a superset of
  /// those that do (one cell wider on either side than the linear bounds), empty (i0 == i1) when
  /// none can.
  static void viewSpan(const ViewCamera& c, const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& q, int n, int& i0, int& i1);

 private:
  ViewCamera c_;
  // Per row its span [i0, i1); per cell of the block its pixel index (0 when out of view), flags
  // (1: in view, 2: at the image border), the plane's depth and the measured one (m).
  std::vector<std::pair<int, int>> spans_;
  std::vector<int> pix_;
  std::vector<int32_t> flags_;
  std::vector<float> plane_z_, measured_;
};

/// The XY box of the world plane n . x = d that camera c, its optical frame at (R_wc, t_wc) in the
/// world, sees at depths within [min_range, max_range]: the plane cut with that truncated frustum
/// (through the outer edges of the border pixels), whose vertices lie on the frustum's 12 edges.
/// A cell outside it gets no vote from the view. False when the plane misses the frustum.
bool viewFootprint(const ViewCamera& c, const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& t_wc, const Eigen::Vector3d& n,
                   double d, Eigen::Vector2d& lo, Eigen::Vector2d& hi);

/// The consensus of n cells' counts: keep 255 where inside >= threshold x seen and inside > 0,
/// else 0 (threshold to 1/1024).
void consensusMask(size_t n, const uint16_t* inside, const uint16_t* seen, double threshold, uint8_t* keep);

/// The vote without a depth view, over n cells: `inside` + 1 where in the frame polygon, `seen`
/// + 1 where near it (masks 0 / 255, in implies near), both halved where a vote makes `seen`
/// reach `memory`. Returns the largest `seen` of a voted cell.
uint16_t voteWithoutView(int n, int memory, const uint8_t* in_poly, const uint8_t* near, uint16_t* inside,
                         uint16_t* seen);

/// Runs of cells [begin, end) per row of a raster `width` cells wide: row j's runs are
/// runs[first[j]] .. runs[first[j + 1] - 1], disjoint and in order (a polygon's scanline spans).
struct RowRuns {
  int width = 0;
  std::vector<int> first{0};
  std::vector<std::pair<int, int>> runs;

  /// Adds [begin, end) to the current row, clipped to the raster (nothing when that is empty).
  void add(int begin, int end);
  /// Closes the current row (the next add goes to the next row).
  void endRow() { first.push_back(static_cast<int>(runs.size())); }
  int rows() const { return static_cast<int>(first.size()) - 1; }
};

/// The runs painted: 255 on their cells, 0 elsewhere; `mask` is (re)allocated to rows x width.
void paintRuns(const RowRuns& r, cv::Mat1b& mask);

/// The cells within Chebyshev distance k of a run's cell painted 255 (0 elsewhere): what
/// cv::dilate of paintRuns' mask with a (2k + 1)^2 rectangle gives (outside the raster counting
/// as 0), from the runs themselves (a row's runs widened by k, counted per column over the
/// 2k + 1 rows around it), without OpenCV's per-call set-up, which was most of its cost on a
/// tread's raster.
void paintNearRuns(const RowRuns& r, int k, cv::Mat1b& mask);

}  // namespace polygmap::mapping
