#pragma once
/// @file A metric depth frame: what a depth camera delivers, in metres along the optical axis.

#include <cstdint>
#include <string>

#include <opencv2/core/mat.hpp>

#include "polygmap/core/time.hpp"

namespace polygmap {

/// Depth in metres (z along the camera optical axis, not ray length), one float per pixel, row
/// major (row = v, column = u). The validity rule: a pixel is valid when it is finite and lies in
/// [min_range, max_range]; 0 and NaN mean "no data".
struct DepthImage {
  Timestamp stamp = 0.0;
  cv::Mat1f depth;  ///< metres; 0 or NaN = no data

  /// Image size, px: width = columns (u), height = rows (v); empty() = no image.
  int width() const { return depth.cols; }
  int height() const { return depth.rows; }
  bool empty() const { return depth.empty(); }

  /// The validity rule, for one value.
  static bool isValid(float z, float min_range, float max_range) {
    return z >= min_range && z <= max_range;  // false for NaN (comparisons with NaN are false)
  }

  /// Number of valid pixels under the rule.
  int countValid(float min_range, float max_range) const;

  /// From a uint16 image in millimetres (0 = no data): the TUM/RealSense storage format.
  /// `scale` converts a raw unit to metres (0.001 for mm, 0.0002 for TUM's value/5000).
  static DepthImage fromRaw16(const cv::Mat& raw, double scale, Timestamp stamp = 0.0);
  /// To uint16 in units of `scale` metres, rounded; invalid or out-of-range pixels become 0.
  cv::Mat toRaw16(double scale) const;
};

}  // namespace polygmap
