#pragma once
// Grey-level morphology of an 8-bit image by a k x k square (OpenCV's MORPH_RECT), computed in
// reused buffers so that a warm frame allocates nothing (cv::morphologyEx builds a filter engine
// and its row buffers on every call: 18 heap allocations per frame in the contour stage).
//
// Definition (tested against cv::morphologyEx): dilation = maximum, erosion = minimum over the
// window centred on the pixel; the square is separable, so a row pass then a column pass, each
// by doubling windows (loops the compiler vectorises, cloned for AVX2 / AVX-512). Outside the image:
//  - Border::Ignore: takes no part (OpenCV's morphologyDefaultBorderValue(): -inf to the
//    dilation, +inf to the erosion);
//  - Border::Zero: counts as 0 (BORDER_CONSTANT, 0) — and, unlike OpenCV on a ROI without
//    BORDER_ISOLATED, pixels of a parent image outside a ROI are never read: the result depends
//    on the ROI's pixels only.

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace polygmap::perception {

/// Square-window morphology of 8-bit images (the definition above) in reused buffers; one per
/// thread.
class RectMorphology {
 public:
  /// What lies outside the image (see the file comment).
  enum class Border { Ignore, Zero };

  /// Closing (dilate, then erode) of `src` by a k x k square, k odd >= 1, into `dst` (same size;
  /// (re)allocated only when its size differs; may be `src`).
  void close(const cv::Mat1b& src, cv::Mat1b& dst, int k, Border border);
  /// Opening (erode, then dilate); as close().
  void open(const cv::Mat1b& src, cv::Mat1b& dst, int k, Border border);

 private:
  enum class Op { Min, Max };
  // One k x k min or max of src into dst (dst != src).
  void apply(const cv::Mat1b& src, cv::Mat1b& dst, int k, Op op, uint8_t outside);

  std::vector<uint8_t> ping_, pong_;          // the row pass: rows padded left and right
  std::vector<uint8_t> column_, column_tmp_;  // the column pass: the image padded above and below
  // The image after the first operation, as a header over first_.
  cv::Mat1b firstView(cv::Size size);
  std::vector<uint8_t> first_;
};

}  // namespace polygmap::perception
