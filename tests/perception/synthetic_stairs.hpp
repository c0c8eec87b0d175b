#pragma once
// Analytic test scenes for the perception stage: a box staircase on a floor, ray cast exactly
// from a known camera pose, plus the depth sensor's noise (sigma = a + b z^2, quantisation) —
// the ground truth the accuracy tests compare against until simulated frames are available.

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/camera.hpp"
#include "polygmap/core/depth_image.hpp"
#include "polygmap/core/pose.hpp"

namespace polygmap::testing {

/// A straight staircase along world +x: step i (0-based) is the box x in [x0 + i run, x_end],
/// y in [-width/2, width/2], z in [0, (i+1) rise]; the floor is z = 0 everywhere.
struct BoxStairs {
  int steps = 4;
  double rise = 0.15;
  double run = 0.28;
  double width = 1.0;
  double x0 = 0.55;
  double top_extra = 0.6;  ///< the top step extends this far beyond its run

  double xEnd() const { return x0 + steps * run + top_extra; }
  /// Walkable surface k: 0 = floor, 1..steps = tread k (top of step k-1).
  double height(int k) const { return k * rise; }
  /// xy extent of tread k >= 1 (the part not covered by the next step).
  void treadExtent(int k, double& xmin, double& xmax, double& ymin, double& ymax) const {
    xmin = x0 + (k - 1) * run;
    xmax = (k == steps) ? xEnd() : x0 + k * run;
    ymin = -0.5 * width;
    ymax = 0.5 * width;
  }
  /// Which walkable surface (0 floor, k tread, -1 riser/side) a world point on the scene is on.
  int surfaceAt(const Eigen::Vector3d& p, double tol = 1e-6) const {
    if (std::abs(p.z()) < tol) return 0;
    for (int k = 1; k <= steps; ++k) {
      double x1, x2, y1, y2;
      treadExtent(k, x1, x2, y1, y2);
      if (std::abs(p.z() - height(k)) < tol && p.x() >= x1 - tol && p.x() <= x2 + tol && p.y() >= y1 - tol &&
          p.y() <= y2 + tol)
        return k;
    }
    return -1;
  }

  /// Nearest hit of the ray o + t d (t > 0): returns t or +inf.
  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double best = std::numeric_limits<double>::infinity();
    if (d.z() < -1e-12) best = -o.z() / d.z();  // floor
    const double y1 = -0.5 * width, y2 = 0.5 * width;
    for (int i = 0; i < steps; ++i) {
      const double lo[3] = {x0 + i * run, y1, 0.0};
      const double hi[3] = {xEnd(), y2, (i + 1) * rise};
      double tmin = 0.0, tmax = best;
      bool hit = true;
      for (int a = 0; a < 3 && hit; ++a) {
        if (std::abs(d[a]) < 1e-15) {
          if (o[a] < lo[a] || o[a] > hi[a]) hit = false;
          continue;
        }
        double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        tmin = std::max(tmin, ta);
        tmax = std::min(tmax, tb);
        if (tmin > tmax) hit = false;
      }
      if (hit && tmin > 1e-9 && tmin < best) best = tmin;
    }
    return best;
  }
};

/// Pose of a camera optical frame at `position`, looking along world +x rotated by `yaw`,
/// pitched down by `pitch_deg` (x right, y down, z forward).
inline Pose lookingDown(const Eigen::Vector3d& position, double pitch_deg, double yaw = 0.0) {
  const double th = pitch_deg * M_PI / 180.0, c = std::cos(th), s = std::sin(th);
  Eigen::Matrix3d R;
  const Eigen::Vector3d z(c, 0.0, -s), x(0.0, -1.0, 0.0);
  const Eigen::Vector3d y = z.cross(x);
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return Pose(Rz * R, position);
}

struct NoiseModel {
  bool enabled = true;
  double sigma_a = 0.001;
  double sigma_b = 0.0012;
  double quantization = 0.001;
  double dropout = 0.0;  ///< chance that a pixel returns 0
};

/// Ray casts any scene with `double cast(origin, direction)` (the first hit's ray parameter, inf
/// when none) into a metric depth frame (depth along the optical axis), with `noise`.
template <typename Scene>
inline DepthImage renderCast(const Scene& scene, const CameraIntrinsics& K, const Pose& T_world_cam, const NoiseModel& noise,
                             unsigned seed, double max_range) {
  DepthImage img;
  img.depth.create(K.height, K.width);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Eigen::Matrix3d R = T_world_cam.R();
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const double t = scene.cast(T_world_cam.translation, R * K.ray(u, v));  // ray z = 1: t is the depth
      double z = std::isfinite(t) && t <= max_range ? t : 0.0;
      if (z > 0.0 && noise.enabled) {
        z += (noise.sigma_a + noise.sigma_b * z * z) * g(rng);
        if (noise.quantization > 0) z = std::round(z / noise.quantization) * noise.quantization;
        if (noise.dropout > 0 && uni(rng) < noise.dropout) z = 0.0;
      }
      img.depth(v, u) = static_cast<float>(z);
    }
  }
  return img;
}

/// Ray casts the stairs into a metric depth frame (depth along the optical axis).
inline DepthImage renderStairs(const BoxStairs& s, const CameraIntrinsics& K, const Pose& T_world_cam,
                               const NoiseModel& noise, unsigned seed, double max_range = 4.0) {
  return renderCast(s, K, T_world_cam, noise, seed, max_range);
}

/// The camera of the benches' and kernel tests' standard frame: 1.2 m up, pitched 50 deg down.
inline Pose tenStepsCamera() { return lookingDown({0.0, 0.0, 1.2}, 50.0); }

/// Their standard frame: a 10-step BoxStairs from tenStepsCamera(), default noise, seed 1.
inline DepthImage tenStepsFrame(const CameraIntrinsics& K = CameraIntrinsics{}) {
  BoxStairs s;
  s.steps = 10;
  return renderStairs(s, K, tenStepsCamera(), NoiseModel{}, 1);
}

/// Points of walkable surface k visible from the camera, on a `step` m grid over its extent
/// (the floor: over [xmin, xmax] x [ymin, ymax] outside the staircase). `total` counts all grid
/// points of the surface (visible or not).
inline std::vector<Eigen::Vector3d> visibleSurfacePoints(const BoxStairs& s, int k, const CameraIntrinsics& K,
                                                         const Pose& T, double step, int& total,
                                                         double fx1 = -1.0, double fx2 = 4.0, double fy1 = -2.0,
                                                         double fy2 = 2.0) {
  double x1, x2, y1, y2;
  if (k == 0) {
    x1 = fx1, x2 = fx2, y1 = fy1, y2 = fy2;
  } else {
    s.treadExtent(k, x1, x2, y1, y2);
  }
  std::vector<Eigen::Vector3d> out;
  total = 0;
  const Pose Tinv = T.inverse();
  const Eigen::Matrix3d R = T.R();
  for (double x = x1 + 0.5 * step; x < x2; x += step) {
    for (double y = y1 + 0.5 * step; y < y2; y += step) {
      const Eigen::Vector3d p(x, y, s.height(k));
      if (k == 0 && s.surfaceAt(p) != 0) continue;
      if (k == 0 && x >= s.x0 && std::abs(y) <= 0.5 * s.width) continue;  // under the stairs
      ++total;
      const Eigen::Vector3d pc = Tinv * p;
      if (pc.z() <= 0.05) continue;
      const Eigen::Vector2d px = K.project(pc);
      if (px.x() < 0 || px.y() < 0 || px.x() > K.width - 1 || px.y() > K.height - 1) continue;
      const double t = s.cast(T.translation, R * (pc / pc.z()));
      if (std::abs(t - pc.z()) > 1e-4) continue;  // occluded
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace polygmap::testing
