#include "polygmap/perception/self_filter.hpp"

#include <algorithm>
#include <cmath>

#include "polygmap/core/error.hpp"

namespace polygmap::perception {

BodyShape legShapeInCamera(const HumanoidKinematics& kinematics, const LegJointVector& q, const Pose& T_base_camera,
                           double margin, double sole_clearance) {
  const HumanoidDimensions& d = kinematics.dimensions();
  const Pose T_cam_base = T_base_camera.inverse();
  BodyShape shape;
  for (Side s : {Side::Left, Side::Right}) {
    const LegFrames f = kinematics.legFrames(s, q.segment<kJointsPerLeg>(kJointsPerLeg * static_cast<int>(s)));
    // Each link extends from its origin along its own -z (LegFrames).
    shape.capsules.push_back({T_cam_base * f.thigh.translation, T_cam_base * (f.thigh * Eigen::Vector3d(0, 0, -d.thigh)),
                              d.body.thigh_radius + margin});
    shape.capsules.push_back({T_cam_base * f.shank.translation, T_cam_base * (f.shank * Eigen::Vector3d(0, 0, -d.shank)),
                              d.body.shank_radius + margin});
    BodyBox foot;
    foot.T_cam_part = T_cam_base * f.sole;
    foot.lo = Eigen::Vector3d(-d.foot.ankleToHeel() - margin, -0.5 * d.foot.width - margin, sole_clearance);
    foot.hi = Eigen::Vector3d(d.foot.ankle_to_toe + margin, 0.5 * d.foot.width + margin, d.body.foot_top + margin);
    shape.boxes.push_back(foot);
  }
  return shape;
}

SelfFilter::SelfFilter(const CameraIntrinsics& intrinsics, float min_range, float max_range)
    : K_(intrinsics), min_range_(min_range), max_range_(max_range) {
  const std::string why = K_.validate();
  if (!why.empty()) throw InputError("self-filter: camera intrinsics: " + why);
  if (!(min_range > 0.0f && min_range < max_range)) throw InputError("self-filter: the depth range must be 0 < min < max");
}

cv::Rect SelfFilter::projectedRect(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
  if (!(hi.z() >= min_range_)) return {};
  // x/z and y/z over a box with z > 0 take their extremes at its corners.
  const double z0 = std::max(lo.z(), static_cast<double>(min_range_)), z1 = hi.z();
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (double z : {z0, z1}) {
    for (double x : {lo.x(), hi.x()}) {
      const double u = K_.fx * x / z + K_.cx;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
    }
    for (double y : {lo.y(), hi.y()}) {
      const double v = K_.fy * y / z + K_.cy;
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
  }
  // Pixel centres at integers: pixel u covers [u - 0.5, u + 0.5).
  const int u0 = static_cast<int>(std::max(0.0, std::floor(umin)));
  const int v0 = static_cast<int>(std::max(0.0, std::floor(vmin)));
  const int u1 = static_cast<int>(std::min<double>(K_.width, std::ceil(umax) + 1));
  const int v1 = static_cast<int>(std::min<double>(K_.height, std::ceil(vmax) + 1));
  if (u1 <= u0 || v1 <= v0) return {};
  return {u0, v0, u1 - u0, v1 - v0};
}

int SelfFilter::apply(cv::Mat1f& depth, const BodyShape& body) const {
  if (depth.cols != K_.width || depth.rows != K_.height) {
    throw InputError("self-filter: depth frame is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                     ", the camera " + std::to_string(K_.width) + "x" + std::to_string(K_.height));
  }
  int removed = 0;
  const double ifx = 1.0 / K_.fx, ify = 1.0 / K_.fy;
  // Calls `inside(p)` for every valid pixel of `rect`; removes those inside.
  auto sweep = [&](const cv::Rect& rect, auto&& inside) {
    for (int v = rect.y; v < rect.y + rect.height; ++v) {
      float* row = depth[v];
      const double ry = (v - K_.cy) * ify;
      for (int u = rect.x; u < rect.x + rect.width; ++u) {
        const float z = row[u];
        if (!(z >= min_range_ && z <= max_range_)) continue;
        const Eigen::Vector3d p((u - K_.cx) * ifx * z, ry * z, z);
        if (inside(p)) {
          row[u] = 0.0f;
          ++removed;
        }
      }
    }
  };
  for (const BodyCapsule& c : body.capsules) {
    if (!(c.radius > 0.0) || !c.a.allFinite() || !c.b.allFinite()) continue;
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(c.radius);
    const Eigen::Vector3d ab = c.b - c.a;
    const double len2 = ab.squaredNorm(), r2 = c.radius * c.radius;
    sweep(projectedRect(c.a.cwiseMin(c.b) - r, c.a.cwiseMax(c.b) + r), [&](const Eigen::Vector3d& p) {
      const double t = len2 > 0.0 ? std::clamp((p - c.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      return (p - (c.a + t * ab)).squaredNorm() <= r2;
    });
  }
  for (const BodyBox& b : body.boxes) {
    if (!(b.lo.array() < b.hi.array()).all() || !b.T_cam_part.translation.allFinite()) continue;
    const Eigen::Matrix3d R = b.T_cam_part.R();
    const Eigen::Vector3d& t = b.T_cam_part.translation;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner((k & 1) ? b.hi.x() : b.lo.x(), (k & 2) ? b.hi.y() : b.lo.y(), (k & 4) ? b.hi.z() : b.lo.z());
      const Eigen::Vector3d pc = R * corner + t;
      lo = lo.cwiseMin(pc);
      hi = hi.cwiseMax(pc);
    }
    const Eigen::Matrix3d Rt = R.transpose();
    sweep(projectedRect(lo, hi), [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d l = Rt * (p - t);
      return (l.array() >= b.lo.array()).all() && (l.array() <= b.hi.array()).all();
    });
  }
  return removed;
}

}  // namespace polygmap::perception
