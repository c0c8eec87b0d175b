#include "polygmap/perception/contour_tracer.hpp"

#include <bit>
#include <cstring>

#include <opencv2/core/base.hpp>

// Suzuki & Abe border following, organised as OpenCV 4.6's contour scanner is (imgproc
// contours.cpp), because the output must match cv::findContours bit for bit and every choice
// below shows in it: where a border starts and in which direction it is walked, which pixels
// carry which mark (the marks decide where later borders start and who their parent is), and
// the order of the output (a pre-order walk of a tree whose child lists are built by
// prepending). Coordinates inside are those of the label image, which has a 1-pixel zero frame:
// label (x, y) is image pixel (x - 1, y - 1).

namespace polygmap::perception {
namespace {

// Freeman directions, y down: 0 east, 1 north-east, 2 north, ... 7 south-east. The tables are
// doubled so a search can run up to 8 steps past any start without wrapping.
constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, -1, -1, -1, 0, 1, 1, 1};

struct Neighbours {
  std::ptrdiff_t d[16];
  explicit Neighbours(std::ptrdiff_t stride) {
    for (int s = 0; s < 16; ++s) d[s] = kDy[s & 7] * stride + kDx[s & 7];
  }
};

constexpr int8_t kRightMark = static_cast<int8_t>(0x80);

// The direction of the first non-zero neighbour of the border pixel `p`, searching clockwise
// (on screen) from the one after west for an outer border, after east for a hole; returns the
// start direction itself (west or east, which are background there) for an isolated pixel.
inline int firstNeighbour(const int8_t* p, const Neighbours& n, bool is_hole, const int8_t*& first) {
  const int start = is_hole ? 0 : 4;
  int s = start;
  do {
    s = (s - 1) & 7;
    first = p + n.d[s];
  } while (*first == 0 && s != start);
  return s;
}

// Whether the border that starts at `origin` passes through `stop` and is the last border that
// a raster scan reaching `stop` would have met there. Used only to choose between borders that
// share an 8-bit label (the label wraps after 126 borders), with OpenCV's own test, so that its
// choice is reproduced even where the test is a heuristic.
bool isLastBorderThrough(const int8_t* origin, const Neighbours& n, const int8_t* stop, bool is_hole) {
  const int8_t* i1;
  const int start = is_hole ? 0 : 4;
  int s = firstNeighbour(origin, n, is_hole, i1);
  const int8_t* i3 = origin;
  if (s == start) return i3 == stop;
  for (;;) {
    const int8_t* i4 = i3;
    while (s < 15) {
      i4 = i3 + n.d[++s];
      if (*i4 != 0) break;
    }
    if (i3 == stop) {
      if (!(*i3 & kRightMark)) return true;
      for (int t = s;;) {
        t = (t - 1) & 7;
        if (i3[n.d[t]] != 0) break;
        if (t == 0) return true;
      }
    }
    if (i4 == origin && i3 == i1) return false;
    i3 = i4;
    s = (s + 4) & 7;
  }
}

// The first x in [x, end) with row[x] != v, eight bytes at a time: most of a binary image is
// long runs of one value.
inline int skipEqual(const int8_t* row, int x, int end, int8_t v) {
  const uint64_t pattern = 0x0101010101010101ull * static_cast<uint8_t>(v);
  for (; x + 8 <= end; x += 8) {
    uint64_t w;
    std::memcpy(&w, row + x, 8);
    w ^= pattern;
    if (w != 0) {
      if constexpr (std::endian::native == std::endian::little) return x + std::countr_zero(w) / 8;
      else return x + std::countl_zero(w) / 8;
    }
  }
  while (x < end && row[x] == v) ++x;
  return x;
}

}  // namespace

// Walks one border from its first pixel, appending every pixel visited (CHAIN_APPROX_NONE, in
// image coordinates + offset: `pt` is the first pixel's) and marking the border: `label` | bit 7
// where the neighbour search around the pixel passed over a background east neighbour (a right
// edge of the object: the scan leaves the object there), `label` on still-unmarked pixels, other
// marks left alone. The bounding box is taken, as OpenCV takes it, at the turning points only.
void ContourTracer::follow(int8_t* i0, cv::Point pt, bool is_hole, int8_t label, std::vector<cv::Point>& points,
                           cv::Rect& rect) {
  const Neighbours n(stride_);
  const int8_t right_label = static_cast<int8_t>(label | kRightMark);
  int x0 = pt.x, x1 = pt.x, y0 = pt.y, y1 = pt.y;
  const int8_t* i1;
  const int start = is_hole ? 0 : 4;
  int s = firstNeighbour(i0, n, is_hole, i1);
  if (s == start) {  // an isolated pixel
    *i0 = right_label;
    points.push_back(pt);
  } else {
    int8_t* i3 = i0;
    int prev_s = s ^ 4;
    for (;;) {
      const int came_from = s;  // the direction back to the previous pixel
      int8_t* i4 = i3;
      while (s < 15) {
        i4 = i3 + n.d[++s];
        if (*i4 != 0) break;
      }
      s &= 7;
      if (static_cast<unsigned>(s - 1) < static_cast<unsigned>(came_from)) *i3 = right_label;
      else if (*i3 == 1) *i3 = label;
      points.push_back(pt);
      if (s != prev_s) {
        if (pt.x < x0) x0 = pt.x;
        else if (pt.x > x1) x1 = pt.x;
        if (pt.y < y0) y0 = pt.y;
        else if (pt.y > y1) y1 = pt.y;
      }
      prev_s = s;
      pt.x += kDx[s];
      pt.y += kDy[s];
      if (i4 == i0 && i3 == i1) break;
      i3 = i4;
      s = (s + 4) & 7;
    }
  }
  rect = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

// The parent of a border that starts on row y, found from the last border met on that row
// before it (at lnbd_x): that border itself if one is a hole and the other not, else its parent.
// The label at lnbd_x names that border up to the 8-bit wrap; among the borders with that label
// whose box holds the pixel, newest first, OpenCV takes the first that passes there last by its
// re-trace test, else the oldest, and so does this.
int ContourTracer::parentOf(int lnbd_x, int y, bool is_hole) const {
  const Neighbours n(stride_);
  const int8_t* row = labels_.data() + static_cast<std::ptrdiff_t>(y) * stride_;
  int found = -2;  // none yet
  for (int c = label_head_[row[lnbd_x] & 0x7f]; c >= 0; c = borders_[c].same_label) {
    const cv::Rect& r = borders_[c].rect;
    if (static_cast<unsigned>(lnbd_x - r.x) >= static_cast<unsigned>(r.width) ||
        static_cast<unsigned>(y - r.y) >= static_cast<unsigned>(r.height))
      continue;
    if (found >= 0) {
      const Border& f = borders_[found];
      const int8_t* origin = labels_.data() + static_cast<std::ptrdiff_t>(f.origin.y) * stride_ + f.origin.x;
      if (isLastBorderThrough(origin, n, row + lnbd_x, f.is_hole)) break;
    }
    found = c;
  }
  CV_Assert(found >= 0);  // the border that wrote the label holds the pixel in its box
  if (borders_[found].is_hole == is_hole) found = borders_[found].parent;
  CV_Assert((found < 0 ? true : borders_[found].is_hole) != is_hole);  // the frame is a hole
  return found;
}

// The raster scan. A border starts at a step from 0 to an unmarked object pixel (an outer border)
// or from an object pixel not marked as a right edge to 0 (a hole border, which starts on the
// object pixel). lnbd_x is the last border pixel met on the row (where a run of a new mark
// begins), whose mark gives the next border's parent. Templated on the mode to keep the branches
// per step of the scan few: steps are most of the work on an edge image.
template <bool kTree>
void ContourTracer::scan(int W, int H, cv::Point offset, std::vector<cv::Point>& points) {
  int next_label = 2;
  const cv::Point to_image = offset - cv::Point(1, 1);
  for (int y = 1; y <= H; ++y) {
    int8_t* row = labels_.data() + static_cast<std::ptrdiff_t>(y) * stride_;
    int prev = 0, lnbd_x = 0;
    for (int x = 1;; ++x) {
      x = skipEqual(row, x, W + 1, static_cast<int8_t>(prev));
      if (x > W) break;
      const int p = row[x];
      bool is_hole;
      if (prev == 0) {
        if (p != 1) {  // into a marked run
          prev = p;
          lnbd_x = x;
          continue;
        }
        is_hole = false;
        // RETR_EXTERNAL: not after a left (non-right) edge mark, i.e. not inside a traced border.
        if (!kTree && row[lnbd_x] > 0) {
          prev = p;
          continue;
        }
      } else if (p == 0) {
        if (prev < 1) {  // off a right edge
          prev = p;
          continue;
        }
        if (prev & -2) lnbd_x = x - 1;
        is_hole = true;
        if (!kTree) {  // RETR_EXTERNAL: no holes
          prev = p;
          continue;
        }
      } else {
        prev = p;
        if (p & -2) lnbd_x = x;
        continue;
      }

      Border b;
      b.origin = cv::Point(x - is_hole, y);
      b.is_hole = is_hole;
      b.parent = kTree && lnbd_x > 0 ? parentOf(lnbd_x, y, is_hole) : -1;
      lnbd_x = x - is_hole;
      const int8_t label = static_cast<int8_t>(kTree ? next_label : 2);
      if (kTree) {
        next_label = (next_label + 1) & 127;
        if (next_label == 0) next_label = 3;
      }
      b.begin = static_cast<int>(points.size());
      follow(row + b.origin.x, b.origin + to_image, is_hole, label, points, b.rect);
      b.rect -= to_image;
      b.end = static_cast<int>(points.size());
      if (kTree) {
        b.same_label = label_head_[label];
        label_head_[label] = static_cast<int>(borders_.size());
      }
      borders_.push_back(b);
      prev = row[x];  // re-read: the trace marked it if it started there
    }
  }
}

void ContourTracer::trace(const cv::Mat1b& image, ContourRetrieval mode, cv::Point offset, ContourSet& out) {
  out.clear();
  borders_.clear();
  const int W = image.cols, H = image.rows;
  if (W <= 0 || H <= 0) return;

  // 0/1 image with a zero frame (resize never shrinks, so a same-size or smaller frame reuses it).
  stride_ = W + 2;
  labels_.resize(static_cast<size_t>(stride_) * (H + 2));
  int8_t* const lab = labels_.data();
  std::memset(lab, 0, stride_);
  std::memset(lab + static_cast<std::ptrdiff_t>(H + 1) * stride_, 0, stride_);
  for (int y = 0; y < H; ++y) {
    const uint8_t* src = image.ptr<uint8_t>(y);
    int8_t* dst = lab + static_cast<std::ptrdiff_t>(y + 1) * stride_;
    dst[0] = dst[W + 1] = 0;
    for (int x = 0; x < W; ++x) dst[x + 1] = src[x] != 0;
  }
  label_head_.fill(-1);

  if (mode == ContourRetrieval::Tree) scan<true>(W, H, offset, out.points);
  else scan<false>(W, H, offset, out.points);

  // The tree as OpenCV links it (each new border prepended to its parent's children), then its
  // pre-order walk: the output order.
  const int n = static_cast<int>(borders_.size());
  int frame_first = -1;
  for (int i = 0; i < n; ++i) {
    Border& b = borders_[i];
    int& head = b.parent < 0 ? frame_first : borders_[b.parent].first_child;
    b.next = head;
    if (head >= 0) borders_[head].prev = i;
    head = i;
  }
  out_index_.resize(n);
  int k = 0;
  for (int v = frame_first; v >= 0;) {
    out_index_[v] = k++;
    if (borders_[v].first_child >= 0) {
      v = borders_[v].first_child;
      continue;
    }
    while (v >= 0 && borders_[v].next < 0) v = borders_[v].parent;
    if (v >= 0) v = borders_[v].next;
  }
  out.contours.resize(n);
  const auto index = [&](int i) { return i < 0 ? -1 : out_index_[i]; };
  for (int i = 0; i < n; ++i) {
    const Border& b = borders_[i];
    TracedContour& c = out.contours[out_index_[i]];
    c.begin = b.begin;
    c.end = b.end;
    c.hierarchy = cv::Vec4i(index(b.next), index(b.prev), index(b.first_child), index(b.parent));
  }
}

}  // namespace polygmap::perception
