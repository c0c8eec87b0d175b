#pragma once
/// @file Planar polygons in 3D: what perception outputs and the map stores.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/time.hpp"

namespace polygmap {

/// A planar polygon in the world frame (z up). Vertices are counter-clockwise seen from above
/// (+z), without a repeated closing vertex. The supporting plane is n . p = offset with |n| = 1
/// and n pointing up (n.z > 0) for walkable surfaces.
struct Polygon3 {
  std::vector<Eigen::Vector3d> vertices;  ///< world frame, m, CCW from above
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;        ///< plane offset d in n . p = d, m
  double area = 0.0;          ///< area in the plane, m^2
  double inlier_ratio = 0.0;  ///< RANSAC inlier fraction of the pixels inside the polygon
  double rms_residual = 0.0;  ///< RMS point-to-plane distance of the inliers, m
  Timestamp stamp = 0.0;      ///< time of the frame it was observed in (last seen, for map polygons)
  int id = -1;                ///< surface id (ground truth, or map polygon id); -1 if none

  /// Height of the plane at (x, y) (requires normal.z != 0).
  double heightAt(double x, double y) const { return (offset - normal.x() * x - normal.y() * y) / normal.z(); }
  /// Mean vertex height (the paper's tread height).
  double meanHeight() const;
  /// Empty when usable, else the reason: fewer than 3 vertices, NaN, zero area (collinear).
  std::string validate() const;
};

/// Signed area of the polygon's projection on the xy plane (positive when CCW from above).
double signedAreaXY(const std::vector<Eigen::Vector3d>& vertices);
/// Signed area of a 2D polygon (positive when CCW).
double signedArea(const std::vector<Eigen::Vector2d>& vertices);
/// True when (x, y) is inside the 2D polygon (even-odd rule; points on an edge may go either way).
bool pointInPolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);

}  // namespace polygmap
