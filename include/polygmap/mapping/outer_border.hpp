#pragma once
// The outer border of one 8-connected region of a binary raster, traced from one of its cells
// along the border alone (Suzuki & Abe's border following, the algorithm under OpenCV's
// findContours): O(the border's length) where findContours scans the whole raster. The voted
// outline (polygon_map_vote.cpp) keeps its consensus mask between frames and re-traces its
// region from where it was, so that a frame's outline costs what the frame touched, not the
// size of the surface (a floor metres across).
#include <cstdint>
#include <vector>

#include <opencv2/core/types.hpp>

namespace polygmap::mapping {

/// A binary raster: `width` x `height` cells, row-major, `stride` bytes per row, nonzero = set.
/// Cells outside it count as unset.
struct MaskView {
  const uint8_t* data = nullptr;
  int width = 0, height = 0;
  size_t stride = 0;
  bool at(int x, int y) const {
    return x >= 0 && y >= 0 && x < width && y < height && data[static_cast<size_t>(y) * stride + x] != 0;
  }
};

/// The border between the set cell `start` and the unset region containing its west neighbour
/// (start.x - 1, start.y), which must be unset (or outside the raster): the cell centres in the
/// order and from the point cv::findContours (CHAIN_APPROX_NONE) lists them when it starts at
/// `start`. When that unset region is the one outside the raster's set cells, this is the outer
/// border of start's region (`signedChainArea` < 0 in image coordinates, x right and y down, or
/// a line); when it is a hole of the region, the hole's border (> 0). Empty when `start` is not a
/// set cell with an unset west neighbour.
std::vector<cv::Point> traceBorder(const MaskView& mask, cv::Point start);

/// The shoelace area of the closed chain in image coordinates (x right, y down): negative for
/// findContours' outer borders, cells^2.
double signedChainArea(const std::vector<cv::Point>& chain);

/// `chain` (a traced border) reduced to the points where its direction changes, as
/// CHAIN_APPROX_SIMPLE lists them, starting at its first point in raster order (smallest y, then
/// x; where findContours starts an outer border, which must then also be where it was traced
/// from: at a cell the border passes twice the two passes leave it in different directions).
std::vector<cv::Point> simpleChain(const std::vector<cv::Point>& chain);

/// The outer border of the region of `mask` that contains the set cell `seed`, found by walking
/// west along seed's row past the region's holes to where the unset cells are outside it, in
/// findContours' form (simpleChain). Empty when `seed` is unset. `cells`, when given, counts the
/// cells looked at.
std::vector<cv::Point> outerBorderFrom(const MaskView& mask, cv::Point seed, long* cells = nullptr);

}  // namespace polygmap::mapping
