#include "polygmap/core/polygon.hpp"

#include <cmath>

namespace polygmap {

double signedAreaXY(const std::vector<Eigen::Vector3d>& v) {
  double a = 0.0;
  const size_t n = v.size();
  for (size_t i = 0; i < n; ++i) {
    const auto& p = v[i];
    const auto& q = v[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

double signedArea(const std::vector<Eigen::Vector2d>& v) {
  double a = 0.0;
  const size_t n = v.size();
  for (size_t i = 0; i < n; ++i) {
    const auto& p = v[i];
    const auto& q = v[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

bool pointInPolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  const size_t n = poly.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

double Polygon3::meanHeight() const {
  if (vertices.empty()) return 0.0;
  double z = 0.0;
  for (const auto& v : vertices) z += v.z();
  return z / static_cast<double>(vertices.size());
}

std::string Polygon3::validate() const {
  if (vertices.size() < 3) return "polygon has " + std::to_string(vertices.size()) + " vertices (needs >= 3)";
  for (const auto& v : vertices) {
    if (!v.allFinite()) return "polygon has a non-finite vertex";
  }
  if (!normal.allFinite() || !std::isfinite(offset)) return "polygon has a non-finite plane";
  if (std::abs(signedAreaXY(vertices)) < 1e-9) return "polygon is degenerate (zero area, collinear vertices)";
  return {};
}

}  // namespace polygmap
