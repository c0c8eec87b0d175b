#include "sim/judge.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace polygmap::sim {

SolidChecker::SolidChecker(const Scene& scene) : scene_(scene) {
  z_top_ = 0.0;
  for (const auto& b : scene.boxes) z_top_ = std::max(z_top_, b.pose.translation.z() + b.half_size.norm());
  for (const auto& p : scene.prisms) z_top_ = std::max(z_top_, p.z_top);
}

double SolidChecker::depth(const Eigen::Vector3d& p, const std::string** name) const {
  double best = -1.0;
  for (const auto& b : scene_.boxes) {
    const Eigen::Vector3d l = b.pose.rotation.conjugate() * (p - b.pose.translation);
    const Eigen::Vector3d d = b.half_size - l.cwiseAbs();
    const double dd = d.minCoeff();
    if (dd > best) {
      best = dd;
      if (name) *name = &b.name;
    }
  }
  for (const auto& pr : scene_.prisms) {
    double dd = std::min(p.z() - pr.z_bottom, pr.z_top - p.z());
    const size_t n = pr.footprint.size();
    for (size_t i = 0; i < n && dd > best; ++i) {
      const Eigen::Vector2d a = pr.footprint[i], e = pr.footprint[(i + 1) % n] - a;
      const Eigen::Vector2d w = p.head<2>() - a;
      dd = std::min(dd, (e.x() * w.y() - e.y() * w.x()) / e.norm());  // CCW: inside = left
    }
    if (dd > best) {
      best = dd;
      if (name) *name = &pr.name;
    }
  }
  return best;
}

std::optional<std::pair<double, int>> SolidChecker::top(const Eigen::Vector2d& xy) const {
  const Eigen::Vector3d o(xy.x(), xy.y(), z_top_ + 1.0);
  const auto hit = raycast(scene_, o, Eigen::Vector3d(0, 0, -1));
  if (!hit) return std::nullopt;
  return std::make_pair(o.z() - hit->distance, hit->surface_id);
}

std::vector<Eigen::Vector3d> soleGrid(const FootGeometry& f, int nx, int ny, double z) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const double x = -f.ankleToHeel() + f.length * i / (nx - 1);
      const double y = -0.5 * f.width + f.width * j / (ny - 1);
      pts.emplace_back(x, y, z);
    }
  }
  return pts;
}

std::vector<Eigen::Vector3d> soleCells(const FootGeometry& f, int nx, int ny) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      pts.emplace_back(-f.ankleToHeel() + f.length * (i + 0.5) / nx, -0.5 * f.width + f.width * (j + 0.5) / ny, 0.0);
    }
  }
  return pts;
}

Eigen::Vector3d soleCentre(const FootGeometry& f, const Pose& sole) {
  return sole * Eigen::Vector3d(f.ankle_to_toe - 0.5 * f.length, 0, 0);
}

std::optional<double> landingHeight(const SolidChecker& solids, const FootGeometry& f, const Pose& sole_xy) {
  double z = -std::numeric_limits<double>::infinity();
  for (const auto& g : soleGrid(f, 9, 5, 0.0)) {
    if (const auto top = solids.top((sole_xy * g).head<2>())) z = std::max(z, top->first);
  }
  if (!std::isfinite(z)) return std::nullopt;
  return z;
}

SoleSupport soleSupport(const SolidChecker& solids, const FootGeometry& f, const Pose& sole_xy, double z_land, double tolerance) {
  const auto cells = soleCells(f, std::max(2, static_cast<int>(std::lround(f.length / 0.01))),
                               std::max(2, static_cast<int>(std::lround(f.width / 0.012))));
  int supported = 0;
  for (const auto& c : cells) {
    const auto t = solids.top((sole_xy * c).head<2>());
    supported += (t && t->first >= z_land - tolerance) ? 1 : 0;
  }
  SoleSupport s;
  s.support = static_cast<double>(supported) / static_cast<double>(cells.size());
  const Pose at = Pose::fromXYZYaw(sole_xy.translation.x(), sole_xy.translation.y(), z_land, sole_xy.yaw());
  const auto centre_top = solids.top(soleCentre(f, at).head<2>());
  s.surface_id = centre_top ? centre_top->second : 0;
  return s;
}

}  // namespace polygmap::sim
