#include "polygmap/perception/normal_map.hpp"

#include <cmath>
#include <cstdint>

#include "polygmap/core/error.hpp"

namespace polygmap::perception {

int NormalMap::compute(const cv::Mat1f& depth, const cv::Mat1b& valid, const CameraIntrinsics& K, cv::Mat3f& normals,
                       cv::Mat1b& normal_valid) {
  if (depth.cols != K.width || depth.rows != K.height || valid.size() != depth.size()) {
    throw InputError("NormalMap: depth " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                     " does not match the intrinsics " + std::to_string(K.width) + "x" + std::to_string(K.height));
  }
  const int W = depth.cols;
  const int H = depth.rows;
  normals.create(H, W);
  normal_valid.create(H, W);
  const float ifx = static_cast<float>(1.0 / K.fx);
  const float ify = static_cast<float>(1.0 / K.fy);
  const float cx = static_cast<float>(K.cx);
  const float cy = static_cast<float>(K.cy);
  int count = 0;
  for (int v = 0; v < H; ++v) {
    const int v1 = v + 1 < H ? v + 1 : v;
    const float* z0 = depth.ptr<float>(v);
    const float* z1 = depth.ptr<float>(v1);
    const uint8_t* m0 = valid.ptr<uint8_t>(v);
    const uint8_t* m1 = valid.ptr<uint8_t>(v1);
    float* n = normals.ptr<float>(v);
    uint8_t* nv = normal_valid.ptr<uint8_t>(v);
    const float ry0 = (static_cast<float>(v) - cy) * ify;
    const float ry1 = (static_cast<float>(v1) - cy) * ify;
    const int last = v + 1 < H ? W - 1 : 0;  // the last row has no (u, v+1)
    // Branch-free so it vectorises: compute everywhere, then mask (invalid depth is finite 0
    // after the diffusion's masking, so nothing here produces NaN).
    for (int u = 0; u < last; ++u) {
      const float rx0 = (static_cast<float>(u) - cx) * ifx;
      const float rx1 = rx0 + ifx;
      const float za = z0[u], zb = z0[u + 1], zc = z1[u];
      const float px = rx0 * za, py = ry0 * za, pz = za;
      const float ax = rx1 * zb - px, ay = ry0 * zb - py, az = zb - pz;
      const float bx = rx0 * zc - px, by = ry1 * zc - py, bz = zc - pz;
      const float nx = ay * bz - az * by;
      const float ny = az * bx - ax * bz;
      const float nz = ax * by - ay * bx;
      const float len2 = nx * nx + ny * ny + nz * nz;
      const bool ok = (m0[u] & m0[u + 1] & m1[u]) != 0 && len2 > 1e-30f;
      // Towards the camera (at the origin): n . P < 0.
      const float sign = 1.0f - 2.0f * static_cast<float>(nx * px + ny * py + nz * pz > 0.0f);
      const float s = static_cast<float>(ok) * sign / std::sqrt(len2 + 1e-30f);
      n[3 * u] = nx * s;
      n[3 * u + 1] = ny * s;
      n[3 * u + 2] = nz * s;
      nv[u] = ok ? 255 : 0;
    }
    for (int u = last; u < W; ++u) {
      n[3 * u] = n[3 * u + 1] = n[3 * u + 2] = 0.0f;
      nv[u] = 0;
    }
    for (int u = 0; u < W; ++u) count += nv[u] != 0;
  }
  return count;
}

void NormalMap::toColour(const cv::Mat3f& normals, cv::Mat3b& colour) {
  colour.create(normals.rows, normals.cols);
  const int n = normals.cols * 3;
  for (int v = 0; v < normals.rows; ++v) {
    const float* in = normals.ptr<float>(v);
    uint8_t* out = colour.ptr<uint8_t>(v);
    for (int i = 0; i < n; ++i) {
      const float c = (in[i] + 1.0f) * 127.5f;  // (n + 1) / 2 * 255, in [0, 255] for |n_k| <= 1
      out[i] = static_cast<uint8_t>(c < 0.0f ? 0.0f : (c > 255.0f ? 255.0f : c));
    }
  }
}

}  // namespace polygmap::perception
