#pragma once
// Canny edge detector on an 8-bit 3-channel image with the semantics of OpenCV's cv::Canny(src, dst,
// thresh1, thresh2) (aperture 3, L1 gradient), computed in caller-owned buffers so that a warm
// frame allocates nothing (cv::Canny allocates ~(W+2)(H+2) bytes plus two 16-bit gradient images
// per call, and the page faults of fresh memory cost more than the filter itself here).
//
// Definition (what both compute, bit for bit; tested against cv::Canny):
//  1. per channel, 3x3 Sobel dx, dy with the border replicated; per pixel the channel with the
//     largest |dx| + |dy| (the first on ties) gives the pixel's gradient and magnitude m;
//  2. non-maximum suppression in one of four directions (sector by |dy| / |dx| against
//     tan 22.5 deg and tan 67.5 deg in 15-bit fixed point); magnitudes outside the image are 0;
//     a pixel survives when m > low and it is a maximum along its direction;
//  3. hysteresis: survivors with m > high are edges, and so is every survivor 8-connected to an
//     edge through survivors. Output 255 on edges, 0 elsewhere.

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "polygmap/core/worker_pool.hpp"

namespace polygmap::perception {

/// cv::Canny on reused buffers (the definition above); not thread-safe: one per thread.
class CannyEdges {
 public:
  /// `src` CV_8UC3; `dst` is (re)allocated only when the size changes. Thresholds as cv::Canny
  /// (swapped when thresh1 > thresh2, floored to integers).
  void apply(const cv::Mat3b& src, double thresh1, double thresh2, cv::Mat1b& dst);
  /// The same in bands of rows on the pool's threads (null: this thread): the same edges.
  void apply(const cv::Mat3b& src, double thresh1, double thresh2, cv::Mat1b& dst, WorkerPool* pool);

 private:
  static constexpr int kMaxBands = 16;
  struct Band {                      // one band of rows' scratch
    std::vector<int16_t> rdx, rdy;   // one row, 3 channels
    std::vector<int32_t> seeds;      // its strong survivors (map_ indices)
  };
  std::vector<Band> band_;
  std::vector<int16_t> mag_;   // (H + 2) x (W + 2), zero border
  std::vector<int16_t> dx_, dy_;  // H x W, of the strongest channel
  std::vector<uint8_t> map_;   // (H + 2) x (W + 2): 1 not an edge, 0 survivor, 2 edge
  std::vector<int32_t> stack_;  // map_ indices still to grow from
};

}  // namespace polygmap::perception
