#pragma once
/// @file Pinhole intrinsics of a depth camera, in the camera optical frame (x right, y down,
/// z forward; REP-103). Pixel (u, v) has its centre at integer coordinates: u = column, v = row.

#include <string>

#include <Eigen/Core>

namespace polygmap {

/// Pinhole intrinsics: image size (px), focal lengths and principal point (px). No distortion:
/// depth images are assumed rectified (the L515 and the simulator deliver them so).
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 460.0;
  double fy = 460.0;
  double cx = 319.5;
  double cy = 239.5;

  /// Back-projects pixel (u, v) with depth z (m, along the optical axis) to a 3D point
  /// in the camera optical frame: P = [(u - cx) z / fx, (v - cy) z / fy, z].
  Eigen::Vector3d backProject(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }
  /// Unit-free ray direction through pixel (u, v) with z component 1.
  Eigen::Vector3d ray(double u, double v) const { return {(u - cx) / fx, (v - cy) / fy, 1.0}; }
  /// Projects a point in the optical frame to pixel coordinates (undefined for z <= 0).
  Eigen::Vector2d project(const Eigen::Vector3d& p) const { return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy}; }

  /// Intrinsics of the same camera resampled by `scale` (0.5: 640x480 -> 320x240), with the
  /// pixel-centre convention kept: c' = (c + 0.5) s - 0.5.
  CameraIntrinsics scaled(double scale) const;

  /// Horizontal field of view (rad).
  double fovX() const;
  /// Vertical field of view (rad).
  double fovY() const;

  /// Empty when usable, else a one-line reason (non-positive size or focal length, NaN, principal
  /// point outside the image).
  std::string validate() const;
};

}  // namespace polygmap
