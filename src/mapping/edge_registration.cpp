#include "polygmap/mapping/edge_registration.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace polygmap::mapping {

namespace {

// A camera-frame point's pixel (rounded); false outside the range or the image less `border`.
bool pixelOf(const DepthView& v, const Eigen::Vector3d& pc, int border, int& u, int& w) {
  if (!(pc.z() >= v.min_range && pc.z() <= v.max_range)) return false;
  const Eigen::Vector2d px = v.intrinsics.project(pc);
  // rounded to the nearest pixel, which must lie in [border, size - border)
  if (!(px.x() >= border - 0.5 && px.y() >= border - 0.5 && px.x() < v.intrinsics.width - border - 0.5 &&
        px.y() < v.intrinsics.height - border - 0.5)) {
    return false;
  }
  u = static_cast<int>(px.x() + 0.5);
  w = static_cast<int>(px.y() + 0.5);
  return true;
}

}  // namespace

int dropEdgeSamples(const Ring2& ring, const Eigen::Vector3d& n, double d, const DepthView& view, const MapParams& p,
                    std::vector<EdgeSample>& out) {
  if (!view.depth || view.depth->empty() || view.depth->width() != view.intrinsics.width ||
      view.depth->height() != view.intrinsics.height || ring.size() < 3 || !(n.z() > 0.0) || !(p.xy_spacing > 0.0)) {
    return 0;
  }
  const DepthImage& img = *view.depth;
  const Eigen::Matrix3d Rt = view.T_world_cam.R().transpose();
  const Eigen::Vector3d& cam = view.T_world_cam.translation;
  // A point of the plane moved by (dx, dy) in XY moves by (dx, dy, slope . (dx, dy)).
  const auto onPlane = [&](const Eigen::Vector2d& dxy) {
    return Eigen::Vector3d(dxy.x(), dxy.y(), -(n.x() * dxy.x() + n.y() * dxy.y()) / n.z());
  };
  int added = 0;
  for (size_t k = 0, prev = ring.size() - 1; k < ring.size(); prev = k++) {
    const Eigen::Vector2d a = ring[prev], e = ring[k] - ring[prev];
    const double len = e.norm();
    if (!(len >= p.xy_min_edge) || len < 2.0 * p.xy_spacing) continue;
    const Eigen::Vector2d dir = e / len;
    const Eigen::Vector2d out_n(dir.y(), -dir.x());  // a CCW ring's interior is on the left
    // In the camera frame the edge point and its probe are affine in the arc length s.
    const Eigen::Vector3d pa = Rt * (Eigen::Vector3d(a.x(), a.y(), (d - n.x() * a.x() - n.y() * a.y()) / n.z()) - cam);
    const Eigen::Vector3d dpa = Rt * onPlane(dir), probe = Rt * onPlane(p.xy_probe * out_n);
    // Samples every xy_spacing from xy_spacing to len - xy_spacing, at most xy_edge_samples of
    // them spread evenly: along one straight frame edge and its straight map edge more samples
    // repeat the same offset (they differ by the map's raster steps), and cost depth loads.
    const int count = std::min(p.xy_edge_samples, static_cast<int>(std::floor((len - 2.0 * p.xy_spacing) / p.xy_spacing + 1e-9)) + 1);
    const double step = count > 1 ? (len - 2.0 * p.xy_spacing) / (count - 1) : 0.0;
    for (int j = 0; j < count; ++j) {
      const double s = p.xy_spacing + j * step;
      const Eigen::Vector3d pe = pa + s * dpa, pq = pe + probe;
      int u = 0, w = 0;
      if (!pixelOf(view, pe, p.vote_border_px, u, w) || !pixelOf(view, pq, p.vote_border_px, u, w)) continue;
      const float z = img.depth(w, u);
      if (!DepthImage::isValid(z, view.min_range, view.max_range)) continue;
      const double sigma = view.noise_sigma_a + view.noise_sigma_b * pq.z() * pq.z();
      if (z > pq.z() + std::max(p.xy_drop_margin, p.vote_noise_sigmas * sigma)) {
        out.push_back({a + s * dir, out_n, static_cast<int>(k)});
        ++added;
      }
    }
  }
  return added;
}

void facingEdges(const Ring2& outline, const Eigen::Vector2d& n, double min_cos, const Eigen::Vector2d& lo,
                 const Eigen::Vector2d& hi, std::vector<OutlineEdge>& out) {
  for (size_t k = 0, prev = outline.size() - 1; k < outline.size(); prev = k++) {
    const Eigen::Vector2d& a = outline[prev];
    const Eigen::Vector2d& b = outline[k];
    if ((a.cwiseMin(b).array() > hi.array()).any() || (a.cwiseMax(b).array() < lo.array()).any()) continue;
    const Eigen::Vector2d ab = b - a;
    const double len = ab.norm();
    // outward normal (ab.y, -ab.x) / len, facing n within the angle
    if (len > 0.0 && ab.y() * n.x() - ab.x() * n.y() >= min_cos * len) out.push_back({a, b});
  }
}

bool offsetAlongNormal(const EdgeSample& e, const std::vector<OutlineEdge>& edges, double max_dist, double& s) {
  bool found = false;
  for (const OutlineEdge& g : edges) {
    const Eigen::Vector2d ab = g.b - g.a, q = g.a - e.p;
    // p + s n = a + r ab, r in [0, 1]: 2x2 by Cramer's rule (n and ab are far from parallel).
    const double det = e.n.y() * ab.x() - e.n.x() * ab.y();
    if (std::abs(det) < 1e-12) continue;
    const double si = (q.y() * ab.x() - q.x() * ab.y()) / det;
    const double r = (e.n.x() * q.y() - e.n.y() * q.x()) / det;
    if (r < 0.0 || r > 1.0 || std::abs(si) > max_dist) continue;
    if (!found || std::abs(si) < std::abs(s)) s = si;
    found = true;
  }
  return found;
}

XYOffsetEstimate solveXYOffset(const std::vector<EdgeConstraint>& constraints, double min_information, double gate) {
  XYOffsetEstimate est;
  auto solve = [&](const Eigen::Vector2d* centre) {
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    int used = 0;
    for (const EdgeConstraint& c : constraints) {
      if (centre && std::abs(c.n.dot(*centre) - c.c) > gate) continue;
      A += c.n * c.n.transpose();
      b += c.c * c.n;
      ++used;
    }
    // A = V diag(l) V^T; t = sum over observed directions v of (v . b / l) v.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(A);
    XYOffsetEstimate r;
    r.used = used;
    r.observed = Eigen::Matrix2d::Identity();
    for (int i = 1; i >= 0; --i) {  // eigenvalues ascending: the larger first
      const double l = eig.eigenvalues()(i);
      if (!(l >= std::max(min_information, 1e-12))) continue;
      const Eigen::Vector2d v = eig.eigenvectors().col(i);
      r.t += (v.dot(b) / l) * v;
      r.observed.col(r.rank++) = v;
    }
    if (r.rank == 1) r.observed.col(1) = Eigen::Vector2d(-r.observed(1, 0), r.observed(0, 0));
    return r;
  };
  est = solve(nullptr);
  if (est.rank > 0 && gate > 0.0) {
    const Eigen::Vector2d first = est.t;
    est = solve(&first);
  }
  return est;
}

}  // namespace polygmap::mapping
