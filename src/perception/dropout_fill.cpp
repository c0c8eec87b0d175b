#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>

#include <opencv2/imgproc.hpp>

#include "polygmap/core/error.hpp"
#include "polygmap/core/mask.hpp"
#include "polygmap/perception/depth_filter.hpp"

#include "simd.hpp"

namespace polygmap::perception {

namespace {
// The window sums of the fit, relative to the centre pixel: valid count, sum du, dv, du^2,
// du dv, dv^2 over the valid pixels, and sum w, du w, dv w, w^2 of the inverse depth w (0 where
// invalid, so its sums need no mask).
struct WindowSums {
  double S1, Su, Sv, Suu, Suv, Svv, Sw, Suw, Svw, Sww;
};

// The plane w = a + b du + c dv through the window (normal equations by Cramer's rule); the
// depth 1/a when the fit is determined and its RMS residual in depth (dz = -z^2 dw) is <= max_rms,
// else 0. Branch-free (the row kernel below vectorises it); a negative rounding of the residual
// sum passes the test as 0 would.
POLYGMAP_INLINE float planeDepth(const WindowSums& s, double max_rss_per_point) {
  const double det = s.S1 * (s.Suu * s.Svv - s.Suv * s.Suv) - s.Su * (s.Su * s.Svv - s.Suv * s.Sv) +
                     s.Sv * (s.Su * s.Suv - s.Suu * s.Sv);
  const double inv_det = 1.0 / det;
  const double a = (s.Sw * (s.Suu * s.Svv - s.Suv * s.Suv) - s.Su * (s.Suw * s.Svv - s.Suv * s.Svw) +
                    s.Sv * (s.Suw * s.Suv - s.Suu * s.Svw)) * inv_det;
  const double b = (s.S1 * (s.Suw * s.Svv - s.Suv * s.Svw) - s.Sw * (s.Su * s.Svv - s.Suv * s.Sv) +
                    s.Sv * (s.Su * s.Svw - s.Suw * s.Sv)) * inv_det;
  const double c = (s.S1 * (s.Suu * s.Svw - s.Suw * s.Suv) - s.Su * (s.Su * s.Svw - s.Suw * s.Sv) +
                    s.Sw * (s.Su * s.Suv - s.Suu * s.Sv)) * inv_det;
  const double z0 = 1.0 / a;
  // Residual sum of squares Sww - beta . (X^T w).
  const double rss_w = s.Sww - (a * s.Sw + b * s.Suw + c * s.Svw);
  const double z2 = z0 * z0;
  // Collinear neighbours (det ~ 0), a plane behind the camera or not finite, a poor fit: 0.
  const int32_t ok = -static_cast<int32_t>((std::abs(det) > 1e-9) & (a > 0.0) & (a < HUGE_VAL) &
                                           (rss_w * z2 * z2 <= max_rss_per_point * s.S1));
  return std::bit_cast<float>(std::bit_cast<int32_t>(static_cast<float>(z0)) & ok);
}

// planeDepth at every pixel of a row from the dense path's window-sum rows S[0..9].
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void planeDepthRow(const std::array<const float*, 10>& S, int W,
                                                            double max_rss_per_point, float* __restrict z) {
  const float *__restrict s0 = S[0], *__restrict s1 = S[1], *__restrict s2 = S[2], *__restrict s3 = S[3],
              *__restrict s4 = S[4], *__restrict s5 = S[5], *__restrict s6 = S[6], *__restrict s7 = S[7],
              *__restrict s8 = S[8], *__restrict s9 = S[9];
  for (int u = 0; u < W; ++u) {
    const WindowSums s{s0[u], s1[u], s2[u], s3[u], s4[u], s5[u], s6[u], s7[u], s8[u], s9[u]};
    z[u] = planeDepth(s, max_rss_per_point);
  }
}

// Window moments along one axis, zero outside [0, n): o_k[u] = sum_{|i| <= r} i^k src(u + i) for
// k = 0, 1, 2 (o1, o2 may be null), where src(u + i) = src[(u + i) * stride]: a row (stride 1) or
// a column through row pointers (see momentsDown). The offset loop outside, the pixel loop
// inside: vectorised.
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void momentsAlong(const float* __restrict src, int n, int r,
                                                           float* __restrict o0, float* __restrict o1,
                                                           float* __restrict o2) {
  std::fill(o0, o0 + n, 0.0f);
  if (o1) std::fill(o1, o1 + n, 0.0f);
  if (o2) std::fill(o2, o2 + n, 0.0f);
  for (int i = -r; i <= r; ++i) {
    const int u0 = std::max(0, -i), u1 = std::min(n, n - i);
    const float fi = static_cast<float>(i), fi2 = fi * fi;
    const float* __restrict x = src + i;
    for (int u = u0; u < u1; ++u) o0[u] += x[u];
    if (o1)
      for (int u = u0; u < u1; ++u) o1[u] += fi * x[u];
    if (o2)
      for (int u = u0; u < u1; ++u) o2[u] += fi2 * x[u];
  }
}

// The same down the columns for one output row v: o_k[u] = sum_{|j| <= r, 0 <= v+j < H} j^k
// img(v + j, u), over W pixels.
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void momentsDown(const cv::Mat1f& img, int v, int r, int W,
                                                          float* __restrict o0, float* __restrict o1,
                                                          float* __restrict o2) {
  std::fill(o0, o0 + W, 0.0f);
  if (o1) std::fill(o1, o1 + W, 0.0f);
  if (o2) std::fill(o2, o2 + W, 0.0f);
  for (int j = std::max(-r, -v); j <= std::min(r, img.rows - 1 - v); ++j) {
    const float fj = static_cast<float>(j), fj2 = fj * fj;
    const float* __restrict x = img.ptr<float>(v + j);
    for (int u = 0; u < W; ++u) o0[u] += x[u];
    if (o1)
      for (int u = 0; u < W; ++u) o1[u] += fj * x[u];
    if (o2)
      for (int u = 0; u < W; ++u) o2[u] += fj2 * x[u];
  }
}

// The candidate test of one row's interior pixels u in [u0, u1) (their windows inside the image):
// invalid, at least min_n valid pixels in the window, a valid pixel in each quarter-window. t, c0,
// c1, b: the integral image's rows v - r, v, v + 1, v + r + 1 (row k sums the image rows < k).
// Every pixel at once, branch-free (vectorised): on a dark surface most pixels are invalid.
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void candidateRow(const int* __restrict t, const int* __restrict c0,
                                                           const int* __restrict c1, const int* __restrict b,
                                                           const uint8_t* __restrict valid, int u0, int u1, int r,
                                                           int min_n, uint8_t* __restrict flag) {
  for (int u = u0; u < u1; ++u) {
    const int full = b[u + r + 1] - t[u + r + 1] - b[u - r] + t[u - r];
    const int q1 = b[u + r + 1] - c0[u + r + 1] - b[u + 1] + c0[u + 1];  // (u, u+r] x [v, v+r]
    const int q2 = b[u + 1] - c1[u + 1] - b[u - r] + c1[u - r];          // [u-r, u] x (v, v+r]
    const int q3 = c1[u] - t[u] - c1[u - r] + t[u - r];                  // [u-r, u) x [v-r, v]
    const int q4 = c0[u + r + 1] - t[u + r + 1] - c0[u] + t[u];          // [u, u+r] x [v-r, v)
    flag[u] = static_cast<uint8_t>((valid[u] == 0) & (full >= min_n) & (q1 > 0) & (q2 > 0) & (q3 > 0) & (q4 > 0));
  }
}
}  // namespace

DropoutFiller::DropoutFiller(const DropoutFillParams& params) : params_(params) {
  if (params_.radius < 1) throw InputError("perception.fill.radius: must be >= 1 (got " + std::to_string(params_.radius) + ")");
  if (params_.passes < 1) throw InputError("perception.fill.passes: must be >= 1 (got " + std::to_string(params_.passes) + ")");
  if (params_.min_neighbours < 3) {
    throw InputError("perception.fill.min_neighbours: must be >= 3 (a plane needs three points; got " +
                     std::to_string(params_.min_neighbours) + ")");
  }
  if (!(params_.max_rms >= 0.0)) throw InputError("perception.fill.max_rms: must be >= 0");
}

int DropoutFiller::windowCount(int u0, int u1, int v0, int v1) const {
  const int W = count_.cols - 1, H = count_.rows - 1;
  u0 = std::max(u0, 0), v0 = std::max(v0, 0), u1 = std::min(u1, W - 1), v1 = std::min(v1, H - 1);
  if (u0 > u1 || v0 > v1) return 0;
  return count_(v1 + 1, u1 + 1) - count_(v0, u1 + 1) - count_(v1 + 1, u0) + count_(v0, u0);
}

size_t DropoutFiller::collectCandidates() {
  const int H = valid_in_.rows, W = valid_in_.cols, r = params_.radius;
  // The test with clipped windows (those cut by the image border), pixel by pixel.
  auto candidate = [&](int u, int v) {
    if (windowCount(u - r, u + r, v - r, v + r) < params_.min_neighbours) return false;
    return windowCount(u + 1, u + r, v, v + r) > 0 && windowCount(u - r, u, v + 1, v + r) > 0 &&
           windowCount(u - r, u - 1, v - r, v) > 0 && windowCount(u, u + r, v - r, v - 1) > 0;  // else the border or corner of a larger hole
  };
  // Few invalid pixels (a matte scene): test just those. Many (a dark surface): every pixel
  // at once, branch-free (vectorised), and collected without a branch on the flag (a coin toss
  // per pixel there).
  const int n_invalid = W * H - count_(H, W);
  // (Sized once for the image, never shrunk: resizing would rewrite it every pass.)
  if (candidates_.size() < static_cast<size_t>(W) * H) candidates_.resize(static_cast<size_t>(W) * H);
  size_t nc = 0;
  if (n_invalid < scan_fraction_ * W * H) {
    for (int v = 0; v < H; ++v) {
      const uint8_t* vin = valid_in_.ptr<uint8_t>(v);
      for (int u = 0; u < W; ++u) {
        if (!vin[u] && candidate(u, v)) candidates_[nc++] = cv::Point(u, v);
      }
    }
    return nc;
  }
  flags_.resize(W);
  for (int v = 0; v < H; ++v) {
    const uint8_t* vin = valid_in_.ptr<uint8_t>(v);
    const bool inner_row = v >= r && v + r < H && W > 2 * r;
    if (inner_row) {
      candidateRow(count_.ptr<int>(v - r), count_.ptr<int>(v), count_.ptr<int>(v + 1), count_.ptr<int>(v + r + 1), vin, r,
                   W - r, r, params_.min_neighbours, flags_.data());
    }
    for (int u = 0; u < W; ++u) {
      if (!inner_row || u < r || u >= W - r) flags_[u] = !vin[u] && candidate(u, v);
    }
    // Collected eight flags at a time: a word of zeros (most of a real frame's holes: their
    // insides fail the quarter test) is skipped at once; within a word, without a branch per pixel.
    int u = 0;
    for (; u + 8 <= W; u += 8) {
      uint64_t word;
      std::memcpy(&word, flags_.data() + u, 8);
      if (word == 0) continue;
      for (int k = 0; k < 8; ++k) {
        candidates_[nc] = cv::Point(u + k, v);
        nc += flags_[static_cast<size_t>(u + k)];
      }
    }
    for (; u < W; ++u) {
      candidates_[nc] = cv::Point(u, v);
      nc += flags_[static_cast<size_t>(u)];
    }
  }
  return nc;
}

size_t DropoutFiller::collectNear() {
  const int H = valid_in_.rows, W = valid_in_.cols, r = params_.radius;
  // Valid pixels of the pass's input in the window [u0, u1] x [v0, v1] (clipped), counted directly
  // (the integral image is the first pass's; few pixels are tested here).
  const auto count = [&](int u0, int u1, int v0, int v1) {
    u0 = std::max(u0, 0), v0 = std::max(v0, 0), u1 = std::min(u1, W - 1), v1 = std::min(v1, H - 1);
    int c = 0;
    for (int y = v0; y <= v1; ++y) {
      const uint8_t* m = valid_in_.ptr<uint8_t>(y);
      for (int x = u0; x <= u1; ++x) c += m[x] != 0;
    }
    return c;
  };
  zeroMask(H, W, near_);
  size_t nc = 0;
  for (const cv::Point& f : filled_) {
    for (int v = std::max(0, f.y - r); v <= std::min(H - 1, f.y + r); ++v) {
      for (int u = std::max(0, f.x - r); u <= std::min(W - 1, f.x + r); ++u) {
        if (valid_in_(v, u) || near_(v, u)) continue;
        near_(v, u) = 1;
        // The first pass's test (collectCandidates), on this pass's input.
        if (count(u - r, u + r, v - r, v + r) < params_.min_neighbours) continue;
        if (count(u + 1, u + r, v, v + r) > 0 && count(u - r, u, v + 1, v + r) > 0 && count(u - r, u - 1, v - r, v) > 0 &&
            count(u, u + r, v - r, v - 1) > 0) {
          candidates_[nc++] = cv::Point(u, v);
        }
      }
    }
  }
  // In raster order, as collectCandidates gives them (the dense fill takes them row by row).
  std::sort(candidates_.begin(), candidates_.begin() + static_cast<std::ptrdiff_t>(nc),
            [](const cv::Point& a, const cv::Point& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
  return nc;
}

int DropoutFiller::fillDense(size_t n, double max_rss_per_point, cv::Mat1f& depth, cv::Mat1b& valid) {
  const std::span<const cv::Point> cands(candidates_.data(), n);
  // Every window sum at once, separably (float, zero outside the image: the same clipped
  // windows). Along the rows, the moments of the mask (orders 0-2), of w (0-1) and of w^2 (0);
  // then, at each row with candidates, down the columns the ten sums, and the fits of the whole
  // row (vectorised).
  const int H = depth.rows, W = depth.cols, r = params_.radius;
  for (cv::Mat1f& m : moments_) m.create(H, W);
  row_sums_.resize(10 * static_cast<size_t>(W));
  row_in_.resize(2 * static_cast<size_t>(W));
  float* const mask_row = row_in_.data();
  float* const w2_row = row_in_.data() + W;
  for (int v = 0; v < H; ++v) {
    const uint8_t* m = valid_in_.ptr<uint8_t>(v);
    const float* w = inv_depth_.ptr<float>(v);
    for (int u = 0; u < W; ++u) mask_row[u] = m[u] ? 1.0f : 0.0f, w2_row[u] = w[u] * w[u];
    momentsAlong(mask_row, W, r, moments_[0].ptr<float>(v), moments_[1].ptr<float>(v), moments_[2].ptr<float>(v));
    momentsAlong(w, W, r, moments_[3].ptr<float>(v), moments_[4].ptr<float>(v), nullptr);
    momentsAlong(w2_row, W, r, moments_[5].ptr<float>(v), nullptr, nullptr);
  }
  row_depth_.resize(W);
  std::array<const float*, 10> S;
  float* const rs = row_sums_.data();
  for (int k = 0; k < 10; ++k) S[k] = rs + k * W;
  int filled = 0;
  for (size_t i = 0; i < cands.size();) {
    const int v = cands[i].y;
    // WindowSums order: S1, Su, Sv, Suu, Suv, Svv, Sw, Suw, Svw, Sww.
    momentsDown(moments_[0], v, r, W, rs + 0 * W, rs + 2 * W, rs + 5 * W);  // mask: S1, Sv, Svv
    momentsDown(moments_[1], v, r, W, rs + 1 * W, rs + 4 * W, nullptr);      // mask du: Su, Suv
    momentsDown(moments_[2], v, r, W, rs + 3 * W, nullptr, nullptr);          // mask du^2: Suu
    momentsDown(moments_[3], v, r, W, rs + 6 * W, rs + 8 * W, nullptr);      // w: Sw, Svw
    momentsDown(moments_[4], v, r, W, rs + 7 * W, nullptr, nullptr);          // w du: Suw
    momentsDown(moments_[5], v, r, W, rs + 9 * W, nullptr, nullptr);          // w^2: Sww
    planeDepthRow(S, W, max_rss_per_point, row_depth_.data());
    for (; i < cands.size() && cands[i].y == v; ++i) {
      const cv::Point& p = cands[i];
      const float z = row_depth_[p.x];
      if (z > 0.0f) depth(p) = z, valid(p) = 255, ++filled;
    }
  }
  return filled;
}

int DropoutFiller::fillSparse(size_t n, double max_rss_per_point, cv::Mat1f& depth, cv::Mat1b& valid) {
  const std::span<const cv::Point> cands(candidates_.data(), n);
  // Each candidate's window summed directly (double).
  const int H = depth.rows, W = depth.cols, r = params_.radius;
  int filled = 0;
  for (const cv::Point& p : cands) {
    WindowSums s{};
    for (int y = std::max(0, p.y - r); y <= std::min(H - 1, p.y + r); ++y) {
      const uint8_t* m = valid_in_.ptr<uint8_t>(y);
      const float* wy = inv_depth_.ptr<float>(y);
      const double dv = y - p.y;
      for (int x = std::max(0, p.x - r); x <= std::min(W - 1, p.x + r); ++x) {
        if (!m[x]) continue;
        const double du = x - p.x, w = wy[x];
        s.S1 += 1, s.Su += du, s.Sv += dv, s.Suu += du * du, s.Suv += du * dv, s.Svv += dv * dv;
        s.Sw += w, s.Suw += du * w, s.Svw += dv * w, s.Sww += w * w;
      }
    }
    const float z = planeDepth(s, max_rss_per_point);
    if (z > 0.0f) depth(p) = z, valid(p) = 255, ++filled;
  }
  return filled;
}

int DropoutFiller::apply(cv::Mat1f& depth, cv::Mat1b& valid) {
  if (depth.size() != valid.size()) {
    throw InputError("perception: dropout fill: depth is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                     " but the validity mask is " + std::to_string(valid.cols) + "x" + std::to_string(valid.rows));
  }
  if (!params_.enabled || depth.empty()) return 0;
  const int H = depth.rows, W = depth.cols;
  const double max_rss_per_point = params_.max_rms * params_.max_rms;
  int filled_total = 0;
  for (int pass = 0; pass < params_.passes; ++pass) {
    size_t n = 0;
    // After many fills (a dark surface) every pixel is tested again, at once; after few (a real
    // sensor's scattered dropouts) only those near them.
    const size_t window = static_cast<size_t>(2 * params_.radius + 1) * static_cast<size_t>(2 * params_.radius + 1);
    if (pass == 0 || retest_all_ || filled_.size() * window > static_cast<size_t>(W) * H / 8) {
      // Inverse depth: exactly affine in (u, v) over a plane (1/z = (n . K^-1 [u v 1]) / d).
      valid.copyTo(valid_in_);
      inv_depth_.create(H, W);
      for (int v = 0; v < H; ++v) {
        const float* z = depth.ptr<float>(v);
        const uint8_t* m = valid_in_.ptr<uint8_t>(v);
        float* w = inv_depth_.ptr<float>(v);
        // Branch-free (vectorised): the division always by a finite, non-zero number.
        for (int u = 0; u < W; ++u) {
          const float k = static_cast<float>(m[u] != 0);
          w[u] = k / (k * z[u] + (1.0f - k));
        }
      }
      cv::threshold(valid_in_, ones_, 0, 1, cv::THRESH_BINARY);
      cv::integral(ones_, count_, CV_32S);
      // Candidates: invalid, enough valid neighbours, a valid pixel in each quarter-window
      // (half-open and rotating, so every pixel but the centre is in exactly one).
      n = collectCandidates();
    } else {
      // The pass reads the last one's result: its fills become valid input. Only an invalid
      // pixel whose window gained one of them can change its verdict (every other window, and
      // so its test and plane fit, is the last pass's: not filled then, not now), so only those
      // are tested: the same fills as testing every pixel again.
      for (const cv::Point& p : filled_) {
        valid_in_(p) = 255;
        inv_depth_(p) = 1.0f / depth(p);  // = k / (k z + (1 - k)) with k = 1, as in the first pass
      }
      n = collectNear();
    }
    // Many candidates (a dark surface): all window sums at once; else each candidate's own.
    const int filled = n > dense_fraction_ * W * H ? fillDense(n, max_rss_per_point, depth, valid)
                                                   : fillSparse(n, max_rss_per_point, depth, valid);
    filled_total += filled;
    if (filled == 0) break;
    // This pass's fills, for the next one: the candidates now valid.
    filled_.clear();
    for (size_t i = 0; i < n; ++i) {
      if (valid(candidates_[i])) filled_.push_back(candidates_[i]);
    }
  }
  return filled_total;
}

}  // namespace polygmap::perception
