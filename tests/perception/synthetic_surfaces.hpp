#pragma once
// Analytic test scenes of surfaces that are not boxes: slabs on a floor whose top is a quadric
// height field over an axis-aligned rectangle, h(x, y) = h0 + gx dx + gy dy + qx dx^2 + qy dy^2
// (dx, dy from the rectangle's centre): a level block, a tilted tread (gx, gy), a landing
// sagging along its length (qx > 0), a cylinder-like bulge across it (qy < 0). Ray cast exactly
// (the top is a quadratic in the ray parameter, the sides vertical planes), plus the depth
// sensor's noise of synthetic_stairs.hpp; the ground truth the surface tests compare against.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/polygon.hpp"
#include "synthetic_stairs.hpp"

namespace polygmap::testing {

/// A slab standing on the floor z = 0: footprint [x0, x1] x [y0, y1], top h(x, y) (> 0 over it).
struct Slab {
  double x0 = 0.0, x1 = 1.0, y0 = -0.5, y1 = 0.5;
  double h0 = 0.15;            ///< top height at the footprint's centre, m
  double gx = 0.0, gy = 0.0;   ///< slope of the top, m/m
  double qx = 0.0, qy = 0.0;   ///< curvature terms, 1/m

  double cx() const { return 0.5 * (x0 + x1); }
  double cy() const { return 0.5 * (y0 + y1); }
  double height(double x, double y) const {
    const double dx = x - cx(), dy = y - cy();
    return h0 + gx * dx + gy * dy + qx * dx * dx + qy * dy * dy;
  }
  bool inside(double x, double y, double eps = 1e-9) const {
    return x >= x0 - eps && x <= x1 + eps && y >= y0 - eps && y <= y1 + eps;
  }

  /// Nearest hit t > 0 of the ray o + t d with the slab (top or sides), or +inf.
  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double best = std::numeric_limits<double>::infinity();
    // Top: h(o + t d) - (o.z + t d.z) = A t^2 + B t + C = 0.
    const double ox = o.x() - cx(), oy = o.y() - cy();
    const double A = qx * d.x() * d.x() + qy * d.y() * d.y();
    const double B = gx * d.x() + gy * d.y() + 2.0 * (qx * ox * d.x() + qy * oy * d.y()) - d.z();
    const double C = h0 + gx * ox + gy * oy + qx * ox * ox + qy * oy * oy - o.z();
    double roots[2];
    int nr = 0;
    if (std::abs(A) < 1e-14) {
      if (std::abs(B) > 1e-14) roots[nr++] = -C / B;
    } else {
      const double disc = B * B - 4.0 * A * C;
      if (disc >= 0.0) {
        const double s = std::sqrt(disc);
        roots[nr++] = (-B - s) / (2.0 * A);
        roots[nr++] = (-B + s) / (2.0 * A);
      }
    }
    for (int i = 0; i < nr; ++i) {
      const double t = roots[i];
      if (t > 1e-9 && t < best) {
        const Eigen::Vector3d p = o + t * d;
        if (inside(p.x(), p.y())) best = t;
      }
    }
    // Sides: the vertical planes x = x0, x1 and y = y0, y1 between the floor and the top.
    for (int axis = 0; axis < 2; ++axis) {
      const double dv = d[axis];
      if (std::abs(dv) < 1e-15) continue;
      for (const double c : axis == 0 ? std::array<double, 2>{x0, x1} : std::array<double, 2>{y0, y1}) {
        const double t = (c - o[axis]) / dv;
        if (!(t > 1e-9 && t < best)) continue;
        const Eigen::Vector3d p = o + t * d;
        const double other = p[1 - axis];
        const bool within = axis == 0 ? (other >= y0 && other <= y1) : (other >= x0 && other <= x1);
        if (within && p.z() >= 0.0 && p.z() <= height(p.x(), p.y())) best = t;
      }
    }
    return best;
  }
};

/// The floor z = 0 with slabs on it.
struct SlabScene {
  std::vector<Slab> slabs;
  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double best = d.z() < -1e-12 ? -o.z() / d.z() : std::numeric_limits<double>::infinity();
    for (const Slab& s : slabs) best = std::min(best, s.cast(o, d));
    return best;
  }
};

/// Ray casts the scene into a metric depth frame (depth along the optical axis), with noise.
inline DepthImage renderSlabs(const SlabScene& scene, const CameraIntrinsics& K, const Pose& T_world_cam,
                              const NoiseModel& noise, unsigned seed, double max_range = 4.0) {
  return renderCast(scene, K, T_world_cam, noise, seed, max_range);
}

/// Points of slab `s`'s top the camera sees, on a `step` m grid over its footprint (the ray to
/// the point reaches it first, inside the image and `max_range`).
inline std::vector<Eigen::Vector3d> visibleTop(const SlabScene& scene, const Slab& s, const CameraIntrinsics& K,
                                               const Pose& T, double step, double max_range = 4.0) {
  std::vector<Eigen::Vector3d> out;
  const Pose Tinv = T.inverse();
  const Eigen::Matrix3d R = T.R();
  for (double x = s.x0 + 0.5 * step; x < s.x1; x += step) {
    for (double y = s.y0 + 0.5 * step; y < s.y1; y += step) {
      const Eigen::Vector3d p(x, y, s.height(x, y));
      const Eigen::Vector3d pc = Tinv * p;
      if (pc.z() <= 0.05 || pc.z() > max_range) continue;
      const Eigen::Vector2d px = K.project(pc);
      if (px.x() < 0 || px.y() < 0 || px.x() > K.width - 1 || px.y() > K.height - 1) continue;
      const double t = scene.cast(T.translation, R * (pc / pc.z()));
      if (std::abs(t - pc.z()) > 1e-4) continue;  // occluded
      out.push_back(p);
    }
  }
  return out;
}

/// The fraction of `points` that lie inside (in XY) an output polygon whose plane passes within
/// `tol` of them (height along z).
inline double coveredFraction(const std::vector<Eigen::Vector3d>& points, const std::vector<Polygon3>& polys,
                              double tol) {
  if (points.empty()) return 0.0;
  std::vector<std::vector<Eigen::Vector2d>> rings;
  for (const Polygon3& P : polys) {
    std::vector<Eigen::Vector2d> r;
    for (const auto& v : P.vertices) r.emplace_back(v.x(), v.y());
    rings.push_back(std::move(r));
  }
  int covered = 0;
  for (const Eigen::Vector3d& p : points) {
    for (size_t i = 0; i < polys.size(); ++i) {
      if (std::abs(polys[i].heightAt(p.x(), p.y()) - p.z()) <= tol && pointInPolygon(rings[i], p.head<2>())) {
        ++covered;
        break;
      }
    }
  }
  return static_cast<double>(covered) / static_cast<double>(points.size());
}

}  // namespace polygmap::testing
