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
    const float* z0 = depth.ptr<float>(v);
    const float* z1 = depth.ptr<float>(v + 1 < H ? v + 1 : v);
    const uint8_t* m0 = valid.ptr<uint8_t>(v);
    const uint8_t* m1 = valid.ptr<uint8_t>(v + 1 < H ? v + 1 : v);
    float* n = normals.ptr<float>(v);
    uint8_t* nv = normal_valid.ptr<uint8_t>(v);
    const float ry0 = (static_cast<float>(v) - cy) * ify;
    const float ry1 = (static_cast<float>(v + 1) - cy) * ify;
    for (int u = 0; u < W; ++u) {
      const bool ok = v + 1 < H && u + 1 < W && m0[u] && m0[u + 1] && m1[u];
      if (!ok) {
        n[3 * u] = n[3 * u + 1] = n[3 * u + 2] = 0.0f;
        nv[u] = 0;
        continue;
      }
      const float rx0 = (static_cast<float>(u) - cx) * ifx;
      const float rx1 = (static_cast<float>(u + 1) - cx) * ifx;
      // P(u,v), P(u+1,v), P(u,v+1).
      const float px = rx0 * z0[u], py = ry0 * z0[u], pz = z0[u];
      const float ax = rx1 * z0[u + 1] - px, ay = ry0 * z0[u + 1] - py, az = z0[u + 1] - pz;
      const float bx = rx0 * z1[u] - px, by = ry1 * z1[u] - py, bz = z1[u] - pz;
      float nx = ay * bz - az * by;
      float ny = az * bx - ax * bz;
      float nz = ax * by - ay * bx;
      const float len2 = nx * nx + ny * ny + nz * nz;
      if (!(len2 > 0.0f)) {
        n[3 * u] = n[3 * u + 1] = n[3 * u + 2] = 0.0f;
        nv[u] = 0;
        continue;
      }
      // Towards the camera: the camera sits at the origin, so n . P must be negative.
      const float s = (nx * px + ny * py + nz * pz > 0.0f ? -1.0f : 1.0f) / std::sqrt(len2);
      n[3 * u] = nx * s;
      n[3 * u + 1] = ny * s;
      n[3 * u + 2] = nz * s;
      nv[u] = 255;
      ++count;
    }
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
