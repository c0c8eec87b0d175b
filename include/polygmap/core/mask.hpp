#pragma once
/// @file Zeroing an 8-bit mask without cv::Mat::setTo, which fills a 1 KB pattern byte by byte
/// first (most of a small mask's cost) and, on large images, allocates a buffer per call.

#include <cstring>

#include <opencv2/core/mat.hpp>

namespace polygmap {

/// `mask` (re)allocated to rows x cols (only when its size differs) and set to 0.
inline void zeroMask(int rows, int cols, cv::Mat1b& mask) {
  mask.create(rows, cols);
  if (mask.isContinuous()) {
    std::memset(mask.data, 0, mask.total());
  } else {  // a ROI header of that size: create() left it as it was
    for (int r = 0; r < mask.rows; ++r) std::memset(mask[r], 0, static_cast<size_t>(mask.cols));
  }
}

}  // namespace polygmap
