#include "polygmap/perception/rect_morphology.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "simd.hpp"

namespace polygmap::perception {

namespace {
// dst[i] = max / min(src[i], src[i + shift]) for i < n.
POLYGMAP_KERNEL_CLONES void combineShifted(const uint8_t* __restrict src, size_t shift, size_t n, bool max,
                                           uint8_t* __restrict dst) {
  const uint8_t* __restrict far = src + shift;
  if (max) {
    for (size_t i = 0; i < n; ++i) dst[i] = std::max(src[i], far[i]);
  } else {
    for (size_t i = 0; i < n; ++i) dst[i] = std::min(src[i], far[i]);
  }
}
}  // namespace

// Each pass (rows, then columns) by doubling: windows of 2, 4, .. a (the largest power of two <=
// k) in log2(a) passes over the whole padded image, then the k-window as the max / min of two
// a-windows k - a apart — about log2(k) + 1 operations per pixel instead of k - 1. Positions whose
// window would reach past their padded row (or the padded image) are computed from the next row's
// values, but no k-window of an image pixel uses them.
void RectMorphology::apply(const cv::Mat1b& src, cv::Mat1b& dst, int k, Op op, uint8_t outside) {
  const int rows = src.rows, cols = src.cols, r = k / 2;
  dst.create(rows, cols);
  if (rows == 0 || cols == 0) return;
  const bool max = op == Op::Max;
  int a = 1;
  while (2 * a <= k) a *= 2;
  // Row pass: rows padded by r pixels of `outside` each side.
  const size_t W = static_cast<size_t>(cols) + 2 * r;
  ping_.resize(static_cast<size_t>(rows) * W);
  pong_.resize(ping_.size());
  for (int y = 0; y < rows; ++y) {
    uint8_t* row = ping_.data() + y * W;
    std::fill(row, row + r, outside);
    std::copy(src[y], src[y] + cols, row + r);
    std::fill(row + r + cols, row + W, outside);
  }
  uint8_t *cur = ping_.data(), *tmp = pong_.data();
  for (size_t w = 1; w < static_cast<size_t>(a); w *= 2) {
    combineShifted(cur, w, ping_.size() - w, max, tmp);
    std::swap(cur, tmp);
  }
  // ... into the image padded by r rows of `outside` above and below, for the column pass.
  const size_t C = static_cast<size_t>(cols), R = static_cast<size_t>(rows) + 2 * r;
  column_.resize(R * C);
  column_tmp_.resize(column_.size());
  std::fill(column_.begin(), column_.begin() + r * C, outside);
  std::fill(column_.end() - r * C, column_.end(), outside);
  for (int y = 0; y < rows; ++y) combineShifted(cur + y * W, k - a, C, max, column_.data() + (y + r) * C);
  cur = column_.data(), tmp = column_tmp_.data();
  for (size_t w = 1; w < static_cast<size_t>(a); w *= 2) {
    combineShifted(cur, w * C, column_.size() - w * C, max, tmp);
    std::swap(cur, tmp);
  }
  for (int y = 0; y < rows; ++y) combineShifted(cur + y * C, (k - a) * C, C, max, dst[y]);
}

void RectMorphology::close(const cv::Mat1b& src, cv::Mat1b& dst, int k, Border border) {
  if (k < 1 || k % 2 == 0) throw std::invalid_argument("RectMorphology: the kernel size must be odd and >= 1");
  const bool ignore = border == Border::Ignore;
  cv::Mat1b first = firstView(src.size());
  apply(src, first, k, Op::Max, 0);                   // 0 is neutral to the max either way
  apply(first, dst, k, Op::Min, ignore ? 255 : 0);    // 255 is neutral to the min
}

cv::Mat1b RectMorphology::firstView(cv::Size size) {
  // A header over a buffer that only grows: images of varying sizes (a region's box) allocate
  // nothing once one as large has been seen.
  const size_t n = static_cast<size_t>(size.width) * static_cast<size_t>(size.height);
  if (first_.size() < n) first_.resize(n);
  return cv::Mat1b(size.height, size.width, first_.data());
}

void RectMorphology::open(const cv::Mat1b& src, cv::Mat1b& dst, int k, Border border) {
  if (k < 1 || k % 2 == 0) throw std::invalid_argument("RectMorphology: the kernel size must be odd and >= 1");
  const bool ignore = border == Border::Ignore;
  cv::Mat1b first = firstView(src.size());
  apply(src, first, k, Op::Min, ignore ? 255 : 0);
  apply(first, dst, k, Op::Max, 0);
}

}  // namespace polygmap::perception
