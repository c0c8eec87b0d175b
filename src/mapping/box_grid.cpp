#include "polygmap/mapping/box_grid.hpp"

#include <algorithm>

namespace polygmap::mapping {

void BoxGrid::insert(int k, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  Box b{lo, hi, {0, 0, -1, -1}};
  if (lo.allFinite() && hi.allFinite()) b.cells = {index(lo.x()), index(lo.y()), index(hi.x()), index(hi.y())};
  for (int ix = b.cells[0]; ix <= b.cells[2]; ++ix) {
    for (int iy = b.cells[1]; iy <= b.cells[3]; ++iy) cells_[key(ix, iy)].push_back(k);
  }
  boxes_.emplace(k, b);
}

void BoxGrid::erase(int k) {
  auto found = boxes_.find(k);
  if (found == boxes_.end()) return;
  const std::array<int, 4>& c = found->second.cells;
  for (int ix = c[0]; ix <= c[2]; ++ix) {
    for (int iy = c[1]; iy <= c[3]; ++iy) {
      auto it = cells_.find(key(ix, iy));
      if (it == cells_.end()) continue;
      auto& v = it->second;
      v.erase(std::remove(v.begin(), v.end(), k), v.end());
      if (v.empty()) cells_.erase(it);
    }
  }
  boxes_.erase(found);
}

size_t BoxGrid::maxPerCell(Eigen::Vector2d* where) const {
  size_t n = 0;
  for (const auto& [k, v] : cells_) {
    if (v.size() <= n) continue;
    n = v.size();
    // key(): the x index in the high 32 bits, the y index's bits in the low ones.
    if (where) *where = cell_ * Eigen::Vector2d(static_cast<double>(k >> 32), static_cast<double>(static_cast<int32_t>(k & 0xffffffff)));
  }
  return n;
}

std::vector<int> BoxGrid::query(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const {
  std::vector<int> out;
  forEach(lo, hi, [&](int k) { out.push_back(k); });
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace polygmap::mapping
