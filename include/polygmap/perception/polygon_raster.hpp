#pragma once
/// @file Allocation-free stand-ins for the two OpenCV calls the perception frame makes once per
/// region: cv::approxPolyDP on a closed integer contour and cv::fillPoly of one integer polygon.
/// Both reproduce OpenCV 4.6 bit for bit (tests/perception/polygon_raster_test.cpp compares them
/// with the OpenCV calls); they exist because those calls allocate on every call and a warm
/// perception frame must not.

#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "polygmap/perception/point_span.hpp"

namespace polygmap::perception {

/// Douglas-Peucker simplification of a closed integer contour, in the contour's own pixel
/// coordinates: the points cv::approxPolyDP(contour, out, epsilon, /*closed=*/true) returns (OpenCV
/// 4.6), in the same order and from the same start point, for any integer point list (one or two
/// points, repeated points, not a contour at all; an empty one throws, as in OpenCV). Its stack
/// and output scratch are members, so once warm (after a call on a contour at least as long)
/// approximate() allocates nothing. Not thread-safe: one per thread.
class PolygonSimplifier {
 public:
  /// `out` is overwritten with the simplified polygon (its capacity reused). `epsilon` is the
  /// maximum distance, px. Like OpenCV, throws cv::Exception: StsOutOfRange when epsilon is
  /// negative, NaN or >= 1e30, StsAssert for an empty contour. `contour` may view `out`'s storage.
  void approximate(PointSpan contour, double epsilon, std::vector<cv::Point>& out);
  /// Sizes the scratch for contours of up to `points` points (so that the first such call does
  /// not allocate).
  void reserve(size_t points) {
    stack_.reserve(points);
    if (kept_.size() < points) kept_.resize(points);
  }

 private:
  std::vector<std::pair<int, int>> stack_;  // pending [start, end] index slices of the contour
  std::vector<cv::Point> kept_;             // the kept points, before the final clean-up pass
};

/// Scan-line fill of one integer polygon into an 8-bit image (which may be a ROI of a larger
/// Mat: nothing outside the ROI is touched), in that image's pixel coordinates after adding
/// `offset` to every vertex: the pixels cv::fillPoly(image, &pts, &n, 1, cv::Scalar(value),
/// cv::LINE_8, /*shift=*/0, offset) paints (OpenCV 4.6) — every edge drawn as a clipped 8-connected
/// Bresenham line, plus the even-odd interior between edge crossings of each row. Exact for any
/// polygon: vertices outside the image, self-intersecting, one or two vertices, repeated vertices.
/// Its edge lists are members, so once warm (after a call with at least as many vertices, into an
/// image at least as tall) fill() allocates nothing. Not thread-safe: one per thread.
class PolygonFiller {
 public:
  /// Paints `polygon` (+ offset) with `value`. An empty polygon paints nothing (cv::fillPoly reads
  /// before its vertex array then).
  void fill(cv::Mat1b& image, PointSpan polygon, uint8_t value, cv::Point offset = {});

 private:
  // A non-horizontal edge in OpenCV's 16.16 fixed point: rows [y0, y1), x at row y0.
  struct Edge {
    int y0 = 0, y1 = 0;
    int64_t x = 0, dx = 0;  // x and its step per row, 1/65536 px
  };
  std::vector<Edge> edges_;   // the non-horizontal edges crossing a row of the image
  std::vector<Edge> sorted_;  // ... by first row in the image, x at that row
  std::vector<int> starts_;   // counting sort: first index in sorted_ per image row
  std::vector<Edge> active_;  // the edges crossing the current row, x at that row
};

}  // namespace polygmap::perception
