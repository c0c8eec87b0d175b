#include "polygmap/perception/edge_growth.hpp"

#include <algorithm>
#include <cmath>

#include "polygmap/core/simple_polygon.hpp"

namespace polygmap::perception {

namespace {
// The lower median (reorders v).
float median(std::vector<float>& v) {
  std::nth_element(v.begin(), v.begin() + (v.size() - 1) / 2, v.end());
  return v[(v.size() - 1) / 2];
}
}  // namespace

EdgeGrowth::EdgeGrowth(const PerceptionParams& p, const CameraIntrinsics& K)
    : max_px_(p.edge_growth_px),
      max_gap_(p.edge_growth_max_gap),
      tolerance_(static_cast<float>(p.edge_growth_tolerance)),
      min_range_(static_cast<float>(p.validity.min_range)),
      max_range_(static_cast<float>(p.validity.max_range)),
      width_(K.width),
      height_(K.height) {
  ray_x_.resize(K.width);
  ray_y_.resize(K.height);
  for (int u = 0; u < K.width; ++u) ray_x_[u] = static_cast<float>((u - K.cx) / K.fx);
  for (int v = 0; v < K.height; ++v) ray_y_[v] = static_cast<float>((v - K.cy) / K.fy);
  edges_.reserve(128);
  runs_.reserve(24);
  fit_.reserve(24 * 23 / 2);
  before_.reserve(128);
}

int EdgeGrowth::grow(std::vector<cv::Point2f>& poly, const Eigen::Vector3d& normal, double plane_d,
                     const cv::Mat1f& depth) {
  // Beyond the true edge the measured depth leaves the plane: past a nose the ray runs on to the
  // riser below (farther), at a back edge it meets the next riser (nearer; the vertex snap drops
  // those onto the plane, at the crease), at an occluding edge the nearer surface in front.
  const size_t n = poly.size();
  if (max_px_ <= 0 || n < 3 || depth.cols != width_ || depth.rows != height_) return 0;
  double area2 = 0.0;
  for (size_t k = 0; k < n; ++k) area2 += poly[k].x * poly[(k + 1) % n].y - poly[(k + 1) % n].x * poly[k].y;
  if (!(std::abs(area2) > 0.0)) return 0;
  const float side = area2 > 0.0 ? 1.0f : -1.0f;  // + : interior to the left of each edge
  const Eigen::Vector3f nf = normal.cast<float>();
  const float d = static_cast<float>(plane_d);
  edges_.resize(n);
  bool any = false;
  for (size_t k = 0; k < n; ++k) {
    const cv::Point2f a = poly[k], e = poly[(k + 1) % n] - poly[k];
    const float len = std::sqrt(e.dot(e));
    const cv::Point2f o = len > 0.0f ? cv::Point2f(side * e.y / len, -side * e.x / len) : cv::Point2f(0.0f, 0.0f);
    edges_[k] = {0.0f, 0.0f, o};
    if (len < 4.0f) continue;
    // Samples along the middle 70% of the edge (its ends are the corners', shared with the
    // neighbouring edges); per sample the run of on-plane pixels straight out from it.
    const int count = std::clamp(static_cast<int>(len / 4.0f), 2, 24);
    // Sample i's position along the edge, f = 0 at its start vertex and 1 at its end.
    const auto fAt = [count](int i) { return 0.15f + 0.7f * (static_cast<float>(i) + 0.5f) / static_cast<float>(count); };
    runs_.clear();
    for (int i = 0; i < count; ++i) {
      const cv::Point2f p = a + fAt(i) * e;
      int run = 0, gap = 0;
      for (int step = 1; step <= max_px_; ++step) {
        const int u = static_cast<int>(std::lround(p.x + static_cast<float>(step) * o.x));
        const int v = static_cast<int>(std::lround(p.y + static_cast<float>(step) * o.y));
        if (u < 0 || v < 0 || u >= width_ || v >= height_) break;
        const float z = depth(v, u);
        if (!(z >= min_range_ && z <= max_range_)) {
          if (++gap > max_gap_) break;
          continue;
        }
        gap = 0;
        const float r = z * (nf.x() * ray_x_[u] + nf.y() * ray_y_[v] + nf.z()) - d;
        if (!(std::abs(r) <= tolerance_)) break;
        run = step;
      }
      runs_.push_back(static_cast<float>(run));
    }
    // The run as a straight line along the edge, r(f) = r0 + slope f (f = 0 at the edge's start,
    // 1 at its end), fitted robustly (Theil-Sen: the median pairwise slope, then the median
    // intercept): the contour's side can lie at an angle to the surface's edge (a dark tread's
    // ragged side, the closing rounding a corner), so one shift leaves a corner several cm
    // inside. Runs all alike give slope 0 and the median run, a plain shift.
    const int m = static_cast<int>(runs_.size());
    fit_.clear();
    for (int i = 0; i < m; ++i)
      for (int i2 = i + 1; i2 < m; ++i2) fit_.push_back((runs_[i2] - runs_[i]) / (fAt(i2) - fAt(i)));
    const float slope = median(fit_);
    fit_.clear();
    for (int i = 0; i < m; ++i) fit_.push_back(runs_[i] - slope * fAt(i));
    const float r0 = median(fit_);
    const float cap = static_cast<float>(max_px_);
    edges_[k].shift0 = std::clamp(r0, 0.0f, cap);
    edges_[k].shift1 = std::clamp(r0 + slope, 0.0f, cap);
    any = any || edges_[k].shift0 > 0.0f || edges_[k].shift1 > 0.0f;
  }
  if (!any) return 0;
  // Vertex k joins edge j = k - 1 and edge k: the intersection of the two moved lines (edge j
  // through poly_j + shift0_j o_j and poly_k + shift1_j o_j, edge k through poly_k + shift0_k o_k
  // and poly_k+1 + shift1_k o_k), or (nearly parallel edges) the mean of the moved endpoints.
  before_.assign(poly.begin(), poly.end());
  const float cap = 2.0f * static_cast<float>(max_px_);
  for (size_t k = 0; k < n; ++k) {
    const size_t j = (k + n - 1) % n;
    const Edge &gj = edges_[j], &gk = edges_[k];
    if (gj.shift1 == 0.0f && gk.shift0 == 0.0f && gj.shift0 == 0.0f && gk.shift1 == 0.0f) continue;
    const cv::Point2f pj = before_[k] + gj.shift1 * gj.normal;  // edge j's moved end
    const cv::Point2f pk = before_[k] + gk.shift0 * gk.normal;  // edge k's moved start
    const cv::Point2f dj = pj - (before_[j] + gj.shift0 * gj.normal);
    const cv::Point2f dk = (before_[(k + 1) % n] + gk.shift1 * gk.normal) - pk;
    const float lj = std::sqrt(dj.dot(dj)), lk = std::sqrt(dk.dot(dk));
    const float det = dj.x * dk.y - dj.y * dk.x;
    cv::Point2f delta;
    if (!(lj > 0.0f && lk > 0.0f && std::abs(det) >= 0.2f * lj * lk)) {  // (also a zero-length edge)
      delta = 0.5f * (pj + pk) - before_[k];
    } else {
      // pj + a dj = pk + b dk.
      const cv::Point2f w = pk - pj;
      const float a = (w.x * dk.y - w.y * dk.x) / det;
      delta = pj + a * dj - before_[k];
    }
    const float dl = std::sqrt(delta.dot(delta));
    if (dl > cap) delta *= cap / dl;
    poly[k] = before_[k] + delta;
  }
  // A move that folds the outline is undone for that vertex: while the grown polygon crosses
  // itself, the farthest-moved vertex of the crossing edges (an edge grown past a neighbouring
  // edge: two edges of a notch facing each other across a narrow gap, a short edge overtaken by
  // its long neighbours). A non-finite one (degenerate edges) goes back too.
  int undone = 0;
  for (size_t k = 0; k < n; ++k) {
    if (!(std::isfinite(poly[k].x) && std::isfinite(poly[k].y))) poly[k] = before_[k], ++undone;
  }
  const int folds = undoFoldingMoves(before_, poly, [](const cv::Point2f& q) { return Eigen::Vector2d(q.x, q.y); });
  return undone + std::max(folds, 0);
}

}  // namespace polygmap::perception
