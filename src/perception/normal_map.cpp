#include "polygmap/perception/normal_map.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "polygmap/core/error.hpp"
#include "simd.hpp"

namespace polygmap::perception {

namespace {
void checkSizes(const cv::Mat1f& depth, const cv::Mat1b& valid, const CameraIntrinsics& K) {
  if (depth.cols != K.width || depth.rows != K.height || valid.size() != depth.size()) {
    throw InputError("NormalMap: depth " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                     " does not match the intrinsics " + std::to_string(K.width) + "x" + std::to_string(K.height));
  }
}

// Normals of pixels [0, n) of row v into planar arrays (nx, ny, nz; 0 where invalid) and the
// validity (0/255). Branch-free so it vectorises: compute everywhere, then mask (invalid depth
// is finite 0 after the diffusion's masking, so nothing here produces NaN).
// 1 / sqrt(x) for a normal float x > 0: the bit-level estimate then three Newton steps (relative
// error at float rounding, ~1e-7). std::sqrt would keep the loop scalar: with errno semantics
// (GCC's default) it branches to the library call for negative arguments.
inline float rsqrtPositive(float x) {
  float y = std::bit_cast<float>(static_cast<int32_t>(0x5f375a86 - (std::bit_cast<int32_t>(x) >> 1)));
  const float hx = 0.5f * x;
  y = y * (1.5f - hx * y * y);
  y = y * (1.5f - hx * y * y);
  y = y * (1.5f - hx * y * y);
  return y;
}

POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void normalsOfRow(const float* z0, const float* z1, const uint8_t* m0, const uint8_t* m1, int n, float u0,
                         float ifx, float cx, float ry0, float ry1, float* __restrict ox, float* __restrict oy,
                         float* __restrict oz, uint8_t* __restrict nv) {
  for (int u = 0; u < n; ++u) {
    const float rx0 = (static_cast<float>(u) + u0 - cx) * ifx;
    const float rx1 = rx0 + ifx;
    const float za = z0[u], zb = z0[u + 1], zc = z1[u];
    const float px = rx0 * za, py = ry0 * za, pz = za;
    const float ax = rx1 * zb - px, ay = ry0 * zb - py, az = zb - pz;
    const float bx = rx0 * zc - px, by = ry1 * zc - py, bz = zc - pz;
    const float nx = ay * bz - az * by;
    const float ny = az * bx - ax * bz;
    const float nz = ax * by - ay * bx;
    const float len2 = nx * nx + ny * ny + nz * nz;
    // Selects as arithmetic (no control flow, so the loop vectorises): ok = all three valid and
    // a non-degenerate cross product.
    const float okf = static_cast<float>((m0[u] & m0[u + 1] & m1[u]) != 0) * (len2 > 1e-30f ? 1.0f : 0.0f);
    // Towards the camera (at the origin): n . P < 0.
    const float sign = nx * px + ny * py + nz * pz > 0.0f ? -1.0f : 1.0f;
    const float s = okf * sign * rsqrtPositive(len2 + 1e-30f);
    ox[u] = nx * s;
    oy[u] = ny * s;
    oz[u] = nz * s;
    nv[u] = static_cast<uint8_t>(255.0f * okf);
  }
}

// (n + 1) / 2 * 255 truncated and clamped to [0, 255] (as the reference). Truncating first and
// clamping the integer gives the same byte as clamping the float first, and integer min/max
// vectorise (float selects do not without -ffinite-math-only). |n| <= 1 here, so c is small.
inline uint8_t toByte(float n) {
  const int c = static_cast<int>((n + 1.0f) * 127.5f);
  return static_cast<uint8_t>(std::min(255, std::max(0, c)));
}

// Planar float normals -> interleaved 8-bit colour (see toColour).
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void coloursOfChunk(const float* __restrict x, const float* __restrict y,
                                                             const float* __restrict z, int n, uint8_t* __restrict out) {
  alignas(64) uint8_t bx[128], by[128], bz[128];
  for (int i = 0; i < n; ++i) {
    bx[i] = toByte(x[i]);
    by[i] = toByte(y[i]);
    bz[i] = toByte(z[i]);
  }
  for (int i = 0; i < n; ++i) {
    out[3 * i] = bx[i];
    out[3 * i + 1] = by[i];
    out[3 * i + 2] = bz[i];
  }
}

// Runs the row kernel over the image in chunks and hands each chunk to `store`.
template <typename Store>
int forEachNormalChunk(const cv::Mat1f& depth, const cv::Mat1b& valid, const CameraIntrinsics& K,
                       cv::Mat1b& normal_valid, Store store, int row0 = 0, int row1 = -1) {
  const int W = depth.cols;
  const int H = depth.rows;
  if (row1 < 0) row1 = H;
  normal_valid.create(H, W);
  const float ifx = static_cast<float>(1.0 / K.fx);
  const float ify = static_cast<float>(1.0 / K.fy);
  const float cx = static_cast<float>(K.cx);
  const float cy = static_cast<float>(K.cy);
  constexpr int kChunk = 128;
  alignas(64) float nx[kChunk], ny[kChunk], nz[kChunk];
  int count = 0;
  for (int v = row0; v < row1; ++v) {
    const int v1 = v + 1 < H ? v + 1 : v;
    const float* z0 = depth.ptr<float>(v);
    const float* z1 = depth.ptr<float>(v1);
    const uint8_t* m0 = valid.ptr<uint8_t>(v);
    const uint8_t* m1 = valid.ptr<uint8_t>(v1);
    uint8_t* nv = normal_valid.ptr<uint8_t>(v);
    const float ry0 = (static_cast<float>(v) - cy) * ify;
    const float ry1 = (static_cast<float>(v1) - cy) * ify;
    const int last = v + 1 < H ? W - 1 : 0;  // the last row has no (u, v+1)
    for (int u0 = 0; u0 < last; u0 += kChunk) {
      const int n = std::min(kChunk, last - u0);
      normalsOfRow(z0 + u0, z1 + u0, m0 + u0, m1 + u0, n, static_cast<float>(u0), ifx, cx, ry0, ry1, nx, ny, nz,
                   nv + u0);
      store(v, u0, n, nx, ny, nz);
    }
    nx[0] = ny[0] = nz[0] = 0.0f;
    for (int u = last; u < W; ++u) {
      nv[u] = 0;
      store(v, u, 1, nx, ny, nz);
    }
    for (int u = 0; u < W; ++u) count += nv[u] != 0;
  }
  return count;
}
}  // namespace

int NormalMap::compute(const cv::Mat1f& depth, const cv::Mat1b& valid, const CameraIntrinsics& K, cv::Mat3f& normals,
                       cv::Mat1b& normal_valid) {
  checkSizes(depth, valid, K);
  normals.create(depth.rows, depth.cols);
  return forEachNormalChunk(depth, valid, K, normal_valid,
                            [&](int v, int u0, int n, const float* x, const float* y, const float* z) {
                              float* o = normals.ptr<float>(v) + 3 * u0;
                              for (int i = 0; i < n; ++i) o[3 * i] = x[i], o[3 * i + 1] = y[i], o[3 * i + 2] = z[i];
                            });
}

int NormalMap::computeColour(const cv::Mat1f& depth, const cv::Mat1b& valid, const CameraIntrinsics& K,
                             cv::Mat3b& colour, cv::Mat1b& normal_valid) {
  checkSizes(depth, valid, K);
  colour.create(depth.rows, depth.cols);
  return forEachNormalChunk(depth, valid, K, normal_valid,
                            [&](int v, int u0, int n, const float* x, const float* y, const float* z) {
                              coloursOfChunk(x, y, z, n, colour.ptr<uint8_t>(v) + 3 * u0);
                            });
}

int NormalMap::computeColour(const cv::Mat1f& depth, const cv::Mat1b& valid, const CameraIntrinsics& K,
                             cv::Mat3b& colour, cv::Mat1b& normal_valid, WorkerPool& pool) {
  checkSizes(depth, valid, K);
  colour.create(depth.rows, depth.cols);
  normal_valid.create(depth.rows, depth.cols);
  // Bands of rows, each its own count (the same result in any order).
  constexpr int kMaxBands = 16;
  const int H = depth.rows;
  const int bands = std::clamp(2 * pool.threads(), 1, std::min(kMaxBands, std::max(1, H)));
  int counts[kMaxBands] = {};
  pool.run(bands, [&](int b, int) {
    counts[b] = forEachNormalChunk(
        depth, valid, K, normal_valid,
        [&](int v, int u0, int n, const float* x, const float* y, const float* z) {
          coloursOfChunk(x, y, z, n, colour.ptr<uint8_t>(v) + 3 * u0);
        },
        H * b / bands, H * (b + 1) / bands);
  });
  int total = 0;
  for (int b = 0; b < bands; ++b) total += counts[b];
  return total;
}

void NormalMap::toColour(const cv::Mat3f& normals, cv::Mat3b& colour) {
  colour.create(normals.rows, normals.cols);
  const int n = normals.cols * 3;
  for (int v = 0; v < normals.rows; ++v) {
    const float* in = normals.ptr<float>(v);
    uint8_t* out = colour.ptr<uint8_t>(v);
    for (int i = 0; i < n; ++i) {
      out[i] = toByte(in[i]);
    }
  }
}

}  // namespace polygmap::perception
