#include "polygmap/core/depth_image.hpp"

#include <cmath>

#include "polygmap/core/error.hpp"

namespace polygmap {

int DepthImage::countValid(float min_range, float max_range) const {
  int n = 0;
  for (int v = 0; v < depth.rows; ++v) {
    const float* row = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u) n += isValid(row[u], min_range, max_range) ? 1 : 0;
  }
  return n;
}

DepthImage DepthImage::fromRaw16(const cv::Mat& raw, double scale, Timestamp stamp) {
  if (raw.type() != CV_16UC1) {
    throw InputError("depth image must be 16-bit single-channel (got OpenCV type " + std::to_string(raw.type()) + ")");
  }
  DepthImage img;
  img.stamp = stamp;
  raw.convertTo(img.depth, CV_32F, scale);  // 0 stays 0 (= no data)
  return img;
}

cv::Mat DepthImage::toRaw16(double scale) const {
  cv::Mat out(depth.rows, depth.cols, CV_16UC1);
  for (int v = 0; v < depth.rows; ++v) {
    const float* in = depth.ptr<float>(v);
    auto* o = out.ptr<uint16_t>(v);
    for (int u = 0; u < depth.cols; ++u) {
      const double q = std::isfinite(in[u]) && in[u] > 0 ? std::round(in[u] / scale) : 0.0;
      o[u] = q > 65535.0 ? 0 : static_cast<uint16_t>(q);
    }
  }
  return out;
}

}  // namespace polygmap
