#include "polygmap/perception/canny.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "simd.hpp"

namespace polygmap::perception {

namespace {
// Sobel of the three channels of one row (rows a, b, c = above, this, below, border replicated)
// and the strongest channel's gradient and L1 magnitude.
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void gradientRow(const uint8_t* __restrict a, const uint8_t* __restrict b,
                                                          const uint8_t* __restrict c, int W, int16_t* __restrict rdx,
                                                          int16_t* __restrict rdy, int16_t* __restrict gx,
                                                          int16_t* __restrict gy, int16_t* __restrict mag) {
  const int n = 3 * W;
  // Interior samples (x in [1, W-2]): neighbours at -3 / +3 in the interleaved row.
  for (int i = 3; i < n - 3; ++i) {
    const int l = i - 3, r = i + 3;
    rdx[i] = static_cast<int16_t>((a[r] - a[l]) + 2 * (b[r] - b[l]) + (c[r] - c[l]));
    rdy[i] = static_cast<int16_t>((c[l] + 2 * c[i] + c[r]) - (a[l] + 2 * a[i] + a[r]));
  }
  // The first and last pixel: the missing neighbour replicated.
  for (int k = 0; k < 3; ++k) {
    for (const int x : {0, W - 1}) {
      const int i = 3 * x + k;
      const int l = 3 * std::max(x - 1, 0) + k, r = 3 * std::min(x + 1, W - 1) + k;
      rdx[i] = static_cast<int16_t>((a[r] - a[l]) + 2 * (b[r] - b[l]) + (c[r] - c[l]));
      rdy[i] = static_cast<int16_t>((c[l] + 2 * c[i] + c[r]) - (a[l] + 2 * a[i] + a[r]));
    }
  }
  for (int x = 0; x < W; ++x) {
    const int16_t* dx = rdx + 3 * x;
    const int16_t* dy = rdy + 3 * x;
    const int m0 = std::abs(dx[0]) + std::abs(dy[0]);
    const int m1 = std::abs(dx[1]) + std::abs(dy[1]);
    const int m2 = std::abs(dx[2]) + std::abs(dy[2]);
    // The first channel with the largest magnitude (selects, no indexing: vectorises).
    const bool t1 = m1 > m0;
    int m = t1 ? m1 : m0;
    int bx = t1 ? dx[1] : dx[0], by = t1 ? dy[1] : dy[0];
    const bool t2 = m2 > m;
    m = t2 ? m2 : m;
    bx = t2 ? dx[2] : bx;
    by = t2 ? dy[2] : by;
    gx[x] = static_cast<int16_t>(bx);
    gy[x] = static_cast<int16_t>(by);
    mag[x] = static_cast<int16_t>(m);
  }
}
// Non-maximum suppression of one row: map[x] = 1 (not an edge), 0 (a survivor: m > low and a
// maximum along its gradient's direction, one of four sectors by |dy| / |dx| against tan 22.5 and
// tan 67.5 deg in 15-bit fixed point) or 2 (a survivor with m > high). m: the row's magnitudes in
// the zero-framed image of row step `ms`. Every comparison is computed and the sector's selected,
// without branches (a noisy image's survivors are a coin toss per pixel), so the loop vectorises.
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void suppressRow(const int16_t* __restrict m, const int16_t* __restrict gx,
                                                          const int16_t* __restrict gy, int W, int ms, int low,
                                                          int high, int tg22, uint8_t* __restrict map) {
  constexpr int kShift = 15;
  for (int x = 0; x < W; ++x) {
    const int mv = m[x];
    const int xs = gx[x], ys = gy[x];
    const int ax = xs < 0 ? -xs : xs, ay = (ys < 0 ? -ys : ys) << kShift;
    const int t22 = ax * tg22;
    const int horizontal = ay < t22;
    const int vertical = ay > t22 + (ax << (kShift + 1));
    const int max_h = (mv > m[x - 1]) & (mv >= m[x + 1]);
    const int max_v = (mv > m[x - ms]) & (mv >= m[x + ms]);
    // The diagonal along the gradient: (-1, -1) and (+1, +1) for xs ys >= 0, else (+1, -1), (-1, +1).
    const int max_d1 = (mv > m[x - ms - 1]) & (mv > m[x + ms + 1]);
    const int max_d2 = (mv > m[x - ms + 1]) & (mv > m[x + ms - 1]);
    const int max_d = (xs ^ ys) < 0 ? max_d2 : max_d1;
    const int is_max = horizontal ? max_h : (vertical ? max_v : max_d);
    const int survivor = (mv > low) & is_max;
    map[x] = static_cast<uint8_t>(survivor ? (mv > high ? 2 : 0) : 1);
  }
}
}  // namespace

void CannyEdges::apply(const cv::Mat3b& src, double thresh1, double thresh2, cv::Mat1b& dst) {
  apply(src, thresh1, thresh2, dst, nullptr);
}

void CannyEdges::apply(const cv::Mat3b& src, double thresh1, double thresh2, cv::Mat1b& dst, WorkerPool* pool) {
  const int W = src.cols, H = src.rows;
  dst.create(H, W);
  if (W == 0 || H == 0) return;
  if (thresh1 > thresh2) std::swap(thresh1, thresh2);
  const int low = static_cast<int>(std::floor(thresh1));
  const int high = static_cast<int>(std::floor(thresh2));
  const int ms = W + 2;  // row step of mag_ and map_
  // The frame of mag_ stays 0 (only the interior is written).
  if (mag_.size() != static_cast<size_t>(ms) * (H + 2)) mag_.assign(static_cast<size_t>(ms) * (H + 2), 0);
  dx_.resize(static_cast<size_t>(W) * H);
  dy_.resize(static_cast<size_t>(W) * H);
  map_.resize(static_cast<size_t>(ms) * (H + 2));
  // Bands of rows (on the pool's threads when given): each step's rows are independent given the
  // previous step's whole image; the hysteresis's result (the survivors 8-connected to a strong
  // one) does not depend on the order it grows in, so the bands' seeds are grown in one go.
  const int bands = pool ? std::clamp(2 * pool->threads(), 1, std::min(kMaxBands, H)) : 1;
  if (band_.size() < static_cast<size_t>(bands)) band_.resize(static_cast<size_t>(bands));
  const auto rowsOf = [&](int b, int& y0, int& y1) { y0 = H * b / bands, y1 = H * (b + 1) / bands; };
  const auto forBands = [&](auto&& f) {
    if (pool && bands > 1) {
      pool->run(bands, [&](int b, int) { f(b); });
    } else {
      for (int b = 0; b < bands; ++b) f(b);
    }
  };

  // 1. Gradients.
  forBands([&](int b) {
    Band& s = band_[static_cast<size_t>(b)];
    s.rdx.resize(3 * static_cast<size_t>(W));
    s.rdy.resize(3 * static_cast<size_t>(W));
    int y0, y1;
    rowsOf(b, y0, y1);
    for (int y = y0; y < y1; ++y) {
      const uint8_t* ra = src.ptr<uint8_t>(std::max(y - 1, 0));
      const uint8_t* rb = src.ptr<uint8_t>(y);
      const uint8_t* rc = src.ptr<uint8_t>(std::min(y + 1, H - 1));
      gradientRow(ra, rb, rc, W, s.rdx.data(), s.rdy.data(), dx_.data() + static_cast<size_t>(y) * W,
                  dy_.data() + static_cast<size_t>(y) * W, mag_.data() + static_cast<size_t>(y + 1) * ms + 1);
    }
  });

  // 2. Non-maximum suppression (suppressRow: every pixel at once, branch-free); strong survivors
  // are the seeds of 3.
  constexpr int kShift = 15;
  const int tg22 = static_cast<int>(0.4142135623730950488 * (1 << kShift) + 0.5);  // tan(22.5 deg)
  std::fill(map_.begin(), map_.begin() + ms, uint8_t(1));
  std::fill(map_.end() - ms, map_.end(), uint8_t(1));
  forBands([&](int b) {
    Band& s = band_[static_cast<size_t>(b)];
    s.seeds.clear();
    int y0, y1;
    rowsOf(b, y0, y1);
    for (int y = y0; y < y1; ++y) {
      const int16_t* m = mag_.data() + static_cast<size_t>(y + 1) * ms + 1;
      const int16_t* gx = dx_.data() + static_cast<size_t>(y) * W;
      const int16_t* gy = dy_.data() + static_cast<size_t>(y) * W;
      uint8_t* map = map_.data() + static_cast<size_t>(y + 1) * ms + 1;
      map[-1] = map[W] = 1;
      suppressRow(m, gx, gy, W, ms, low, high, tg22, map);
      // The strong survivors (2) start the hysteresis (a scan of the row: they are few).
      for (int x = 0; x < W; ++x) {
        if (map[x] == 2) s.seeds.push_back(static_cast<int32_t>((y + 1) * ms + x + 1));
      }
    }
  });

  // 3. Hysteresis: grow the edges through 8-connected survivors.
  stack_.clear();
  for (int b = 0; b < bands; ++b) stack_.insert(stack_.end(), band_[static_cast<size_t>(b)].seeds.begin(),
                                                 band_[static_cast<size_t>(b)].seeds.end());
  uint8_t* map = map_.data();
  const int nb[8] = {-1, 1, -ms - 1, -ms, -ms + 1, ms - 1, ms, ms + 1};
  while (!stack_.empty()) {
    const int32_t i = stack_.back();
    stack_.pop_back();
    for (const int d : nb) {
      if (map[i + d] == 0) {
        map[i + d] = 2;
        stack_.push_back(i + d);
      }
    }
  }
  forBands([&](int b) {
    int y0, y1;
    rowsOf(b, y0, y1);
    for (int y = y0; y < y1; ++y) {
      const uint8_t* mp = map_.data() + static_cast<size_t>(y + 1) * ms + 1;
      uint8_t* o = dst.ptr<uint8_t>(y);
      for (int x = 0; x < W; ++x) o[x] = mp[x] == 2 ? 255 : 0;
    }
  });
}

}  // namespace polygmap::perception
