#include "polygmap/perception/polygon_raster.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <opencv2/core/base.hpp>

// Bit-identical to OpenCV 4.6 means the same arithmetic, not just the same algorithm: the same
// int (wrapping) and double operations in the same order, the same tie-breaking (first maximum
// wins), and the same in-place clean-up pass. The double expressions are exact (hence immune to
// FMA contraction) for coordinates below ~2^25; beyond that they still match as long as this file
// is compiled without FMA (the default x86-64 target, like Debian's OpenCV).

namespace polygmap::perception {

namespace {

// OpenCV computes coordinate differences and the final pass's inner product in int; on
// overflow its build wraps, so these do too (well defined here, unlike the signed original).
inline int wrapSub(int a, int b) { return static_cast<int>(static_cast<uint32_t>(a) - static_cast<uint32_t>(b)); }
inline int wrapMulAdd(int a, int b, int c, int d) {
  return static_cast<int>(static_cast<uint32_t>(a) * static_cast<uint32_t>(b) +
                          static_cast<uint32_t>(c) * static_cast<uint32_t>(d));
}
inline double diff(int a, int b) { return static_cast<double>(wrapSub(a, b)); }

}  // namespace

void PolygonSimplifier::approximate(PointSpan contour, double epsilon, std::vector<cv::Point>& out) {
  if (epsilon < 0.0 || !(epsilon < 1e30)) CV_Error(cv::Error::StsOutOfRange, "Epsilon not valid.");
  const int n = static_cast<int>(contour.size());
  // OpenCV asserts on an empty curve (an empty Mat has no CV_32S depth); so does this.
  if (n == 0) CV_Error(cv::Error::StsAssert, "approxPolyDP of an empty contour");
  const cv::Point* src = contour.data();
  if (kept_.size() < contour.size()) kept_.resize(contour.size());  // every kept point starts a slice: <= n
  cv::Point* dst = kept_.data();
  const double eps2 = epsilon * epsilon;
  auto next = [](int i, int m) { return i + 1 >= m ? 0 : i + 1; };
  int kept = 0;

  // 1. Two (approximately) farthest points: three rounds of "the point farthest from the start
  // becomes the next start", from point 0; the contour is split at the last round's start and its
  // farthest point into the slices start->far and far->start, the seeds of the recursion. This is
  // what fixes the output's first point.
  int start = 0, far_offset = 0;
  bool within = false;
  for (int round = 0; round < 3; ++round) {
    start = (start + far_offset) % n;
    const cv::Point s = src[start];
    double best = 0.0;
    for (int j = 1, i = next(start, n); j < n; ++j, i = next(i, n)) {
      const double dx = diff(src[i].x, s.x), dy = diff(src[i].y, s.y);
      const double d = dx * dx + dy * dy;
      if (d > best) best = d, far_offset = j;
    }
    within = best <= eps2;
  }
  stack_.clear();
  stack_.reserve(contour.size());  // the pending slices are disjoint: at most n (no-op once warm)
  if (within) {
    dst[kept++] = src[start];  // the whole contour lies within epsilon of one point
  } else {
    const int far = (far_offset + start) % n;
    stack_.emplace_back(far, start);  // popped second
    stack_.emplace_back(start, far);
  }

  // 2. Douglas-Peucker on the slices (cyclic index ranges [first, last]): keep a slice's first
  // point when all its inner points are within epsilon of its chord, else split it at the
  // farthest inner point, the left part processed first, so points come out in contour order.
  while (!stack_.empty()) {
    const auto [first, last] = stack_.back();
    stack_.pop_back();
    const cv::Point s = src[first], e = src[last];
    int i = next(first, n);
    if (i == last) {
      dst[kept++] = s;
      continue;
    }
    // The ends differ: a split point is off its slice's chord, so never equal to an end.
    const double dx = diff(e.x, s.x), dy = diff(e.y, s.y);
    double best = 0.0;
    int split = first;
    for (; i != last; i = next(i, n)) {
      const double d = std::fabs(diff(src[i].y, s.y) * dx - diff(src[i].x, s.x) * dy);
      if (d > best) best = d, split = i;
    }
    if (best * best <= eps2 * (dx * dx + dy * dy)) {
      dst[kept++] = s;
    } else {
      stack_.emplace_back(split, last);
      stack_.emplace_back(first, split);
    }
  }

  // 3. OpenCV's clean-up, in place and cyclically (so it may read points it already rewrote,
  // which is why it is replayed as is): walk the triples (start, pt, end) from the last point
  // on and drop pt when it lies within epsilon/sqrt(2) of the diagonal (neither horizontal nor
  // vertical) chord start-end, between them.
  const int m = kept;
  int count = kept;
  int rpos = m - 1;
  cv::Point s = dst[rpos];
  rpos = next(rpos, m);
  int wpos = rpos;
  cv::Point pt = dst[rpos];
  rpos = next(rpos, m);
  for (int i = 0; i < m && count > 2; ++i) {
    const cv::Point e = dst[rpos];
    rpos = next(rpos, m);
    const double dx = diff(e.x, s.x), dy = diff(e.y, s.y);
    const double dist = std::fabs(diff(pt.x, s.x) * dy - diff(pt.y, s.y) * dx);
    const double inner = wrapMulAdd(wrapSub(pt.x, s.x), wrapSub(e.x, pt.x), wrapSub(pt.y, s.y), wrapSub(e.y, pt.y));
    if (dist * dist <= 0.5 * eps2 * (dx * dx + dy * dy) && dx != 0 && dy != 0 && inner >= 0) {
      --count;
      dst[wpos] = s = e;
      wpos = next(wpos, m);
      pt = dst[rpos];
      rpos = next(rpos, m);
      ++i;
      continue;
    }
    dst[wpos] = s = pt;
    wpos = next(wpos, m);
    pt = e;
  }
  out.assign(dst, dst + count);  // after reading `contour`: it may alias `out`
}

namespace {

constexpr int kShift = 16;  // OpenCV's XY_SHIFT
constexpr int64_t kOne = int64_t{1} << kShift;

inline int saturateInt(int64_t v) {
  return static_cast<int>(std::clamp<int64_t>(v, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}

// cv::clipLine(Size2l, Point2l&, Point2l&): Cohen-Sutherland against [0, w) x [0, h), y first,
// with the intersections in double truncated to int64. It may move the ends even when it then
// reports the segment outside; callers here only use the ends when it is inside.
bool clipSegment(int64_t w, int64_t h, int64_t& x1, int64_t& y1, int64_t& x2, int64_t& y2) {
  if (w <= 0 || h <= 0) return false;
  const int64_t right = w - 1, bottom = h - 1;
  auto code = [&](int64_t x, int64_t y) { return (x < 0) + (x > right) * 2 + (y < 0) * 4 + (y > bottom) * 8; };
  int c1 = code(x1, y1), c2 = code(x2, y2);
  if ((c1 & c2) == 0 && (c1 | c2) != 0) {
    if (c1 & 12) {
      const int64_t a = c1 < 8 ? 0 : bottom;
      x1 += static_cast<int64_t>(static_cast<double>(a - y1) * (x2 - x1) / (y2 - y1));
      y1 = a;
      c1 = (x1 < 0) + (x1 > right) * 2;
    }
    if (c2 & 12) {
      const int64_t a = c2 < 8 ? 0 : bottom;
      x2 += static_cast<int64_t>(static_cast<double>(a - y2) * (x2 - x1) / (y2 - y1));
      y2 = a;
      c2 = (x2 < 0) + (x2 > right) * 2;
    }
    if ((c1 & c2) == 0 && (c1 | c2) != 0) {
      if (c1) {
        const int64_t a = c1 == 1 ? 0 : right;
        y1 += static_cast<int64_t>(static_cast<double>(a - x1) * (y2 - y1) / (x2 - x1));
        x1 = a;
        c1 = 0;
      }
      if (c2) {
        const int64_t a = c2 == 1 ? 0 : right;
        y2 += static_cast<int64_t>(static_cast<double>(a - x2) * (y2 - y1) / (x2 - x1));
        x2 = a;
        c2 = 0;
      }
    }
  }
  return (c1 | c2) == 0;
}

// OpenCV's Line() with an 8-connected LineIterator, leftToRight: the segment clipped to the image
// first (so the pixels are those of the clipped segment's Bresenham line, not the original's),
// then walked from its left end; err < 0 takes the diagonal step.
void drawLine(cv::Mat1b& img, cv::Point a, cv::Point b, uint8_t value) {
  const auto outside = [&](cv::Point p) {
    return static_cast<unsigned>(p.x) >= static_cast<unsigned>(img.cols) ||
           static_cast<unsigned>(p.y) >= static_cast<unsigned>(img.rows);
  };
  if (outside(a) || outside(b)) {
    int64_t x1 = a.x, y1 = a.y, x2 = b.x, y2 = b.y;
    if (!clipSegment(img.cols, img.rows, x1, y1, x2, y2)) return;
    a = {static_cast<int>(x1), static_cast<int>(y1)};
    b = {static_cast<int>(x2), static_cast<int>(y2)};
  }
  int dx = b.x - a.x, dy = b.y - a.y;
  if (dx < 0) dx = -dx, dy = -dy, a = b;
  const ptrdiff_t row = static_cast<ptrdiff_t>(img.step[0]);
  const ptrdiff_t ystep = dy < 0 ? -row : row;
  dy = std::abs(dy);
  const bool steep = dy > dx;
  const int major = steep ? dy : dx, minor = steep ? dx : dy;
  const ptrdiff_t major_step = steep ? ystep : 1, minor_step = steep ? 1 : ystep;
  uint8_t* p = img.ptr<uint8_t>(a.y) + a.x;
  int err = major - 2 * minor;
  for (int i = 0;; ++i) {
    *p = value;
    if (i == major) break;
    if (err < 0) {
      err += 2 * (major - minor);
      p += major_step + minor_step;
    } else {
      err -= 2 * minor;
      p += major_step;
    }
  }
}

}  // namespace

void PolygonFiller::fill(cv::Mat1b& image, PointSpan polygon, uint8_t value, cv::Point offset) {
  const size_t n = polygon.size();
  if (n == 0 || image.empty()) return;
  const int rows = image.rows;
  // OpenCV's CollectPolyEdges with shift 0: vertices moved by the offset in int64, x in 16.16
  // fixed point (exact for integer vertices); each edge drawn as a line (the boundary pixels come
  // from these lines, not from the scan); horizontal edges add no scan edge, nor (here) edges
  // entirely above or below the image, which never reach a drawn row.
  if (edges_.size() < n) edges_.resize(n);
  size_t m = 0;
  int64_t x0 = int64_t{polygon[n - 1].x} + offset.x, y0 = int64_t{polygon[n - 1].y} + offset.y;
  for (const cv::Point& v : polygon) {
    const int64_t x1 = int64_t{v.x} + offset.x, y1 = int64_t{v.y} + offset.y;
    drawLine(image, {saturateInt(x0), saturateInt(y0)}, {saturateInt(x1), saturateInt(y1)}, value);
    if (y0 != y1) {
      Edge& e = edges_[m];
      e.dx = ((x1 - x0) * kOne) / (y1 - y0);  // truncated, as OpenCV steps it
      const bool down = y0 < y1;
      e.y0 = static_cast<int>(down ? y0 : y1);
      e.y1 = static_cast<int>(down ? y1 : y0);
      e.x = (down ? x0 : x1) * kOne;
      if (e.y1 > 0 && e.y0 < rows) ++m;
    }
    x0 = x1, y0 = y1;
  }
  if (m < 2) return;

  // OpenCV's FillEdgeCollection keeps a linked active list, bubble-sorted by x every row, and
  // fills between its 1st and 2nd, 3rd and 4th, ... edge from ceil(x_left) to floor(x_right).
  // (4.6's rule, on the unclipped vertex-to-vertex edges. Newer OpenCV sources rebuild an edge
  // that leaves the image from its clipped line, which changes clipped fills: the tests would
  // show such an upgrade.)
  // Only the sorted x values matter (ties pair up the same spans in either order) and an edge's
  // x at row y is exactly x + (y - y0) dx, so rows above the image are skipped, not stepped.
  // Edges in order of their first drawn row: a counting sort over the image's rows.
  starts_.assign(static_cast<size_t>(rows) + 1, 0);
  for (size_t i = 0; i < m; ++i) ++starts_[static_cast<size_t>(std::max(edges_[i].y0, 0)) + 1];
  for (int r = 0; r < rows; ++r) starts_[static_cast<size_t>(r) + 1] += starts_[static_cast<size_t>(r)];
  if (sorted_.size() < m) sorted_.resize(m);
  for (size_t i = 0; i < m; ++i) {
    Edge e = edges_[i];
    const int r = std::max(e.y0, 0);
    e.x += static_cast<int64_t>(r - e.y0) * e.dx;  // x at row r
    e.y0 = r;
    sorted_[static_cast<size_t>(starts_[static_cast<size_t>(r)]++)] = e;
  }
  if (active_.size() < m) active_.resize(m);
  size_t active = 0, pending = 0;
  for (int y = sorted_[0].y0; y < rows; ++y) {
    size_t k = 0;
    for (size_t i = 0; i < active; ++i) {
      if (active_[i].y1 > y) active_[k++] = active_[i];
    }
    active = k;
    for (; pending < m && sorted_[pending].y0 == y; ++pending) active_[active++] = sorted_[pending];
    if (active == 0) {
      if (pending == m) break;
      y = sorted_[pending].y0 - 1;  // (a closed polygon's edges cover its rows without gaps)
      continue;
    }
    for (size_t i = 1; i < active; ++i) {  // nearly sorted: insertion sort
      const Edge a = active_[i];
      size_t j = i;
      for (; j > 0 && active_[j - 1].x > a.x; --j) active_[j] = active_[j - 1];
      active_[j] = a;
    }
    uint8_t* row = image.ptr<uint8_t>(y);
    for (size_t i = 0; i + 1 < active; i += 2) {
      int xl = static_cast<int>((active_[i].x + kOne - 1) >> kShift);
      int xr = static_cast<int>(active_[i + 1].x >> kShift);
      if (xl >= image.cols || xr < 0) continue;
      xl = std::max(xl, 0);
      xr = std::min(xr, image.cols - 1);
      if (xl <= xr) std::memset(row + xl, value, static_cast<size_t>(xr - xl + 1));
    }
    for (size_t i = 0; i < active; ++i) active_[i].x += active_[i].dx;
  }
}

}  // namespace polygmap::perception
