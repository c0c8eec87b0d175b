#pragma once
// The per-cell visibility vote of the voted outline (merge_shape "vote") with a depth view, one
// raster row at a time. Used by PolygonMap (src/mapping/polygon_map_vote.cpp states the rule);
// public so that its tests can hold it to the rule written plainly.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace polygmap::mapping {

/// The depth view as the vote reads it: the image (metres, row-major, `stride` floats per row),
/// the pinhole intrinsics of its optical frame, the valid range and the vote's margins.
struct ViewCamera {
  const float* depth = nullptr;
  int stride = 0, width = 0, height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  float min_range = 0.0f, max_range = 0.0f;
  float depth_margin = 0.0f;      ///< MapParams::vote_depth_margin, m
  float occlusion_margin = 0.0f;  ///< MapParams::vote_occlusion_margin, m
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
  explicit ViewRowVoter(const ViewCamera& camera) : c_(camera) {}

  /// Votes one row; returns the largest `seen` count among the cells that got a vote.
  uint16_t vote(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& q, int n,
                const uint8_t* in_poly, const uint8_t* near, uint16_t* inside, uint16_t* seen);

  /// Cells [i0, i1) of a row of n that can project into the image within range: a superset of
  /// those that do (one cell wider on either side than the linear bounds), empty (i0 == i1) when
  /// none can.
  static void viewSpan(const ViewCamera& c, const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& q, int n, int& i0, int& i1);

 private:
  ViewCamera c_;
  // Per cell of the span: pixel index (0 when out of view), flags (1: in view, 2: at the image
  // border), the plane's depth and the measured one (m).
  std::vector<int> pix_;
  std::vector<uint8_t> flags_;
  std::vector<float> plane_z_, measured_;
};

}  // namespace polygmap::mapping
