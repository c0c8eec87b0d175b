#pragma once
/// @file Border following of a binary image into caller-owned, reused storage: a drop-in for
/// cv::findContours(image, contours, hierarchy, RETR_TREE or RETR_EXTERNAL, CHAIN_APPROX_NONE,
/// offset) that gives the same output bit for bit (OpenCV 4.6: the same contours in the same
/// order, each starting at the same point and listing the same points in the same order, and the
/// same hierarchy) but allocates nothing once warm. cv::findContours allocates on every call (a
/// bordered copy of the image, its sequence storage and the output vectors), which the
/// perception frame's no-allocation rule forbids.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "polygmap/perception/point_span.hpp"

namespace polygmap::perception {

/// One border found by ContourTracer: its points are ContourSet::points[begin, end), pixel
/// coordinates of the traced image plus the trace's offset. `hierarchy` is (next, previous,
/// first child, parent) as cv::findContours gives it: indices into ContourSet::contours, -1 for
/// none.
struct TracedContour {
  int begin = 0;
  int end = 0;
  cv::Vec4i hierarchy{-1, -1, -1, -1};
};

/// The borders of a binary image, stored flat so that a new trace reuses the memory of the last
/// one (a vector of vectors would free and reallocate every inner vector). Contour i is
/// contours[i], in cv::findContours' order. The point ranges are laid out in the order the
/// borders were found by the raster scan, which is not the output order: ranges of consecutive
/// contours need not be adjacent or increasing; use operator[] rather than assuming a layout.
struct ContourSet {
  std::vector<cv::Point> points;        ///< all borders' points, image pixel coordinates + offset
  std::vector<TracedContour> contours;  ///< cv::findContours' order

  /// Number of contours (cv::findContours' contours.size()).
  size_t size() const { return contours.size(); }
  /// No contour found (an all-zero or empty image).
  bool empty() const { return contours.empty(); }
  /// Contour i's points, as cv::findContours' contours[i].
  PointSpan operator[](size_t i) const {
    const TracedContour& c = contours[i];
    return {points.data() + c.begin, static_cast<size_t>(c.end - c.begin)};
  }
  /// Contour i's (next, previous, first child, parent), as cv::findContours' hierarchy[i].
  const cv::Vec4i& hierarchy(size_t i) const { return contours[i].hierarchy; }
  /// Empties the set, keeping the capacity for the next trace.
  void clear() {
    points.clear();
    contours.clear();
  }
};

/// Which borders to return, as cv::findContours' retrieval mode.
enum class ContourRetrieval {
  Tree,      ///< cv::RETR_TREE: every outer border and hole border, with the full nesting
  External,  ///< cv::RETR_EXTERNAL: the outer borders not inside any hole; all top-level
};

/// The borders of the non-zero pixels of an 8-bit single-channel image, exactly as
/// cv::findContours(image, contours, hierarchy, mode, cv::CHAIN_APPROX_NONE, offset) of OpenCV
/// 4.6 returns them: Suzuki & Abe (1985) border following, objects 8-connected and holes
/// 4-connected, every border pixel listed (no approximation), any non-zero value counting as 1
/// and the pixels outside the image as 0. Points are the image's pixel coordinates (column,
/// row) plus `offset`; the input may be a ROI of a larger image (then only the ROI is read and
/// coordinates are the ROI's) and is not modified.
///
/// The output equals OpenCV's including its quirks: like OpenCV the tracer labels borders with
/// 8-bit values that wrap after 126 borders and resolves the resulting ambiguity the same way,
/// so the parents OpenCV assigns in crowded images are reproduced as well.
///
/// Memory: the tracer keeps a label image of (rows + 2) x (cols + 2) bytes and per-border records,
/// `out` keeps its vectors; all are cleared and refilled, never shrunk. So a call allocates
/// nothing once warm: when an earlier call of this tracer had an image with at least as many
/// (rows + 2) x (cols + 2) bytes and at least as many borders, and `out` has held at least as
/// many borders and points. Not thread-safe: one tracer per thread.
class ContourTracer {
 public:
  /// Replaces `out` with the borders of `image` (any size, including empty, which gives none).
  void trace(const cv::Mat1b& image, ContourRetrieval mode, cv::Point offset, ContourSet& out);
  /// Same with offset (0, 0): points in the image's own pixel coordinates.
  void trace(const cv::Mat1b& image, ContourRetrieval mode, ContourSet& out) {
    trace(image, mode, cv::Point(0, 0), out);
  }

 private:
  /// A border in the order of discovery, in the coordinates of the bordered label image.
  struct Border {
    cv::Point origin;     // its first pixel
    cv::Rect rect;        // bounding box
    bool is_hole = false;
    int parent = -1;      // discovery index; -1 = the image frame
    int same_label = -1;  // the previous border that got the same 8-bit label
    int first_child = -1, next = -1, prev = -1;  // the tree, linked as OpenCV links it
    int begin = 0, end = 0;
  };

  template <bool kTree>
  void scan(int W, int H, cv::Point offset, std::vector<cv::Point>& points);
  int parentOf(int lnbd_x, int y, bool is_hole) const;
  void follow(int8_t* start, cv::Point pt, bool is_hole, int8_t label, std::vector<cv::Point>& points, cv::Rect& rect);

  // The image with a 1-pixel zero frame, as 0/1 and then the border marks (the label of the
  // border that marked a pixel, with bit 7 set where the border leaves the object to the right).
  std::vector<int8_t> labels_;
  int stride_ = 0;
  std::vector<Border> borders_;
  std::vector<int> out_index_;    // discovery index -> output index
  std::array<int, 128> label_head_{};  // label -> the latest border with it
};

}  // namespace polygmap::perception
