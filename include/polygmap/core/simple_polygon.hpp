#pragma once
/// @file Whether a closed 2D polygon is simple (its outline does not cross or touch itself), for
/// any point type: image polygons (pixels) in perception, world XY rings in the map. Allocation
/// free up to kSimplePolygonStackVertices vertices.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace polygmap {

namespace simple_polygon_detail {
inline double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
inline int sign(double v) { return (v > 0.0) - (v < 0.0); }
inline bool inBox(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= p.y() &&
         p.y() <= std::max(a.y(), b.y());
}
}  // namespace simple_polygon_detail

/// True when the closed segments [a, b] and [c, d] share a point (touching counts).
inline bool segmentsIntersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                              const Eigen::Vector2d& d) {
  using namespace simple_polygon_detail;
  const int d1 = sign(cross(c, d, a)), d2 = sign(cross(c, d, b));
  const int d3 = sign(cross(a, b, c)), d4 = sign(cross(a, b, d));
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  if (d1 == 0 && inBox(c, d, a)) return true;
  if (d2 == 0 && inBox(c, d, b)) return true;
  if (d3 == 0 && inBox(a, b, c)) return true;
  if (d4 == 0 && inBox(a, b, d)) return true;
  return false;
}

/// Polygons up to this many vertices are tested without a heap allocation.
constexpr size_t kSimplePolygonStackVertices = 256;

/// A crossing of a polygon's outline: the end vertices of the two edges that meet (indices into
/// the polygon's vertices; an edge runs to the next vertex that differs from its start), or for
/// two adjacent edges folding back onto each other their three vertices (the middle one twice).
struct PolygonCrossing {
  bool found = false;
  std::array<size_t, 4> vertices{};
};

/// The first crossing of the closed polygon of `n` vertices `xy(k)` (k < n, a callable returning
/// an Eigen::Vector2d): two non-adjacent edges that intersect (touching counts) or two adjacent
/// edges folding back onto each other (a spike of zero width). Consecutive repeated vertices (a
/// zero-length edge) are ignored. Fewer than 3 distinct vertices: found, vertices all 0. O(n^2).
template <class XY>
PolygonCrossing findPolygonCrossing(size_t n, XY&& xy) {
  using simple_polygon_detail::cross;
  // The indices of the vertices that differ from their predecessor (cyclically).
  std::array<uint32_t, kSimplePolygonStackVertices> stack_idx;
  std::vector<uint32_t> heap_idx;
  uint32_t* idx = stack_idx.data();
  if (n > stack_idx.size()) {
    heap_idx.resize(n);
    idx = heap_idx.data();
  }
  size_t m = 0;
  for (size_t k = 0; k < n; ++k) {
    if (m == 0 || xy(k) != xy(idx[m - 1])) idx[m++] = static_cast<uint32_t>(k);
  }
  while (m > 1 && xy(idx[0]) == xy(idx[m - 1])) --m;
  PolygonCrossing c;
  if (m < 3) {
    c.found = true;
    return c;
  }
  for (size_t a = 0; a < m; ++a) {
    const Eigen::Vector2d p = xy(idx[a]), q = xy(idx[(a + 1) % m]), r = xy(idx[(a + 2) % m]);
    if (cross(p, q, r) == 0.0 && (q - p).dot(r - q) < 0.0) {
      c.found = true;
      c.vertices = {idx[a], idx[(a + 1) % m], idx[(a + 1) % m], idx[(a + 2) % m]};
      return c;
    }
    for (size_t b = a + 2; b < m; ++b) {
      if (a == 0 && b == m - 1) continue;  // adjacent through the closing vertex
      if (segmentsIntersect(p, q, xy(idx[b]), xy(idx[(b + 1) % m]))) {
        c.found = true;
        c.vertices = {idx[a], idx[(a + 1) % m], idx[b], idx[(b + 1) % m]};
        return c;
      }
    }
  }
  return c;
}

/// True when the closed polygon `xy(0 .. n-1)` is simple (findPolygonCrossing finds nothing).
template <class XY>
bool isSimplePolygon(size_t n, XY&& xy) {
  return !findPolygonCrossing(n, xy).found;
}

/// Puts moved vertices back until the polygon is simple: `after[k]` is `before[k]` moved by some
/// refinement step (a corner moved to where two fitted lines meet, an edge shifted outward), and
/// `before` is simple. While `after` has a crossing, the end vertex of the crossing edges that
/// moved farthest is put back to its `before` position (a move that folds the outline is undone
/// for that vertex; the others are kept). `xy(point)` gives a point's 2D coordinates (an image
/// polygon's pixels, a world polygon's XY). Returns the number of vertices put back, or -1 when
/// `before` itself is not simple (or the sizes differ): then `after` is left partly restored.
template <class Point, class XY>
int undoFoldingMoves(const std::vector<Point>& before, std::vector<Point>& after, XY&& xy) {
  if (before.size() != after.size()) return -1;
  const auto at = [&](size_t k) { return xy(after[k]); };
  int undone = 0;
  for (PolygonCrossing c = findPolygonCrossing(after.size(), at); c.found; c = findPolygonCrossing(after.size(), at)) {
    size_t worst = after.size();
    double worst_move = 0.0;
    for (const size_t k : c.vertices) {
      if (k >= after.size()) continue;
      const double move = (xy(after[k]) - xy(before[k])).squaredNorm();
      if (move > worst_move) worst_move = move, worst = k;
    }
    if (worst == after.size()) return -1;  // the crossing is in `before`'s own outline
    after[worst] = before[worst];
    ++undone;
  }
  return undone;
}

/// Same for a ring of Eigen 2D points.
inline bool isSimplePolygon(const std::vector<Eigen::Vector2d>& ring) {
  return isSimplePolygon(ring.size(), [&ring](size_t k) { return ring[k]; });
}

}  // namespace polygmap
