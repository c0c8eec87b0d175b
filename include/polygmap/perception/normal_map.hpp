#pragma once
/// @file Per-pixel surface normals straight from a depth image and the intrinsics (paper,
/// "Polygon Map": P(u,v) back-projected, a = P(u+1,v) - P(u,v), b = P(u,v+1) - P(u,v),
/// n = a x b / |a x b|), with no intermediate point cloud.

#include <opencv2/core/mat.hpp>

#include "polygmap/core/camera.hpp"
#include "polygmap/core/worker_pool.hpp"

namespace polygmap::perception {

/// Normal map in the camera optical frame (x right, y down, z forward). Each normal is oriented
/// towards the camera (n . P(u,v) < 0). A pixel's normal is invalid (mask 0, normal 0) when it or
/// a neighbour it needs (u+1, v+1) is invalid, or it lies on the last column/row.
class NormalMap {
 public:
  /// `depth` in metres with `valid` (0/255) of the same size as `K` (else InputError).
  /// Outputs are (re)allocated only when the size changes. Returns the number of valid normals.
  static int compute(const cv::Mat1f& depth, const cv::Mat1b& valid, const CameraIntrinsics& K, cv::Mat3f& normals,
                     cv::Mat1b& normal_valid);

  /// compute() followed by toColour() in one pass, without the float normal image: the same
  /// colour and validity, bit for bit (the 8-bit image is what the contour stage needs).
  static int computeColour(const cv::Mat1f& depth, const cv::Mat1b& valid, const CameraIntrinsics& K,
                           cv::Mat3b& colour, cv::Mat1b& normal_valid);
  /// The same in bands of rows on the pool's threads (the same result).
  static int computeColour(const cv::Mat1f& depth, const cv::Mat1b& valid, const CameraIntrinsics& K,
                           cv::Mat3b& colour, cv::Mat1b& normal_valid, WorkerPool& pool);

  /// The normal map as an 8-bit 3-channel image, channel k = (n_k + 1) / 2 * 255 (truncated, as
  /// the reference); invalid normals (0, 0, 0) map to 127 grey.
  static void toColour(const cv::Mat3f& normals, cv::Mat3b& colour);
};

}  // namespace polygmap::perception
