#pragma once
/// @file The spatial index of the polygon map and of the planner's terrain: axis-aligned XY
/// boxes (world frame, m) under integer keys, hashed into a uniform grid of square cells. A
/// query visits the cells its box covers, so its work grows with the boxes near it, not with
/// the boxes stored.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace polygmap::mapping {

/// True when the closed XY boxes [alo, ahi] and [blo, bhi] meet (false with a NaN corner).
inline bool boxesMeet(const Eigen::Vector2d& alo, const Eigen::Vector2d& ahi, const Eigen::Vector2d& blo,
                      const Eigen::Vector2d& bhi) {
  return alo.x() <= bhi.x() && blo.x() <= ahi.x() && alo.y() <= bhi.y() && blo.y() <= ahi.y();
}

/// Boxes under integer keys in a uniform XY grid hash with cells of `cell` m: cell (ix, iy) is
/// [ix cell, (ix + 1) cell) x [iy cell, (iy + 1) cell), and a box is listed in every cell it
/// covers. Not thread-safe for concurrent queries (a query marks the boxes it visited).
class BoxGrid {
 public:
  /// An empty index with square cells of `cell` m (> 0).
  explicit BoxGrid(double cell = 0.5) : cell_(cell) {}

  /// A cell size for `boxes` boxes whose areas sum to `area` (m^2) and whose widths plus heights
  /// sum to `extent` (m): at least `min_cell`, larger where the boxes would otherwise cover more
  /// than about 33 cells each on average (a box w x h covers about (w / c + 1) (h / c + 1)),
  /// which keeps the index's memory proportional to the boxes however large or long they are.
  static double cellFor(double min_cell, double area, double extent, size_t boxes) {
    const double n = 16.0 * static_cast<double>(std::max<size_t>(1, boxes));
    return std::max({min_cell, std::sqrt(area / n), extent / n});
  }

  /// Adds `key` (not yet present) with the box [lo, hi] (a non-finite box is in no cell).
  void insert(int key, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);
  /// Removes `key` (nothing when absent).
  void erase(int key);
  /// Forgets every box.
  void clear() {
    cells_.clear();
    boxes_.clear();
  }
  /// Boxes stored.
  size_t size() const { return boxes_.size(); }
  /// The cell size, m.
  double cell() const { return cell_; }
  /// The most boxes listed in one cell (the index's worst case per query cell); `where`, when
  /// given, is set to that cell's low corner (unchanged when the index is empty).
  size_t maxPerCell(Eigen::Vector2d* where = nullptr) const;
  /// Cells box [lo, hi] would be listed in (0 for a non-finite box).
  double cellsOf(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const {
    if (!(lo.allFinite() && hi.allFinite())) return 0.0;
    return (index(hi.x()) - static_cast<double>(index(lo.x())) + 1.0) * (index(hi.y()) - static_cast<double>(index(lo.y())) + 1.0);
  }

  /// Calls f(key) once for every box meeting [lo, hi] (closed): cell by cell, x outer and y
  /// inner from the low corner, and within a cell in the order the boxes were inserted.
  template <class F>
  void forEach(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, F&& f) const {
    if (!(lo.allFinite() && hi.allFinite())) return;  // meets no box
    const int x0 = index(lo.x()), y0 = index(lo.y()), x1 = index(hi.x()), y1 = index(hi.y());
    const uint64_t mark = ++mark_;
    for (int ix = x0; ix <= x1; ++ix) {
      for (int iy = y0; iy <= y1; ++iy) {
        auto it = cells_.find(key(ix, iy));
        if (it == cells_.end()) continue;
        for (int k : it->second) {
          const Box& b = boxes_.find(k)->second;
          if (b.mark == mark) continue;
          b.mark = mark;
          if (boxesMeet(lo, hi, b.lo, b.hi)) f(k);
        }
      }
    }
  }
  /// The keys of the boxes meeting [lo, hi], ascending.
  std::vector<int> query(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;

 private:
  struct Box {
    Eigen::Vector2d lo, hi;
    std::array<int, 4> cells;  // x0, y0, x1, y1
    mutable uint64_t mark = 0;
  };
  // The cell index along one axis, clamped to +-2^30 (a far query visits the edge cells).
  int index(double v) const { return static_cast<int>(std::clamp(std::floor(v / cell_), -1073741824.0, 1073741824.0)); }
  static int64_t key(int ix, int iy) { return (static_cast<int64_t>(ix) << 32) ^ static_cast<uint32_t>(iy); }

  double cell_;
  std::unordered_map<int64_t, std::vector<int>> cells_;
  std::unordered_map<int, Box> boxes_;
  mutable uint64_t mark_ = 0;
};

}  // namespace polygmap::mapping
