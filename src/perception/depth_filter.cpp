#include "polygmap/perception/depth_filter.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "polygmap/core/error.hpp"

#include "simd.hpp"

namespace polygmap::perception {

int computeValidityMask(const cv::Mat1f& depth, const ValidityParams& p, cv::Mat1b& mask) {
  mask.create(depth.rows, depth.cols);
  const float lo = static_cast<float>(p.min_range);
  const float hi = static_cast<float>(p.max_range);
  int n = 0;
  for (int v = 0; v < depth.rows; ++v) {
    const float* d = depth.ptr<float>(v);
    uint8_t* m = mask.ptr<uint8_t>(v);
    for (int u = 0; u < depth.cols; ++u) {
      const bool ok = d[u] >= lo && d[u] <= hi;  // false for NaN
      m[u] = ok ? 255 : 0;
      n += ok;
    }
  }
  return n;
}

namespace {
constexpr float kBig = 1e30f;
// m ? a : b for m = all ones or zero, on the bits.
inline float selectBits(int32_t m, float a, float b) {
  return std::bit_cast<float>((std::bit_cast<int32_t>(a) & m) | (std::bit_cast<int32_t>(b) & ~m));
}
inline float minBits(float a, float b) { return selectBits(-static_cast<int32_t>(b < a), b, a); }
// One output row of the 2x2 block mean (see downsampleValid). Returns the valid input pixels.
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES int downsampleRow2(const float* __restrict r0, const float* __restrict r1, int W,
                                                          float lo, float hi, int need, float max_spread,
                                                          float* __restrict o, uint8_t* __restrict ov) {
  // Branch-free so the compiler vectorises it: float selects as integer bit masks (GCC does
  // not if-convert float selects without -ffinite-math-only; NaN input must stay harmless).
  int row_valid = 0;
  for (int u = 0; u < W; ++u) {
    const float a = r0[2 * u], b = r0[2 * u + 1], c = r1[2 * u], d = r1[2 * u + 1];
    const int32_t ma = -static_cast<int32_t>((a >= lo) & (a <= hi)), mb = -static_cast<int32_t>((b >= lo) & (b <= hi));
    const int32_t mc = -static_cast<int32_t>((c >= lo) & (c <= hi)), md = -static_cast<int32_t>((d >= lo) & (d <= hi));
    const int count = -(ma + mb + mc + md);
    row_valid += count;
    // Invalid values (NaN, 0, out of range) replaced by `big` before taking the minimum.
    const float ca = selectBits(ma, a, kBig), cb = selectBits(mb, b, kBig), cc = selectBits(mc, c, kBig),
                cd = selectBits(md, d, kBig);
    const float zmin = minBits(minBits(ca, cb), minBits(cc, cd));
    const float lim = zmin + max_spread;
    const int32_t ua = -static_cast<int32_t>(ca <= lim), ub = -static_cast<int32_t>(cb <= lim);
    const int32_t uc = -static_cast<int32_t>(cc <= lim), ud = -static_cast<int32_t>(cd <= lim);
    // finite: at most 4e30
    const float sum = selectBits(ua, ca, 0.0f) + selectBits(ub, cb, 0.0f) + selectBits(uc, cc, 0.0f) + selectBits(ud, cd, 0.0f);
    const float nu = static_cast<float>(-(ua + ub + uc + ud));
    const int32_t ok = -static_cast<int32_t>(count >= need);
    o[u] = selectBits(ok, sum / (nu + static_cast<float>(nu == 0.0f)), 0.0f);
    ov[u] = static_cast<uint8_t>(ok & 255);
  }
  return row_valid;
}
}  // namespace

namespace {
// downsampleValid's output rows [v0, v1) (the outputs allocated); returns their valid input pixels.
int downsampleRows(const cv::Mat1f& depth, const ValidityParams& p, int f, float max_spread, cv::Mat1f& out,
                   cv::Mat1b& out_valid, int v0, int v1) {
  const int W = depth.cols / f;
  const float lo = static_cast<float>(p.min_range);
  const float hi = static_cast<float>(p.max_range);
  const int need = (f * f + 1) / 2;
  int n_valid_in = 0;
  for (int v = v0; v < v1; ++v) {
    float* o = out.ptr<float>(v);
    uint8_t* ov = out_valid.ptr<uint8_t>(v);
    if (f == 2) {  // the default: 2x2 blocks
      const float* r0 = depth.ptr<float>(2 * v);
      const float* r1 = depth.ptr<float>(2 * v + 1);
      n_valid_in += downsampleRow2(r0, r1, W, lo, hi, need, max_spread, o, ov);
      continue;
    }
    for (int u = 0; u < W; ++u) {
      float zmin = INFINITY;
      int count = 0;
      for (int j = 0; j < f; ++j) {
        const float* d = depth.ptr<float>(v * f + j) + u * f;
        for (int i = 0; i < f; ++i) {
          if (d[i] >= lo && d[i] <= hi) {
            zmin = std::min(zmin, d[i]);
            ++count;
          }
        }
      }
      n_valid_in += count;
      if (count < need) {
        o[u] = 0.0f;
        ov[u] = 0;
        continue;
      }
      float sum = 0.0f;
      int n = 0;
      for (int j = 0; j < f; ++j) {
        const float* d = depth.ptr<float>(v * f + j) + u * f;
        for (int i = 0; i < f; ++i) {
          if (d[i] >= lo && d[i] <= hi && d[i] - zmin <= max_spread) {
            sum += d[i];
            ++n;
          }
        }
      }
      o[u] = sum / static_cast<float>(n);
      ov[u] = 255;
    }
  }
  return n_valid_in;
}
}  // namespace

int downsampleValid(const cv::Mat1f& depth, const ValidityParams& p, int f, float max_spread, cv::Mat1f& out,
                    cv::Mat1b& out_valid) {
  out.create(depth.rows / f, depth.cols / f);
  out_valid.create(depth.rows / f, depth.cols / f);
  return downsampleRows(depth, p, f, max_spread, out, out_valid, 0, depth.rows / f);
}

int downsampleValid(const cv::Mat1f& depth, const ValidityParams& p, int f, float max_spread, cv::Mat1f& out,
                    cv::Mat1b& out_valid, WorkerPool& pool) {
  const int H = depth.rows / f;
  out.create(H, depth.cols / f);
  out_valid.create(H, depth.cols / f);
  // Bands of output rows, each its own count (an integer sum: the same in any order).
  constexpr int kMaxBands = 16;
  const int bands = std::clamp(2 * pool.threads(), 1, std::min(kMaxBands, std::max(1, H)));
  int counts[kMaxBands] = {};
  pool.run(bands, [&](int b, int) {
    counts[b] = downsampleRows(depth, p, f, max_spread, out, out_valid, H * b / bands, H * (b + 1) / bands);
  });
  int n = 0;
  for (int b = 0; b < bands; ++b) n += counts[b];
  return n;
}

namespace {

// exp(-t), t >= 0: z = -t log2(e) = n + f with n = round(z), |f| <= 1/2; 2^f = exp(f ln 2) by a
// degree-6 Taylor polynomial (truncation error < 1.3e-7 relative), 2^n put in the exponent bits.
POLYGMAP_INLINE float expNeg(float t) {
  float z = -t * 1.44269504088896341f;
  // Clamp z >= -125 (t >= 86.6: result 2^-125) as arithmetic, not a select: GCC's vectoriser
  // refuses the float select without -ffinite-math-only.
  const float big = z < -125.0f ? 1.0f : 0.0f;
  z = z + big * (-125.0f - z);
  const int n = static_cast<int>(z - 0.5f);  // truncation toward 0 of a negative value: round(z)
  const float y = (z - static_cast<float>(n)) * 0.693147180559945309f;
  float p = 1.0f / 720.0f;
  p = p * y + 1.0f / 120.0f;
  p = p * y + 1.0f / 24.0f;
  p = p * y + 1.0f / 6.0f;
  p = p * y + 0.5f;
  p = p * y + 1.0f;
  p = p * y + 1.0f;
  const float scale = std::bit_cast<float>(static_cast<int32_t>((n + 127) << 23));
  return p * scale;
}

// exp(-s) for 0 <= s <= kSeriesMax by its Taylor series to degree 8: truncation below
// 0.5^9 / 9! = 5.4e-9 (9e-9 relative at s = 0.5), so it agrees with expNeg to float rounding;
// 8 FMAs instead of expNeg's range reduction, conversions and polynomial.
constexpr float kSeriesMax = 0.5f;
POLYGMAP_INLINE float expNegSeries(float s) {
  float p = 1.0f / 40320.0f;
  p = p * s - 1.0f / 5040.0f;
  p = p * s + 1.0f / 720.0f;
  p = p * s - 1.0f / 120.0f;
  p = p * s + 1.0f / 24.0f;
  p = p * s - 1.0f / 6.0f;
  p = p * s + 0.5f;
  p = p * s - 1.0f;
  return p * s + 1.0f;
}

// Flux across one image edge: c(d) d m, with m = 1 when both pixels are valid, else 0.
template <bool Exp>
POLYGMAP_INLINE float flux(float d, float inv_k2, float m) {
  const float s = d * d * inv_k2;
  const float c = Exp ? expNeg(s) : 1.0f / (1.0f + s);
  return c * d * m;
}

// out[x] = flux(b[x] - a[x], ma[x] mb[x]) for x < n. For the exp conductance, in chunks: where
// every edge of a chunk has s = (d/kappa)^2 <= kSeriesMax (inside a surface: the usual case), the
// series; elsewhere (a step, a riser) the full expNeg. With m in {0, 1}, c(d m) d m = c(d) d m.
constexpr int kChunk = 64;
template <bool Exp>
POLYGMAP_INLINE void fluxRun(const float* __restrict a, const float* __restrict b, const float* __restrict ma,
                             const float* __restrict mb, int n, float inv_k2, float* __restrict out) {
  if constexpr (!Exp) {
    for (int x = 0; x < n; ++x) out[x] = flux<false>(b[x] - a[x], inv_k2, ma[x] * mb[x]);
  } else {
    // s >= 0, so comparing its bits as unsigned integers orders it (an integer max vectorises).
    // Fixed-size chunks (fully vectorised, no epilogue); the last one overlaps its neighbour
    // (recomputes a few outputs from the same inputs).
    const uint32_t series_max = std::bit_cast<uint32_t>(kSeriesMax);
    if (n < kChunk) {
      for (int x = 0; x < n; ++x) out[x] = flux<true>(b[x] - a[x], inv_k2, ma[x] * mb[x]);
      return;
    }
    for (int x0 = 0; x0 < n; x0 += kChunk) {
      x0 = std::min(x0, n - kChunk);
      uint32_t smax = 0;
      for (int i = 0; i < kChunk; ++i) {
        const int x = x0 + i;
        const float d = (b[x] - a[x]) * (ma[x] * mb[x]);
        smax = std::max(smax, std::bit_cast<uint32_t>(d * d * inv_k2));
      }
      if (smax <= series_max) {
        for (int i = 0; i < kChunk; ++i) {
          const int x = x0 + i;
          const float d = (b[x] - a[x]) * (ma[x] * mb[x]);
          out[x] = expNegSeries(d * d * inv_k2) * d;
        }
      } else {
        for (int i = 0; i < kChunk; ++i) {
          const int x = x0 + i;
          out[x] = flux<true>(b[x] - a[x], inv_k2, ma[x] * mb[x]);
        }
      }
    }
  }
}

// One Jacobi iteration over rows [y0, y1) of an image (a whole image, or a band of one with its
// neighbouring rows), row by row, in place: the vertical fluxes above the current row were
// computed from the old values before that row above was updated. Row y0 - 1 (read, not
// updated) exists unless `top` (the image's top border: no flux across it), row y1 unless `bottom`.
template <bool Exp>
POLYGMAP_INLINE void iterateBody(float* __restrict img, size_t istride, const float* __restrict msk, size_t mstride,
                                 int W, int y0, int y1, bool top, bool bottom, float inv_k2, float lambda,
                                 float* __restrict fe, float* __restrict fs, float* __restrict fn) {
  if (top) {
    std::fill(fn, fn + W, 0.0f);
  } else {  // the flux the row above would have passed down, from the old values of both
    fluxRun<Exp>(img + (y0 - 1) * istride, img + y0 * istride, msk + (y0 - 1) * mstride, msk + y0 * mstride, W, inv_k2, fn);
  }
  fe[0] = 0.0f;
  fe[W] = 0.0f;
  for (int y = y0; y < y1; ++y) {
    float* __restrict row = img + y * istride;
    const float* __restrict m = msk + y * mstride;
    if (y + 1 < y1 || !bottom) {
      fluxRun<Exp>(row, img + (y + 1) * istride, m, msk + (y + 1) * mstride, W, inv_k2, fs);
    } else {
      std::fill(fs, fs + W, 0.0f);
    }
    fluxRun<Exp>(row, row + 1, m, m + 1, W - 1, inv_k2, fe + 1);
    for (int x = 0; x < W; ++x) row[x] += lambda * ((fe[x + 1] - fe[x]) + (fs[x] - fn[x]));
    std::swap(fs, fn);
  }
}

POLYGMAP_KERNEL_CLONES void iterateExp(float* img, size_t istride, const float* msk, size_t mstride, int W, int y0,
                                       int y1, bool top, bool bottom, float inv_k2, float lambda, float* fe, float* fs,
                                       float* fn) {
  iterateBody<true>(img, istride, msk, mstride, W, y0, y1, top, bottom, inv_k2, lambda, fe, fs, fn);
}

POLYGMAP_KERNEL_CLONES void iterateRational(float* img, size_t istride, const float* msk, size_t mstride, int W,
                                            int y0, int y1, bool top, bool bottom, float inv_k2, float lambda,
                                            float* fe, float* fs, float* fn) {
  iterateBody<false>(img, istride, msk, mstride, W, y0, y1, top, bottom, inv_k2, lambda, fe, fs, fn);
}

}  // namespace

float fastExpNeg(float t) { return expNeg(t); }
float seriesExpNeg(float s) { return expNegSeries(s); }

AnisotropicDiffusion::AnisotropicDiffusion(const DiffusionParams& p) : params_(p) {
  if (!(p.gamma > 0.0 && p.gamma <= 0.25)) {
    throw InputError("perception.diffusion.gamma: " + std::to_string(p.gamma) +
                     " outside (0, 0.25]: the explicit 4-neighbour scheme is unstable above 0.25");
  }
  if (!(p.kappa > 0.0 && p.kappa_unit > 0.0 && std::isfinite(p.kappaMetres()))) {
    throw InputError("perception.diffusion.kappa: must be positive (got " + std::to_string(p.kappa) + " x " +
                     std::to_string(p.kappa_unit) + " m)");
  }
  if (p.num_iter < 0) throw InputError("perception.diffusion.num_iter: must be >= 0");
  if (p.conductance == "exp") {
    exp_conductance_ = true;
  } else if (p.conductance == "rational") {
    exp_conductance_ = false;
  } else {
    throw InputError("perception.diffusion.conductance: '" + p.conductance + "' is not one of {exp, rational}");
  }
}

void AnisotropicDiffusion::apply(cv::Mat1f& depth, const cv::Mat1b& valid, int num_iter) {
  if (depth.size() != valid.size()) throw InputError("AnisotropicDiffusion: depth and mask sizes differ");
  const int W = depth.cols;
  const int H = depth.rows;
  mask_.create(H, W);
  for (int y = 0; y < H; ++y) {
    float* d = depth.ptr<float>(y);
    float* m = mask_.ptr<float>(y);
    const uint8_t* v = valid.ptr<uint8_t>(y);
    for (int x = 0; x < W; ++x) {
      m[x] = v[x] ? 1.0f : 0.0f;
      d[x] = v[x] ? d[x] : 0.0f;  // NaN would poison the masked products (NaN * 0 = NaN)
    }
  }
  if (num_iter <= 0 || W == 0 || H == 0) return;
  flux_e_.resize(W + 1);
  flux_s_.resize(W);
  flux_n_.resize(W);
  const double k = params_.kappaMetres();
  const float inv_k2 = static_cast<float>(1.0 / (k * k));
  const float lambda = static_cast<float>(params_.gamma);
  const size_t istride = depth.step1();
  const size_t mstride = mask_.step1();
  for (int it = 0; it < num_iter; ++it) {
    if (exp_conductance_) {
      iterateExp(depth.ptr<float>(), istride, mask_.ptr<float>(), mstride, W, 0, H, true, true, inv_k2, lambda,
                 flux_e_.data(), flux_s_.data(), flux_n_.data());
    } else {
      iterateRational(depth.ptr<float>(), istride, mask_.ptr<float>(), mstride, W, 0, H, true, true, inv_k2, lambda,
                      flux_e_.data(), flux_s_.data(), flux_n_.data());
    }
  }
}

void AnisotropicDiffusion::apply(cv::Mat1f& depth, const cv::Mat1b& valid, int num_iter, WorkerPool& pool) {
  const int H = depth.rows, W = depth.cols;
  const int bands = std::min(pool.threads(), H / std::max(1, 4 * num_iter));
  if (bands < 2 || num_iter <= 0) return apply(depth, valid, num_iter);
  if (depth.size() != valid.size()) throw InputError("AnisotropicDiffusion: depth and mask sizes differ");
  // Bands of rows, each iterated on its own copy with num_iter rows of its neighbours on either
  // side: a pixel's value after t iterations depends on the rows within t of it only, so each
  // iteration the band computes one row less at each inner end (a trapezoid), and after num_iter
  // its own rows are exactly those of the whole image's iterations: the same operations on the
  // same values, bit for bit. No band waits for another.
  out_.create(H, W);
  if (band_.size() < static_cast<size_t>(bands)) band_.resize(static_cast<size_t>(bands));
  const double k = params_.kappaMetres();
  const float inv_k2 = static_cast<float>(1.0 / (k * k));
  const float lambda = static_cast<float>(params_.gamma);
  pool.run(bands, [&](int b, int) {
    Band& s = band_[static_cast<size_t>(b)];
    const int c0 = H * b / bands, c1 = H * (b + 1) / bands;  // the band's own rows
    const int e0 = std::max(0, c0 - num_iter), e1 = std::min(H, c1 + num_iter);
    const int rows = e1 - e0;
    const size_t stride = static_cast<size_t>(W);
    s.img.resize(static_cast<size_t>(rows) * stride);
    s.mask.resize(s.img.size());
    s.fe.resize(stride + 1), s.fs.resize(stride), s.fn.resize(stride);
    for (int y = 0; y < rows; ++y) {  // as apply(): invalid pixels 0 and masked out
      const float* d = depth.ptr<float>(e0 + y);
      const uint8_t* v = valid.ptr<uint8_t>(e0 + y);
      float* o = s.img.data() + y * stride;
      float* m = s.mask.data() + y * stride;
      for (int x = 0; x < W; ++x) {
        m[x] = v[x] ? 1.0f : 0.0f;
        o[x] = v[x] ? d[x] : 0.0f;
      }
    }
    const bool top = e0 == 0, bottom = e1 == H;
    for (int it = 1; it <= num_iter; ++it) {
      // Rows still exact after this iteration: one fewer at each end that is not the image's.
      const int y0 = top ? 0 : it, y1 = bottom ? rows : rows - it;
      if (exp_conductance_) {
        iterateExp(s.img.data(), stride, s.mask.data(), stride, W, y0, y1, y0 == 0 && top, y1 == rows && bottom,
                   inv_k2, lambda, s.fe.data(), s.fs.data(), s.fn.data());
      } else {
        iterateRational(s.img.data(), stride, s.mask.data(), stride, W, y0, y1, y0 == 0 && top, y1 == rows && bottom,
                        inv_k2, lambda, s.fe.data(), s.fs.data(), s.fn.data());
      }
    }
    for (int y = c0; y < c1; ++y) std::copy_n(s.img.data() + (y - e0) * stride, W, out_.ptr<float>(y));
  });
  cv::swap(depth, out_);  // (headers swapped: no copy, no allocation)
}

}  // namespace polygmap::perception
