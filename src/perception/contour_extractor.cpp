#include "polygmap/perception/contour_extractor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "polygmap/core/mask.hpp"
#include "polygmap/core/simple_polygon.hpp"
#include "polygmap/perception/polygon_raster.hpp"

#include "simd.hpp"

namespace polygmap::perception {

namespace {
// Contour points the per-thread scratch of the simplification is sized for at first use.
constexpr size_t kScratchPoints = 4096;
}  // namespace

ContourExtractor::ContourExtractor(const ContourParams& p) : params_(p) {}

namespace {
struct Line2 {
  cv::Point2d c, dir;  // point and unit direction
  bool ok = false;
};

// Total least squares line through contour[i0 .. i1) (cyclic), trimmed by 15% at both ends so
// the rounded corners do not bend it.
Line2 fitRun(const std::vector<cv::Point>& contour, size_t i0, size_t i1) {
  const size_t n = contour.size();
  const size_t len = (i1 + n - i0) % n;
  Line2 L;
  const size_t trim = len * 15 / 100;
  if (len < 2 * trim + 3) {  // too short to fit: the chord
    const cv::Point2d a = contour[i0 % n], b = contour[i1 % n];
    const cv::Point2d d = b - a;
    const double l = std::hypot(d.x, d.y);
    if (l < 1e-9) return L;
    L.c = a;
    L.dir = d / l;
    L.ok = true;
    return L;
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  int m = 0;
  for (size_t k = trim; k + trim < len; ++k) {
    const cv::Point& p = contour[(i0 + k) % n];
    sx += p.x, sy += p.y, sxx += double(p.x) * p.x, sxy += double(p.x) * p.y, syy += double(p.y) * p.y;
    ++m;
  }
  const double mx = sx / m, my = sy / m;
  const double cxx = sxx / m - mx * mx, cxy = sxy / m - mx * my, cyy = syy / m - my * my;
  const double theta = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);  // principal direction
  L.c = {mx, my};
  L.dir = {std::cos(theta), std::sin(theta)};
  L.ok = true;
  return L;
}
}  // namespace

double chainArea(PointSpan contour) {
  // cv::contourArea on a header over the points (no copy, no allocation).
  if (contour.empty()) return 0.0;
  return cv::contourArea(cv::Mat(static_cast<int>(contour.size()), 1, CV_32SC2, const_cast<cv::Point*>(contour.data())));
}

void chainCorners(PointSpan chain, std::vector<cv::Point>& corners) {
  corners.clear();
  const size_t n = chain.size();
  for (size_t i = 0; n >= 3 && i < n; ++i) {
    const cv::Point& p = chain[(i + n - 1) % n];
    const cv::Point& q = chain[i];
    const cv::Point& r = chain[(i + 1) % n];
    if (q - p != r - q) corners.push_back(q);
  }
  if (corners.size() < 3) corners.assign(chain.begin(), chain.end());
}

namespace {
bool isSimple(const std::vector<cv::Point>& poly) {
  return isSimplePolygon(poly.size(), [&poly](size_t k) { return Eigen::Vector2d(poly[k].x, poly[k].y); });
}
}  // namespace

void refineCorners(const std::vector<cv::Point>& contour, const std::vector<cv::Point>& poly, double max_shift,
                   std::vector<cv::Point2f>& out) {
  out.assign(poly.begin(), poly.end());
  const size_t n = contour.size(), k = poly.size();
  if (k < 3 || n < 3 * k) return;
  // Contour index of every vertex (approxPolyDP keeps contour points, in contour order). Per-thread
  // scratch: a warm frame allocates nothing.
  thread_local std::vector<size_t> idx;
  thread_local std::vector<Line2> lines;
  idx.reserve(std::max<size_t>(k, 128));  // (more vertices than Douglas-Peucker leaves a region)
  lines.reserve(std::max<size_t>(k, 128));
  idx.resize(k);
  size_t j = 0;
  while (j < n && contour[j] != poly[0]) ++j;
  if (j == n) return;
  idx[0] = j;
  for (size_t v = 1; v < k; ++v) {
    size_t steps = 0;
    while (steps < n && contour[j] != poly[v]) j = (j + 1) % n, ++steps;
    if (steps == n) return;  // not found: keep the DP polygon
    idx[v] = j;
  }
  lines.resize(k);
  for (size_t v = 0; v < k; ++v) lines[v] = fitRun(contour, idx[v], idx[(v + 1) % k]);
  for (size_t v = 0; v < k; ++v) {
    const Line2& a = lines[(v + k - 1) % k];  // edge ending at vertex v
    const Line2& b = lines[v];                // edge starting at vertex v
    if (!a.ok || !b.ok) continue;
    const double cross = a.dir.x * b.dir.y - a.dir.y * b.dir.x;
    if (std::abs(cross) < 0.25) continue;  // nearly collinear edges: the intersection is ill-posed
    const cv::Point2d w = b.c - a.c;
    const double t = (w.x * b.dir.y - w.y * b.dir.x) / cross;
    const cv::Point2d p = a.c + t * a.dir;
    const cv::Point2d dv = p - cv::Point2d(poly[v]);
    if (std::hypot(dv.x, dv.y) <= max_shift) out[v] = cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y));
  }
}

int refinePolygon(const std::vector<cv::Point>& contour, const std::vector<cv::Point>& poly, double max_shift,
                  std::vector<cv::Point2f>& out) {
  refineCorners(contour, poly, max_shift, out);
  const size_t k = poly.size();
  if (k < 3) return 0;
  // Undo the moves that fold the outline (two corners of a notch swapped past each other, a
  // corner past a neighbouring edge). (The DP polygon as floats: per-thread scratch, no
  // allocation once warm.)
  thread_local std::vector<cv::Point2f> before;
  before.reserve(std::max<size_t>(k, 128));
  before.assign(poly.begin(), poly.end());
  int undone = 0;
  for (size_t v = 0; v < k; ++v) {
    if (!(std::isfinite(out[v].x) && std::isfinite(out[v].y))) out[v] = before[v], ++undone;
  }
  const int folds = undoFoldingMoves(before, out, [](const cv::Point2f& q) { return Eigen::Vector2d(q.x, q.y); });
  return undone + std::max(folds, 0);
}

namespace {
// The largest of the loops of a contour that visits a pixel more than once (a pinch: two lobes
// of the region meet at a pixel), between two visits of the first such pixel; false when every
// pixel is visited once.
bool largestLoop(const std::vector<cv::Point>& contour, std::vector<cv::Point>& loop) {
  thread_local std::vector<uint32_t> order;  // (per-thread scratch: no allocation once warm)
  const size_t n = contour.size();
  order.reserve(std::max(n, kScratchPoints));
  loop.reserve(std::max(n, kScratchPoints));
  order.resize(n);
  for (size_t i = 0; i < n; ++i) order[i] = static_cast<uint32_t>(i);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const cv::Point &p = contour[a], &q = contour[b];
    return p.y != q.y ? p.y < q.y : p.x != q.x ? p.x < q.x : a < b;
  });
  for (size_t k = 1; k < n; ++k) {
    if (contour[order[k]] != contour[order[k - 1]]) continue;
    const size_t i = order[k - 1], j = order[k];  // i < j, the same pixel
    const double inner = chainArea(PointSpan(contour.data() + i, j - i));
    const double total = chainArea(contour);
    loop.clear();
    if (inner >= total - inner) {
      loop.assign(contour.begin() + static_cast<std::ptrdiff_t>(i), contour.begin() + static_cast<std::ptrdiff_t>(j));
    } else {
      loop.assign(contour.begin() + static_cast<std::ptrdiff_t>(j), contour.end());
      loop.insert(loop.end(), contour.begin(), contour.begin() + static_cast<std::ptrdiff_t>(i));
    }
    return loop.size() >= 3;
  }
  return false;
}
}  // namespace

namespace {
// Douglas-Peucker with the area and crossing checks, then the refinement (simplifyContour on one
// contour, without the pinch handling).
SimplifyStatus simplifyOnce(const std::vector<cv::Point>& contour, double contour_area, const ContourParams& p,
                            std::vector<cv::Point>& polygon, std::vector<cv::Point2f>& refined, int* moves_undone) {
  // = cv::approxPolyDP, on reused buffers; per thread (the plane stage simplifies split parts on
  // worker threads), sized at first use for contours longer than most (so a thread that meets a
  // long one late does not allocate then).
  thread_local PolygonSimplifier simplifier;
  thread_local bool sized = false;
  if (!sized) simplifier.reserve(kScratchPoints), sized = true;
  double eps = p.approx_epsilon * cv::arcLength(contour, true);
  simplifier.approximate(contour, eps, polygon);
  if (polygon.size() < 3) return SimplifyStatus::Degenerate;
  // Douglas-Peucker bounds each contour point's distance to the polygon, not the polygon's shape:
  // on a strip about 2 epsilon thick it may cut a whole corner off (stairs_10's top tread under
  // the image border: a triangle for a quadrilateral, 26 % of its area and 9 cm of its boundary
  // lost). Only a polygon smaller than its region is refined: a ragged outline (dropouts along a
  // dark tread's edges) gives a polygon across its notches, larger than the region, which is the
  // shape wanted, not a reason to follow every notch.
  while (eps > 1.0 && (contour_area - cv::contourArea(polygon) > p.approx_area_tolerance * contour_area ||
                       !isSimple(polygon))) {
    eps = std::max(1.0, 0.5 * eps);
    simplifier.approximate(contour, eps, polygon);
  }
  const bool simple = polygon.size() >= 3 && isSimple(polygon);
  if (p.refine_corners && simple) {
    const int undone = refinePolygon(contour, polygon, std::max(2.0, 2.0 * eps), refined);
    if (moves_undone) *moves_undone = undone;
  } else {
    refined.assign(polygon.begin(), polygon.end());
  }
  return simple ? SimplifyStatus::Ok : SimplifyStatus::SelfCrossing;
}
}  // namespace

SimplifyStatus simplifyContour(const std::vector<cv::Point>& contour, double contour_area, const ContourParams& p,
                               std::vector<cv::Point>& polygon, std::vector<cv::Point2f>& refined, int* moves_undone) {
  if (moves_undone) *moves_undone = 0;
  SimplifyStatus st = simplifyOnce(contour, contour_area, p, polygon, refined, moves_undone);
  // A pinched contour gives no simple polygon at any epsilon: its largest loop does (the other
  // lobe's pixels stay the region's, outside its polygon). At most a few pinches per contour.
  thread_local std::vector<cv::Point> loops[2];
  const std::vector<cv::Point>* c = &contour;
  for (int k = 0; k < 8 && st == SimplifyStatus::SelfCrossing; ++k) {
    std::vector<cv::Point>& loop = loops[k % 2];
    if (!largestLoop(*c, loop)) break;
    st = simplifyOnce(loop, chainArea(loop), p, polygon, refined, moves_undone);
    c = &loop;
  }
  return st;
}

namespace {
// Resolution relative to the 640x480 the parameters are given at.
double resolutionScale(cv::Size s) { return std::sqrt(static_cast<double>(s.width) * s.height / (640.0 * 480.0)); }
}  // namespace

int ContourExtractor::closingKernelFor(cv::Size size) const {
  int k = static_cast<int>(std::lround(params_.closing_kernel * resolutionScale(size)));
  if (k < 1) k = 1;
  if (k % 2 == 0) ++k;  // odd, so the closing is centred
  return k;
}

double ContourExtractor::minAreaFor(cv::Size size) const {
  const double r = resolutionScale(size);
  return params_.min_area * r * r;
}

namespace {
constexpr int kFillBox = 5, kFillHalf = kFillBox / 2;
// At this fraction of invalid normals the fill takes every window's sums at once.
constexpr double kDenseFillFraction = 0.04;

// The 5-wide horizontal window sums of one row, zero outside it: n[u] = valid pixels, s[3u + k] =
// their channel k. `pm`, `pc`: the row's mask (0/1) and masked colour with kFillHalf pixels of
// zeros on either side. (Vectorised: uint16, the sums are at most 5 x 255.)
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void windowRow(const uint8_t* __restrict pm, const uint8_t* __restrict pc,
                                                        int W, uint16_t* __restrict n, uint16_t* __restrict sum) {
  for (int u = 0; u < W; ++u) n[u] = static_cast<uint16_t>(pm[u] + pm[u + 1] + pm[u + 2] + pm[u + 3] + pm[u + 4]);
  for (int j = 0; j < 3 * W; ++j) {
    sum[j] = static_cast<uint16_t>(pc[j] + pc[j + 3] + pc[j + 6] + pc[j + 9] + pc[j + 12]);
  }
}

// One row of the fill from its window sums: an invalid pixel (m 0) with valid neighbours takes
// their mean colour, rounded as cv::saturate_cast<uint8_t>(float) rounds (to nearest, ties to
// even: adding and taking off 1.5 2^23 rounds a float in [0, 2^22) so, exactly); one without is a
// hole (hole 255). Valid pixels keep theirs. The per-pixel inverse count and fill flag are spread
// over the pixel's three channels first (inv3, fill3: scratch of 3 W), so the channel loop is
// contiguous and branch-free and vectorises.
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void fillRow(const uint8_t* __restrict m, const uint16_t* __restrict n,
                                                      const uint16_t* __restrict sum, int W, uint8_t* __restrict f,
                                                      uint8_t* __restrict hole, float* __restrict inv3,
                                                      uint8_t* __restrict fill3) {
  constexpr float kRound = 12582912.0f;  // 1.5 * 2^23
  for (int u = 0; u < W; ++u) {
    const int cnt = n[u];
    const float inv = 1.0f / static_cast<float>(cnt > 0 ? cnt : 1);
    const uint8_t fill = static_cast<uint8_t>((m[u] == 0) & (cnt > 0));
    inv3[3 * u] = inv3[3 * u + 1] = inv3[3 * u + 2] = inv;
    fill3[3 * u] = fill3[3 * u + 1] = fill3[3 * u + 2] = fill;
    hole[u] = static_cast<uint8_t>((m[u] == 0) & (cnt == 0) ? 255 : 0);
  }
  // The mean rounded on its own first (in inv3), then to an integer: in one expression the
  // compiler may fuse the product and the addition into one FMA, which rounds differently.
  for (int j = 0; j < 3 * W; ++j) inv3[j] *= static_cast<float>(sum[j]);
  for (int j = 0; j < 3 * W; ++j) {
    const uint8_t q = static_cast<uint8_t>(static_cast<int>((inv3[j] + kRound) - kRound));
    f[j] = fill3[j] ? q : f[j];
  }
}

// The row's mask as 0/1 (pm) and its colour where the mask is set, else 0 (pc); keep3: scratch
// of 3 W for the mask spread over the channels (so the channel loop vectorises).
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void maskRow(const uint8_t* __restrict m, const uint8_t* __restrict c, int W,
                                                      uint8_t* __restrict pm, uint8_t* __restrict pc,
                                                      uint8_t* __restrict keep3) {
  for (int u = 0; u < W; ++u) {
    const uint8_t k = static_cast<uint8_t>(m[u] != 0);
    pm[u] = k;
    keep3[3 * u] = keep3[3 * u + 1] = keep3[3 * u + 2] = static_cast<uint8_t>(-k);
  }
  for (int j = 0; j < 3 * W; ++j) pc[j] = c[j] & keep3[j];
}

// acc[i] += add[i] - sub[i] (sub may be null), for i < n.
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void runningSum(uint16_t* __restrict acc, const uint16_t* __restrict add,
                                                         const uint16_t* __restrict sub, int n) {
  if (add)
    for (int i = 0; i < n; ++i) acc[i] = static_cast<uint16_t>(acc[i] + add[i]);
  if (sub)
    for (int i = 0; i < n; ++i) acc[i] = static_cast<uint16_t>(acc[i] - sub[i]);
}
}  // namespace

void ContourExtractor::fillInvalid(const cv::Mat3b& colour, const cv::Mat1b& normal_valid, WorkerPool* pool) {
  // Pixels without a normal are filled, for edge detection only, with the mean colour of the
  // valid normals in their 5x5 window (integer sums, exact: the same numbers as box-filtering the
  // masked image); those with none are holes, marked as edges. Few invalid pixels: each one's
  // window summed where it is; many: every window's sums at once (5-wide row sums, then running
  // sums down the columns over a ring of the last 5 rows), a fixed cost. In bands of rows (each
  // with its own ring, started 2 rows above it): integer sums, the same in any order.
  const int W = colour.cols, H = colour.rows, hb = kFillHalf;
  filled_.create(H, W);
  holes_.create(H, W);
  const int bands = pool ? std::clamp(2 * pool->threads(), 1, std::min(kMaxBands, H)) : 1;
  if (fill_band_.size() < static_cast<size_t>(bands)) fill_band_.resize(static_cast<size_t>(bands));
  const auto forBands = [&](auto&& f) {
    if (pool && bands > 1) {
      pool->run(bands, [&](int b, int) { f(b, H * b / bands, H * (b + 1) / bands); });
    } else {
      for (int b = 0; b < bands; ++b) f(b, H * b / bands, H * (b + 1) / bands);
    }
  };
  int invalid_by_band[kMaxBands] = {};
  forBands([&](int b, int v0, int v1) {
    int invalid = 0;
    for (int v = v0; v < v1; ++v) {
      const uint8_t* m = normal_valid.ptr<uint8_t>(v);
      std::memcpy(filled_.ptr<uint8_t>(v), colour.ptr<uint8_t>(v), 3 * static_cast<size_t>(W));
      for (int u = 0; u < W; ++u) invalid += m[u] == 0;
    }
    invalid_by_band[b] = invalid;
  });
  int invalid = 0;
  for (int b = 0; b < bands; ++b) invalid += invalid_by_band[b];
  if (invalid < kDenseFillFraction * W * H) {
    forBands([&](int, int v0, int v1) {
      for (int v = v0; v < v1; ++v) {
        const uint8_t* m = normal_valid.ptr<uint8_t>(v);
        uint8_t* f = filled_.ptr<uint8_t>(v);
        uint8_t* hole = holes_.ptr<uint8_t>(v);
        std::memset(hole, 0, static_cast<size_t>(W));
        for (int u = 0; u < W; ++u) {
          if (m[u]) continue;
          int n = 0, s0 = 0, s1 = 0, s2 = 0;
          for (int y = std::max(0, v - hb); y <= std::min(H - 1, v + hb); ++y) {
            const uint8_t* my = normal_valid.ptr<uint8_t>(y);
            const uint8_t* cy = colour.ptr<uint8_t>(y);
            for (int x = std::max(0, u - hb); x <= std::min(W - 1, u + hb); ++x) {
              const int k = my[x] != 0;  // (no branch: a dropout's neighbours are a coin toss)
              n += k, s0 += k * cy[3 * x], s1 += k * cy[3 * x + 1], s2 += k * cy[3 * x + 2];
            }
          }
          if (n == 0) {
            hole[u] = 255;
            continue;
          }
          const float inv = 1.0f / static_cast<float>(n);
          f[3 * u] = cv::saturate_cast<uint8_t>(static_cast<float>(s0) * inv);
          f[3 * u + 1] = cv::saturate_cast<uint8_t>(static_cast<float>(s1) * inv);
          f[3 * u + 2] = cv::saturate_cast<uint8_t>(static_cast<float>(s2) * inv);
        }
      }
    });
    return;
  }
  forBands([&](int b, int v0, int v1) {
    FillBand& s = fill_band_[static_cast<size_t>(b)];
    // Ring of the last kFillBox rows' horizontal sums; the running window sums over them.
    const size_t row = static_cast<size_t>(W), row3 = 3 * row;
    s.ring_n.resize(kFillBox * row);
    s.ring_s.resize(kFillBox * row3);
    s.win_n.assign(row, 0);
    s.win_s.assign(row3, 0);
    s.pad_m.assign(row + 2 * hb, 0);
    s.pad_c.assign(row3 + 6 * hb, 0);
    s.inv3.resize(row3);
    s.fill3.resize(row3);
    const auto horizontal = [&](int y) {  // row y's sums into its ring slot
      maskRow(normal_valid.ptr<uint8_t>(y), colour.ptr<uint8_t>(y), W, s.pad_m.data() + hb, s.pad_c.data() + 3 * hb,
              s.fill3.data());
      const size_t slot = static_cast<size_t>(y % kFillBox);
      windowRow(s.pad_m.data(), s.pad_c.data(), W, s.ring_n.data() + slot * row, s.ring_s.data() + slot * row3);
    };
    const auto slotN = [&](int y) { return s.ring_n.data() + static_cast<size_t>(y % kFillBox) * row; };
    const auto slotS = [&](int y) { return s.ring_s.data() + static_cast<size_t>(y % kFillBox) * row3; };
    for (int y = std::max(0, v0 - hb); y < std::min(v0 + hb, H); ++y) {  // the window of row v0 but its last row
      horizontal(y);
      runningSum(s.win_n.data(), slotN(y), nullptr, W);
      runningSum(s.win_s.data(), slotS(y), nullptr, 3 * W);
    }
    for (int v = v0; v < v1; ++v) {
      if (v + hb < H) {  // row v + hb enters the window
        horizontal(v + hb);
        runningSum(s.win_n.data(), slotN(v + hb), nullptr, W);
        runningSum(s.win_s.data(), slotS(v + hb), nullptr, 3 * W);
      }
      // The window is rows [v - hb, v + hb]: fill row v's invalid pixels.
      fillRow(normal_valid.ptr<uint8_t>(v), s.win_n.data(), s.win_s.data(), W, filled_.ptr<uint8_t>(v),
              holes_.ptr<uint8_t>(v), s.inv3.data(), s.fill3.data());
      if (v - hb >= 0) {  // row v - hb leaves it
        runningSum(s.win_n.data(), nullptr, slotN(v - hb), W);
        runningSum(s.win_s.data(), nullptr, slotS(v - hb), 3 * W);
      }
    }
  });
}

void ContourExtractor::extract(const cv::Mat3b& colour, const cv::Mat1b& normal_valid,
                               std::vector<ImageRegion>& regions, WorkerPool* pool) {
  spare_.shrink(regions, 0);  // last frame's regions, their vectors' memory kept for this frame's
  const int W = colour.cols;
  const int H = colour.rows;
  if (W < 3 || H < 3) return;

  // 1. Fill dropouts for edge detection; mark large holes as edges (fillInvalid).
  fillInvalid(colour, normal_valid, pool);

  // 2. Optional sharpening, 3. Canny on the 3-channel image (OpenCV takes the strongest channel).
  const cv::Mat3b* src = &filled_;
  if (params_.sharpen) {
    const cv::Matx33f k(0, -1, 0, -1, 5, -1, 0, -1, 0);
    cv::filter2D(*src, sharpened_, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    src = &sharpened_;
  }
  canny_.apply(*src, params_.thresh1, params_.thresh2, edges_, pool);  // = cv::Canny(*src, edges_, thresh1, thresh2)
  cv::bitwise_or(edges_, holes_, edges_);  // no valid normal nearby: an edge

  // 4. Closing joins broken edges; 5. the frame closes regions at the image border.
  const int k = closingKernelFor(colour.size());
  // Outside the image neither grows nor erodes (as OpenCV's default border value for morphology:
  // -inf to the dilation, +inf to the erosion). With 0 outside, the erosion erased every edge
  // within k/2 of the border, and the regions an edge separates joined through that gap under
  // the 1-px frame (stairs_10's top tread, cut by the image's top edge, into the floor).
  morphology_.close(edges_, closed_, k, RectMorphology::Border::Ignore);
  if (params_.border > 0) {
    const int b = std::min({params_.border, W / 2, H / 2});
    closed_.rowRange(0, b).setTo(255);
    closed_.rowRange(H - b, H).setTo(255);
    closed_.colRange(0, b).setTo(255);
    closed_.colRange(W - b, W).setTo(255);
  }

  // 6. Contours with their full hierarchy: outer boundaries of edge blobs (even depth) and their
  // holes (odd depth) — the regions enclosed by edges; a region may contain edge blobs which
  // contain smaller regions. 7. Keep the large holes, simplify them; sorted by decreasing area
  // so that painting them in order leaves every pixel to the innermost region containing it.
  tracer_.trace(closed_, ContourRetrieval::Tree, contours_);  // = cv::findContours(RETR_TREE, CHAIN_APPROX_NONE)
  const double min_area = minAreaFor(colour.size());
  for (size_t i = 0; i < contours_.size(); ++i) {
    int depth = 0;
    for (int p = contours_.hierarchy(i)[3]; p >= 0; p = contours_.hierarchy(p)[3]) ++depth;
    if (depth % 2 == 0) continue;  // an outer contour (edge blob), not a region
    const PointSpan contour = contours_[i];
    const double area = chainArea(contour);
    if (area < min_area || area <= 0.0) continue;
    ImageRegion& r = spare_.append(regions);
    // Room for the longest contour so far (at least one around the whole image), so that the
    // pool's elements need not each grow to it one frame at a time.
    longest_contour_ = std::max({longest_contour_, contour.size(), static_cast<size_t>(2 * (W + H))});
    r.contour.reserve(longest_contour_);
    r.polygon.reserve(64);  // (more vertices than Douglas-Peucker leaves a region)
    r.refined.reserve(64);
    r.area_px = area;
    r.contour.assign(contour.begin(), contour.end());
  }
  // Each region's polygon (side by side on the pool's threads), then the degenerate ones dropped
  // in order.
  status_.resize(regions.size());
  const auto simplify = [&](int i, int) {
    ImageRegion& r = regions[static_cast<size_t>(i)];
    status_[static_cast<size_t>(i)] = simplifyContour(r.contour, r.area_px, params_, r.polygon, r.refined, &r.moves_undone);
    r.simple = status_[static_cast<size_t>(i)] == SimplifyStatus::Ok;
  };
  if (pool) {
    pool->run(static_cast<int>(regions.size()), simplify);
  } else {
    for (size_t i = 0; i < regions.size(); ++i) simplify(static_cast<int>(i), 0);
  }
  size_t kept = 0;
  for (size_t i = 0; i < regions.size(); ++i) {
    if (status_[i] == SimplifyStatus::Degenerate) continue;
    if (kept != i) std::swap(regions[kept], regions[i]);
    ++kept;
  }
  spare_.shrink(regions, kept);
  std::sort(regions.begin(), regions.end(),
            [](const ImageRegion& a, const ImageRegion& b) { return a.area_px > b.area_px; });
}

}  // namespace polygmap::perception
