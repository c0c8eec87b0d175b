#include "polygmap/mapping/vote_outline.hpp"

#include <algorithm>
#include <cmath>

namespace polygmap::mapping {

namespace {

// The fraction inside / seen, bilinear between cell centres; 0 where a cell has no vote or lies
// outside the raster (as the consensus counts it: not in).
class FractionField {
 public:
  FractionField(const VoteRaster& r, double res) : r_(r), inv_res_(1.0 / res) {}

  double at(const Eigen::Vector2d& p) const {
    const double u = p.x() * inv_res_ - r_.x0 - 0.5, v = p.y() * inv_res_ - r_.y0 - 0.5;
    const double fu = std::floor(u), fv = std::floor(v);
    const int i = static_cast<int>(fu), j = static_cast<int>(fv);
    const double tu = u - fu, tv = v - fv;
    return (1 - tv) * ((1 - tu) * cell(i, j) + tu * cell(i + 1, j)) + tv * ((1 - tu) * cell(i, j + 1) + tu * cell(i + 1, j + 1));
  }

 private:
  double cell(int i, int j) const {
    if (i < 0 || j < 0 || i >= r_.width || j >= r_.height) return 0.0;
    const size_t k = static_cast<size_t>(j) * r_.width + i;
    return r_.seen[k] ? static_cast<double>(r_.inside[k]) / r_.seen[k] : 0.0;
  }
  const VoteRaster& r_;
  double inv_res_;
};

}  // namespace

Ring2 subCellOutline(const Ring2& ring, const VoteRaster& votes, double res, double threshold, int max_samples) {
  const size_t n = ring.size();
  if (n < 3 || n > kSubCellMaxVertices || votes.empty() || max_samples < 1) return ring;
  const FractionField f(votes, res);
  // Per edge k (ring[k] -> ring[k + 1]): its outward unit normal (right of the direction: the
  // ring is counter-clockwise) and the shift along it.
  std::vector<Eigen::Vector2d> normal(n);
  std::vector<double> shift(n, 0.0);
  std::vector<double> found;
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d a = ring[k], d = ring[(k + 1) % n] - a;
    const double len = d.norm();
    normal[k] = Eigen::Vector2d(d.y(), -d.x());
    if (len > 0.0) normal[k] /= len;
    if (len < 2.0 * res) continue;
    // Points spread over the edge less a cell at either end, where the corner's other edge's
    // cells meet these; one per kSpacing cells.
    constexpr double kSpacing = 5.0;
    const int m = std::min(max_samples, 1 + static_cast<int>(std::floor((len - 2.0 * res) / (kSpacing * res))));
    found.clear();
    for (int s = 0; s < m; ++s) {
      const double along = m == 1 ? 0.5 : (res + (len - 2.0 * res) * s / (m - 1)) / len;
      const Eigen::Vector2d p = a + along * d, step = 0.5 * res * normal[k];
      // The fraction half a cell inside and outside the traced edge (for an edge along the
      // raster: the centres of the last cell in and the first out), where it crosses the
      // threshold for an outline on cell edges; else half a cell further in or out.
      const double in = f.at(p - step), out = f.at(p + step);
      if (in >= threshold && out < threshold) {
        found.push_back(-0.5 + (in - threshold) / (in - out));
      } else if (in < threshold) {
        const double in2 = f.at(p - 2.0 * step);
        if (in2 >= threshold) found.push_back(-1.0 + 0.5 * (in2 - threshold) / (in2 - in));
      } else {
        const double out2 = f.at(p + 2.0 * step);
        if (out2 < threshold) found.push_back(0.5 + 0.5 * (out - threshold) / (out - out2));
      }
    }
    if (found.empty()) continue;
    std::nth_element(found.begin(), found.begin() + found.size() / 2, found.end());
    shift[k] = std::clamp(found[found.size() / 2], -0.75, 0.75) * res;
  }
  // Vertex k joins edges k - 1 and k: it moves to where their shifted lines meet.
  Ring2 out(n);
  for (size_t k = 0; k < n; ++k) {
    const size_t p = (k + n - 1) % n;
    const Eigen::Vector2d &np = normal[p], &nk = normal[k];
    const double sp = shift[p], sk = shift[k];
    const double cr = np.x() * nk.y() - np.y() * nk.x();
    Eigen::Vector2d delta;
    if (std::abs(cr) >= 0.5) {  // normals 30-150 deg apart: n_p . delta = s_p, n_k . delta = s_k
      delta = Eigen::Vector2d((sp * nk.y() - sk * np.y()) / cr, (np.x() * sk - nk.x() * sp) / cr);
    } else {
      delta = 0.5 * (sp * np + sk * nk);
    }
    const double dn = delta.norm();
    if (dn > 2.0 * res) delta *= 2.0 * res / dn;
    out[k] = ring[k] + delta;
  }
  return isSimpleRing(out) && signedArea(out) > 0.0 ? out : ring;
}

}  // namespace polygmap::mapping
