// The voted outline's raster kernels. The per-cell visibility vote (the rule: polygon_map_vote.cpp)
// on one raster row, in three steps: the span of cells that can project into the image (closed form, so cells
// out of view cost nothing), each cell's pixel and plane depth (vectorised), then the depth
// loads and the verdicts. Branch-free: with a branch on each loaded depth the loads waited on
// one another (mispredictions), which was most of the map update's cost with a view.
#include "polygmap/mapping/vote_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "polygmap/core/mask.hpp"
#include "../perception/simd.hpp"

namespace polygmap::mapping {

namespace {

// One cell's vote (voted, inside: 0 or 1): seen + voted, inside + inside, both halved (their
// fraction kept) when seen reaches `memory` (MapParams::vote_memory); a cell without a vote is
// left alone. Branch-free (the halving n >> 1 as n - ((n + 1) >> 1 & mask)), so the loops calling
// it vectorise. Returns seen where voted, else 0 (for the largest count).
POLYGMAP_INLINE int countVote(int voted, int inside, int memory, uint16_t& ins, uint16_t& seen) {
  const int seen_c = seen + voted, in_c = ins + inside;
  const int h = -(voted & (seen_c >= memory ? 1 : 0));
  const int seen_n = seen_c - (((seen_c + 1) >> 1) & h);
  ins = static_cast<uint16_t>(in_c - (((in_c + 1) >> 1) & h));
  seen = static_cast<uint16_t>(seen_n);
  return seen_n & -voted;
}

// Cells [0, n): a vote where seen_mask is set (0 / 255), "inside" where inside_mask is.
POLYGMAP_KERNEL_CLONES int countVotes(int n, int memory, const uint8_t* __restrict inside_mask,
                                      const uint8_t* __restrict seen_mask, uint16_t* __restrict ins,
                                      uint16_t* __restrict seen) {
  int top = 0;
  for (int i = 0; i < n; ++i) top = std::max(top, countVote(seen_mask[i] & 1, inside_mask[i] & 1, memory, ins[i], seen[i]));
  return top;
}

// Cells [i0, i1): cell i's plane point is p + i a + q (optical frame); its nearest pixel, whether
// in range and in the image (flag 1), at the image border (flag 2), and its depth.
POLYGMAP_KERNEL_CLONES void projectRow(const ViewCamera& c, const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& q, int i0, int i1, int* __restrict pix,
                                       int32_t* __restrict flags, float* __restrict plane_z) {
  // (Locals: the compiler cannot tell that the stores leave `c` alone.) The flags are 32-bit like
  // the pixel and depth outputs: GCC sizes the vector loop by the narrowest type, and with 8-bit
  // flags that was 32 cells at 256 bits, so a raster row of a few dozen cells ran mostly in the
  // scalar remainder (BM_MapUpdateWithView/200: 303 -> 271 us with 32-bit flags).
  const int stride = c.stride, width = c.intrinsics.width, height = c.intrinsics.height, bpx = c.border_px;
  const double W = width, H = height, fx = c.intrinsics.fx, fy = c.intrinsics.fy, cx = c.intrinsics.cx, cy = c.intrinsics.cy;
  const double min_range = c.min_range, max_range = c.max_range;
  const double ax = a.x(), ay = a.y(), az = a.z(), px0 = p.x(), py0 = p.y(), pz0 = p.z(), qx = q.x(), qy = q.y(), qz = q.z();
  for (int i = i0; i < i1; ++i) {
    const double px = px0 + i * ax + qx, py = py0 + i * ay + qy, pz = pz0 + i * az + qz;
    // The nearest pixel: truncation of x + 0.5 (positive inside the image), not lround (a libm
    // call per cell). Out of view: pixel 0, masked by flag 1.
    const double iz = 1.0 / pz;
    const double xu = fx * px * iz + cx + 0.5, xw = fy * py * iz + cy + 0.5;
    const bool ok = (pz >= min_range) & (pz <= max_range) & (xu >= 0.0) & (xw >= 0.0) & (xu < W) & (xw < H);
    const int u = static_cast<int>(ok ? xu : 0.0), w = static_cast<int>(ok ? xw : 0.0);
    const bool at_border = (u < bpx) | (w < bpx) | (u >= width - bpx) | (w >= height - bpx);
    pix[i] = w * stride + u;
    flags[i] = int(ok) | int(at_border) << 1;
    plane_z[i] = static_cast<float>(pz);
  }
}

// Cells [i0, i1) with their pixels from projectRow: the depth loads, then the verdicts and the
// count updates. Returns the largest `seen` of a voted cell.
POLYGMAP_KERNEL_CLONES int voteInView(const ViewCamera& c, int i0, int i1, const int* __restrict pix,
                                      const int32_t* __restrict flags, const float* __restrict plane_z,
                                      float* __restrict measured, const uint8_t* __restrict in_poly,
                                      const uint8_t* __restrict near, uint16_t* __restrict ins, uint16_t* __restrict seen) {
  const float* __restrict depth = c.depth;
  const float min_range = c.min_range, max_range = c.max_range, dm0 = c.depth_margin, dh0 = c.occlusion_margin;
  const float ks = c.noise_sigmas, na = c.noise_sigma_a, nb = c.noise_sigma_b;
  const int memory = c.memory;
  for (int i = i0; i < i1; ++i) measured[i] = depth[pix[i]];
  int top = 0;
  for (int i = i0; i < i1; ++i) {
    const float z = measured[i], pz = plane_z[i], e = z - pz;
    // The margins, at least ks sigma of the depth noise at the plane's depth: with fixed margins
    // a far cell's vote was a coin toss (sigma 2 cm at 4 m against a 12 mm margin: "seen
    // through" or "hidden" on a third of the frames each), its consensus dithered, and the
    // far floor's outline ran to thousands of vertices.
    const float sigma = ks * (na + nb * pz * pz), dm = std::max(dm0, sigma), dh = std::max(dh0, sigma);
    // in view: valid and not nearer than the plane by more than dm (occluded); through: farther
    // by more than dm; hidden: nearer by more than dh. (0/1 ints from ?:, the form GCC vectorises.)
    const int valid = (flags[i] & 1) & (z >= min_range ? 1 : 0) & (z <= max_range ? 1 : 0);
    const int in_view = valid & (e >= -dm ? 1 : 0), through = valid & (e > dm ? 1 : 0), hidden = valid & (e < -dh ? 1 : 0);
    const int in_it = in_poly[i] & 1, is_near = near[i] & 1, at_border = flags[i] >> 1;
    // In the polygon: a vote, inside unless seen through or hidden. Not in it: "outside" where in
    // view and either seen through or near it (unless the image's border made that edge).
    const int voted = in_it | (in_view & (through | (is_near & (at_border ^ 1))));
    const int inside = in_it & ((through | hidden) ^ 1);
    top = std::max(top, countVote(voted, inside, memory, ins[i], seen[i]));
  }
  return top;
}

POLYGMAP_KERNEL_CLONES void consensusKernel(size_t n, const uint16_t* __restrict in, const uint16_t* __restrict sn,
                                            uint32_t thr, uint8_t* __restrict k) {
  for (size_t i = 0; i < n; ++i) k[i] = static_cast<uint8_t>(-((in[i] > 0) & (uint32_t(in[i]) * 1024u >= thr * sn[i])));
}

}  // namespace

// Each bound of the per-cell test (the range; 0 <= u + 1/2 < width and the same for v, times the
// depth, which the range keeps positive) is linear in i: alpha + beta i >= 0.
void ViewRowVoter::viewSpan(const ViewCamera& c, const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& q, int n, int& i0, int& i1) {
  double lo = 0.0, hi = n - 1.0;
  const auto atLeastZero = [&](double alpha, double beta) {
    if (beta > 0.0) lo = std::max(lo, -alpha / beta);
    else if (beta < 0.0) hi = std::min(hi, -alpha / beta);
    else if (!(alpha >= 0.0)) hi = -1.0;
  };
  const Eigen::Vector3d r = p + q;
  const CameraIntrinsics& K = c.intrinsics;
  const double W = K.width, H = K.height, u0 = K.cx + 0.5, v0 = K.cy + 0.5;
  atLeastZero(r.z() - std::max(double(c.min_range), 1e-6), a.z());
  atLeastZero(c.max_range - r.z(), -a.z());
  atLeastZero(K.fx * r.x() + u0 * r.z(), K.fx * a.x() + u0 * a.z());
  atLeastZero(-K.fx * r.x() + (W - u0) * r.z(), -K.fx * a.x() + (W - u0) * a.z());
  atLeastZero(K.fy * r.y() + v0 * r.z(), K.fy * a.y() + v0 * a.z());
  atLeastZero(-K.fy * r.y() + (H - v0) * r.z(), -K.fy * a.y() + (H - v0) * a.z());
  if (!(lo <= hi)) {  // (also when a bound is NaN)
    i0 = i1 = 0;
    return;
  }
  i0 = std::max(0, static_cast<int>(std::floor(lo)) - 1);
  i1 = std::min(n, static_cast<int>(std::ceil(hi)) + 2);
}

uint16_t ViewRowVoter::vote(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& q, int n,
                            const uint8_t* in_poly, const uint8_t* near, uint16_t* inside, uint16_t* seen) {
  // One row: the block's row 0 with offset q (p + q as its origin).
  return voteBlock(p + q, a, Eigen::Vector3d::Zero(), n, 1, in_poly, near, 0, inside, seen, 0);
}

uint16_t ViewRowVoter::voteBlock(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, int n,
                                 int rows, const uint8_t* in_poly, const uint8_t* near, size_t mask_stride,
                                 uint16_t* inside, uint16_t* seen, size_t count_stride) {
  if (n <= 0 || rows <= 0) return 0;
  const size_t cells = static_cast<size_t>(n) * rows;
  if (pix_.size() < cells) {
    pix_.resize(cells);
    flags_.resize(cells);
    plane_z_.resize(cells);
    measured_.resize(cells);
  }
  spans_.resize(rows);
  for (int j = 0; j < rows; ++j) {
    const Eigen::Vector3d q = double(j) * b;
    int i0 = 0, i1 = 0;
    viewSpan(c_, p, a, q, n, i0, i1);
    if (i0 >= i1) i0 = i1 = n;
    spans_[j] = {i0, i1};
    const size_t o = static_cast<size_t>(j) * n;
    projectRow(c_, p, a, q, i0, i1, pix_.data() + o, flags_.data() + o, plane_z_.data() + o);
    for (int i = i0; i < i1; ++i) __builtin_prefetch(c_.depth + pix_[o + i]);
  }
  int top = 0;
  for (int j = 0; j < rows; ++j) {
    const auto [i0, i1] = spans_[j];
    const size_t o = static_cast<size_t>(j) * n, m = j * mask_stride, c = j * count_stride;
    const uint8_t *in = in_poly + m, *nr = near + m;
    uint16_t *ins = inside + c, *sn = seen + c;
    // Out of view: a vote "inside" where in the polygon, none elsewhere.
    top = std::max(top, countVotes(i0, c_.memory, in, in, ins, sn));
    top = std::max(top, voteInView(c_, i0, i1, pix_.data() + o, flags_.data() + o, plane_z_.data() + o,
                                   measured_.data() + o, in, nr, ins, sn));
    top = std::max(top, countVotes(n - i1, c_.memory, in + i1, in + i1, ins + i1, sn + i1));
  }
  return static_cast<uint16_t>(top);
}

bool viewFootprint(const ViewCamera& c, const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& t_wc, const Eigen::Vector3d& n,
                   double d, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  // The frustum's corners: k = 0..3 the image corners at the near depth, k + 4 at the far one.
  Eigen::Vector3d corner[8];
  double side[8];  // n . x - d
  const double us[2] = {-0.5, c.intrinsics.width - 0.5}, vs[2] = {-0.5, c.intrinsics.height - 0.5};
  const double zs[2] = {std::max(double(c.min_range), 1e-6), double(c.max_range)};
  for (int f = 0; f < 2; ++f)
    for (int k = 0; k < 4; ++k) {
      const double u = us[k == 1 || k == 2], v = vs[k >= 2], z = zs[f];
      corner[4 * f + k] = R_wc * c.intrinsics.backProject(u, v, z) + t_wc;
      side[4 * f + k] = n.dot(corner[4 * f + k]) - d;
    }
  lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  const auto add = [&](const Eigen::Vector3d& x) {
    lo = lo.cwiseMin(x.head<2>());
    hi = hi.cwiseMax(x.head<2>());
  };
  for (int k = 0; k < 8; ++k)
    if (side[k] == 0.0) add(corner[k]);
  // Edges: around the near face, around the far face, and near corner k to far corner k.
  for (int e = 0; e < 12; ++e) {
    const int a = e < 4 ? e : e < 8 ? 4 + (e - 4) : e - 8;
    const int b = e < 4 ? (e + 1) % 4 : e < 8 ? 4 + (e - 3) % 4 : e - 4;
    if ((side[a] < 0.0 && side[b] > 0.0) || (side[a] > 0.0 && side[b] < 0.0))
      add(corner[a] + (corner[b] - corner[a]) * (side[a] / (side[a] - side[b])));
  }
  return lo.x() <= hi.x() && lo.y() <= hi.y();
}

void consensusMask(size_t n, const uint16_t* inside, const uint16_t* seen, double threshold, uint8_t* keep) {
  // in >= threshold * seen in fixed point (threshold in 1/1024).
  consensusKernel(n, inside, seen, static_cast<uint32_t>(std::lround(threshold * 1024.0)), keep);
}

uint16_t voteWithoutView(int n, int memory, const uint8_t* in_poly, const uint8_t* near, uint16_t* inside,
                         uint16_t* seen) {
  return static_cast<uint16_t>(countVotes(n, memory, in_poly, near, inside, seen));
}

void RowRuns::add(int begin, int end) {
  begin = std::max(begin, 0);
  end = std::min(end, width);
  if (begin < end) runs.emplace_back(begin, end);
}

void paintRuns(const RowRuns& r, cv::Mat1b& mask) {
  zeroMask(r.rows(), r.width, mask);
  for (int j = 0; j < r.rows(); ++j)
    for (int k = r.first[j]; k < r.first[j + 1]; ++k) std::fill(mask[j] + r.runs[k].first, mask[j] + r.runs[k].second, uchar(255));
}

void paintNearRuns(const RowRuns& r, int k, cv::Mat1b& mask) {
  const int h = r.rows(), w = r.width;
  k = std::max(k, 0);
  zeroMask(h, w, mask);
  if (h == 0 || w <= 0) return;
  // Column counts over a sliding window of 2k + 1 rows: row j + k's runs, widened by k, enter
  // as row J = j is painted, row j - k - 1's leave; a cell is near where its count is positive.
  // O(cells + runs), whatever k (a per-row merge of the window's runs sorted them every row).
  thread_local std::vector<uint16_t> count;
  count.assign(static_cast<size_t>(w), 0);
  const auto addRow = [&](int row, int delta) {
    if (row < 0 || row >= h) return;
    for (int q = r.first[row]; q < r.first[row + 1]; ++q) {
      const int b = std::max(r.runs[q].first - k, 0), e = std::min(r.runs[q].second + k, w);
      for (int x = b; x < e; ++x) count[x] = static_cast<uint16_t>(count[x] + delta);
    }
  };
  const int kk = std::min(k, h);  // rows beyond the raster never enter
  for (int j = 0; j < kk; ++j) addRow(j, 1);
  for (int j = 0; j < h; ++j) {
    addRow(j + k, 1);
    addRow(j - k - 1, -1);
    uchar* row = mask[j];
    const uint16_t* c = count.data();
    for (int x = 0; x < w; ++x) row[x] = static_cast<uchar>(-(c[x] > 0));
  }
}

}  // namespace polygmap::mapping
