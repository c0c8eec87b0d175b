#include "polygmap/mapping/outer_border.hpp"

#include <algorithm>

namespace polygmap::mapping {

namespace {

// Chain codes, as findContours numbers them: 0 east, then counter-clockwise on the screen
// (x right, y down): 1 north-east, 2 north, ... 7 south-east.
constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, -1, -1, -1, 0, 1, 1, 1};

int code(const cv::Point& from, const cv::Point& to) {
  const int dx = to.x - from.x, dy = to.y - from.y;
  for (int s = 0; s < 8; ++s) {
    if (kDx[s] == dx && kDy[s] == dy) return s;
  }
  return -1;  // not neighbours (a one-point chain)
}

}  // namespace

std::vector<cv::Point> traceBorder(const MaskView& m, cv::Point start) {
  std::vector<cv::Point> out;
  if (!m.at(start.x, start.y) || m.at(start.x - 1, start.y)) return out;
  // Suzuki & Abe, outer border following: the first set neighbour clockwise from the west one.
  int s = 4;
  do {
    s = (s + 7) & 7;
  } while (!m.at(start.x + kDx[s], start.y + kDy[s]) && s != 4);
  if (!m.at(start.x + kDx[s], start.y + kDy[s])) {  // an isolated cell
    out.push_back(start);
    return out;
  }
  const cv::Point i1(start.x + kDx[s], start.y + kDy[s]);
  cv::Point i3 = start;
  // Around i3, counter-clockwise from the one after the previous border cell (direction s), to
  // the next set cell; the previous one is found at the latest (s + 8).
  for (;;) {
    int k = s, x4 = 0, y4 = 0;
    for (int n = 0; n < 8; ++n) {
      k = (k + 1) & 7;
      x4 = i3.x + kDx[k], y4 = i3.y + kDy[k];
      if (m.at(x4, y4)) break;
    }
    out.push_back(i3);
    const cv::Point i4(x4, y4);
    if (i4 == start && i3 == i1) break;
    i3 = i4;
    s = (k + 4) & 7;
  }
  return out;
}

double signedChainArea(const std::vector<cv::Point>& c) {
  double a = 0.0;
  for (size_t k = 0, prev = c.empty() ? 0 : c.size() - 1; k < c.size(); prev = k++) {
    a += static_cast<double>(c[prev].x) * c[k].y - static_cast<double>(c[k].x) * c[prev].y;
  }
  return 0.5 * a;
}

std::vector<cv::Point> simpleChain(const std::vector<cv::Point>& chain) {
  const size_t n = chain.size();
  if (n <= 1) return chain;
  size_t first = 0;
  for (size_t k = 1; k < n; ++k) {
    if (chain[k].y < chain[first].y || (chain[k].y == chain[first].y && chain[k].x < chain[first].x)) first = k;
  }
  std::vector<cv::Point> out;
  for (size_t j = 0; j < n; ++j) {
    const size_t k = (first + j) % n;
    const cv::Point& p = chain[(k + n - 1) % n];
    const cv::Point& q = chain[(k + 1) % n];
    if (code(p, chain[k]) != code(chain[k], q)) out.push_back(chain[k]);
  }
  if (out.empty()) out.push_back(chain[first]);
  return out;
}

std::vector<cv::Point> outerBorderFrom(const MaskView& m, cv::Point seed, long* cells) {
  if (!m.at(seed.x, seed.y)) return {};
  long looked = 0;
  int x = seed.x;
  const int y = seed.y;
  for (;;) {
    while (m.at(x - 1, y)) --x, ++looked;  // to the start of the run
    std::vector<cv::Point> chain = traceBorder(m, cv::Point(x, y));
    looked += static_cast<long>(chain.size());
    if (signedChainArea(chain) <= 0.0) {  // the outer border (or a line, which has no hole)
      // Traced again from its first cell in raster order, where findContours starts it: a cell
      // the border passes twice (a pinch) is left in the other direction on the second pass.
      const cv::Point first = *std::min_element(chain.begin(), chain.end(), [](const cv::Point& a, const cv::Point& b) {
        return a.y < b.y || (a.y == b.y && a.x < b.x);
      });
      if (first != chain.front()) {
        // The pass findContours starts with: into `first` from its first set neighbour
        // clockwise from the west one (traceBorder's last cell before returning to it).
        int s = 4;
        do {
          s = (s + 7) & 7;
        } while (!m.at(first.x + kDx[s], first.y + kDy[s]) && s != 4);
        const cv::Point before(first.x + kDx[s], first.y + kDy[s]);
        size_t k = 0;
        const size_t n = chain.size();
        while (k < n && !(chain[k] == first && chain[(k + n - 1) % n] == before)) ++k;
        if (k < n) {
          std::rotate(chain.begin(), chain.begin() + static_cast<long>(k), chain.end());
        } else {
          chain = traceBorder(m, first);
          looked += static_cast<long>(chain.size());
        }
      }
      if (cells) *cells += looked;
      return simpleChain(chain);
    }
    // A hole's border: on across the hole to the region's next run west of it, the hole's
    // nearest border cell west on this row (a cell set in between is another region's, an
    // island in the hole).
    int west = -1;
    for (const cv::Point& p : chain) {
      if (p.y == y && p.x < x) west = std::max(west, p.x);
    }
    if (west < 0) {  // (cannot happen: a hole is enclosed)
      if (cells) *cells += looked;
      return {};
    }
    x = west;
  }
}

}  // namespace polygmap::mapping
