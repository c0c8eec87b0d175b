// The voted outline (merge_shape "vote"): a map polygon's shape is the consensus of the frames
// that observed it, not their maximum. The union of noisy outlines grows by the extreme of the
// boundary noise (and keeps every frame's bleed past an edge); a per-cell vote keeps a cell when
// it was inside the observed polygon in at least vote_threshold of the frames that could see it.
//
// Each frame that observes the polygon votes per cell (cells whose centre lies in the frame
// polygon are "in it"; "near" = within vote_margin of those):
//   inside   in it, and the depth image agrees with the plane there: the measured depth is at
//            most vote_depth_margin farther and vote_occlusion_margin nearer than the plane point;
//   outside  in it but seen through (farther) or hidden (nearer: perception's outline reaches
//            behind the next riser, where the ray meets the riser before the plane — the riser
//            pixels next to a tread's back edge fit its plane and project past the edge); or not
//            in it, in view (projects into the image within range, valid depth, not nearer by
//            more than vote_depth_margin) and either seen through or near (the frame's edge
//            says the surface ends there — unless the cell projects within vote_border_px of
//            the image border, where the polygon ends because the image does);
//   none     otherwise: occluded, out of view, or far from this frame's polygon (another part of
//            an L-shaped landing seen separately) — so a tread leaving the image keeps its shape.
// Without a depth view every cell counts as in view and nothing is seen through: cells near the
// polygon vote, the others do not. With one, every cell the view can see is voted on, so a
// frame's bleed seen through later is voted out wherever it lies.
// "Farther/nearer by more than" a margin: by more than the larger of the margin and
// vote_noise_sigmas sigma(z) of the view's depth noise at the cell's plane depth z (beyond
// ~1.5 m the noise, not the margin, decides).
// The depth test bounds a perception outline's bleed past a convex edge (a tread's nose): beyond
// the edge the ray runs on to the riser or the tread below, farther than the plane point by
// e / cos(depression) for a cell e beyond the edge.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "polygmap/core/stage_clock.hpp"
#include "polygmap/mapping/polygon_map.hpp"
#include "polygmap/mapping/vote_kernels.hpp"
#include "polygmap/mapping/outer_border.hpp"
#include "polygmap/mapping/vote_outline.hpp"
#include "polygon_map_internal.hpp"

namespace polygmap::mapping {

namespace {

// Grows `r` (keeping its counts) to cover cells [x0, x1] x [y0, y1].
void grow(VoteRaster& r, int x0, int y0, int x1, int y1) {
  if (!r.empty()) {
    x0 = std::min(x0, r.x0);
    y0 = std::min(y0, r.y0);
    x1 = std::max(x1, r.x0 + r.width - 1);
    y1 = std::max(y1, r.y0 + r.height - 1);
    if (x0 == r.x0 && y0 == r.y0 && x1 == r.x0 + r.width - 1 && y1 == r.y0 + r.height - 1) return;
  }
  VoteRaster g;
  g.x0 = x0;
  g.y0 = y0;
  g.width = x1 - x0 + 1;
  g.height = y1 - y0 + 1;
  g.inside.assign(static_cast<size_t>(g.width) * g.height, 0);
  g.seen.assign(g.inside.size(), 0);
  const bool keep = r.keep.size() == r.inside.size() && !r.keep.empty();
  if (keep) g.keep.assign(g.inside.size(), 0);
  for (int j = 0; j < r.height; ++j) {
    const size_t src = static_cast<size_t>(j) * r.width;
    const size_t dst = static_cast<size_t>(j + r.y0 - g.y0) * g.width + (r.x0 - g.x0);
    std::copy_n(r.inside.begin() + src, r.width, g.inside.begin() + dst);
    std::copy_n(r.seen.begin() + src, r.width, g.seen.begin() + dst);
    if (keep) std::copy_n(r.keep.begin() + src, r.width, g.keep.begin() + dst);
  }
  g.anchor_x = r.anchor_x, g.anchor_y = r.anchor_y, g.has_anchor = r.has_anchor, g.anchor_area = r.anchor_area;
  g.border = std::move(r.border);  // (world cell indices and XY: the raster's origin does not enter)
  g.grown = std::move(r.grown);
  r = std::move(g);
}

// Halves every count (keeping the fractions) before a uint16 could overflow.
void rescale(VoteRaster& r) {
  for (size_t k = 0; k < r.seen.size(); ++k) {
    r.inside[k] = static_cast<uint16_t>(r.inside[k] / 2);
    r.seen[k] = static_cast<uint16_t>(r.seen[k] / 2);
  }
}

constexpr uint16_t kMaxCount = 60000;
constexpr int kSubCellSamples = 4;  // per outline edge (one per 5 cells, a 1 m nosing: one per 25 cm)

// The frame's depth view as the vote kernels read it.
ViewCamera viewCamera(const DepthView& v, const MapParams& p, int memory) {
  ViewCamera c;
  c.depth = v.depth->depth.ptr<float>(0);
  c.stride = static_cast<int>(v.depth->depth.step1());
  c.intrinsics = v.intrinsics;
  c.min_range = v.min_range, c.max_range = v.max_range;
  c.depth_margin = static_cast<float>(p.vote_depth_margin);
  c.occlusion_margin = static_cast<float>(p.vote_occlusion_margin);
  c.border_px = p.vote_border_px;
  c.noise_sigma_a = static_cast<float>(v.noise_sigma_a), c.noise_sigma_b = static_cast<float>(v.noise_sigma_b);
  c.noise_sigmas = static_cast<float>(p.vote_noise_sigmas);
  c.memory = memory;
  return c;
}

}  // namespace

void PolygonMap::addVotes(VoteRaster& dst, const VoteRaster& src) {
  if (src.empty()) return;
  dst.keep.clear();  // the sums' consensus is taken anew at the next outline
  dst.has_anchor = false;
  grow(dst, src.x0, src.y0, src.x0 + src.width - 1, src.y0 + src.height - 1);
  for (int j = 0; j < src.height; ++j) {
    for (int i = 0; i < src.width; ++i) {
      const size_t s = static_cast<size_t>(j) * src.width + i;
      const size_t d = static_cast<size_t>(j + src.y0 - dst.y0) * dst.width + (i + src.x0 - dst.x0);
      const uint32_t seen = uint32_t(dst.seen[d]) + src.seen[s];
      const uint32_t in = uint32_t(dst.inside[d]) + src.inside[s];
      dst.seen[d] = static_cast<uint16_t>(std::min<uint32_t>(seen, 65535));
      dst.inside[d] = static_cast<uint16_t>(std::min<uint32_t>(in, dst.seen[d]));
    }
  }
}

Ring2 PolygonMap::vote(MapPolygon& m, const Obs& o, bool& overflow) {
  overflow = false;
  const double res = params_.vote_res, margin = params_.vote_margin;
  const int bx0 = static_cast<int>(std::floor((o.lo.x() - margin) / res));
  const int by0 = static_cast<int>(std::floor((o.lo.y() - margin) / res));
  const int bx1 = static_cast<int>(std::floor((o.hi.x() + margin) / res));
  const int by1 = static_cast<int>(std::floor((o.hi.y() + margin) / res));
  VoteRaster& R = m.votes;
  {
    const long gx0 = R.empty() ? bx0 : std::min(R.x0, bx0), gy0 = R.empty() ? by0 : std::min(R.y0, by0);
    const long gx1 = R.empty() ? bx1 : std::max(R.x0 + R.width - 1, bx1), gy1 = R.empty() ? by1 : std::max(R.y0 + R.height - 1, by1);
    if ((gx1 - gx0 + 1) * (gy1 - gy0 + 1) > params_.vote_max_cells) {
      overflow = true;
      return {};
    }
  }
  grow(R, bx0, by0, bx1, by1);
  // The cells voted on: those of the polygon's box plus the margin, and with a depth view also
  // every cell it can see (a cell seen through is voted out wherever it is): the box of the
  // plane's footprint in the view, padded by 2 cells against rounding (outside both no cell gets
  // a vote). Without a view the box's rows are taken whole, one contiguous run.
  const DepthView* v = frame_view_;  // with an image of the intrinsics' size (addFrame checks), or null
  const bool have_view = v != nullptr;
  // Per cell: at `memory` votes both counts are halved (their fraction kept), so the newest
  // memory / 2 .. memory votes carry at least half the weight.
  const uint16_t memory = params_.vote_memory > 0 ? static_cast<uint16_t>(std::min(params_.vote_memory, int(kMaxCount))) : kMaxCount;
  Pose T_wc;  // the camera in the map's (drift-corrected) frame: the frame's polygons were
              // shifted by -drift in z, so is its camera
  ViewCamera cam;
  int rx0 = R.x0, ry0 = by0, rx1 = R.x0 + R.width - 1, ry1 = by1;
  if (have_view) {
    T_wc = v->T_world_cam;
    T_wc.translation.z() -= frame_drift_;
    cam = viewCamera(*v, params_, memory);
    rx0 = bx0, rx1 = bx1;
    Eigen::Vector2d lo, hi;
    if (viewFootprint(cam, T_wc.R(), T_wc.translation, o.n, o.d, lo, hi)) {
      // cells I whose centre (I + 1/2) res lies in [lo, hi], clamped to the raster before the cast
      const auto cell = [](double i, int lo_cell, int hi_cell) { return static_cast<int>(std::clamp(i, double(lo_cell), double(hi_cell))); };
      rx0 = std::min(rx0, cell(std::ceil(lo.x() / res - 0.5) - 2, R.x0, R.x0 + R.width - 1));
      rx1 = std::max(rx1, cell(std::floor(hi.x() / res - 0.5) + 2, R.x0, R.x0 + R.width - 1));
      ry0 = std::min(ry0, cell(std::ceil(lo.y() / res - 0.5) - 2, R.y0, R.y0 + R.height - 1));
      ry1 = std::max(ry1, cell(std::floor(hi.y() / res - 0.5) + 2, R.y0, R.y0 + R.height - 1));
    }
    rx0 = std::max(rx0, R.x0), ry0 = std::max(ry0, R.y0);
    rx1 = std::min(rx1, R.x0 + R.width - 1), ry1 = std::min(ry1, R.y0 + R.height - 1);
  }
  const int bw = rx1 - rx0 + 1, bh = ry1 - ry0 + 1;
  MapUpdateStats* st = frame_stats_;  // (null outside addFrame)
  std::optional<StageTimer> timer;
  timer.emplace(st ? &st->timings.vote : nullptr);
  if (st) st->voted_cells += bw * bh;

  // The frame polygon's cells: those whose centre lies inside it (even-odd scanline at the row
  // centres; OpenCV's fillPoly also fills the pixels its edges touch, a cell too many). `near`:
  // cells within vote_margin of them, where the frame's edge is evidence of where the surface ends.
  cv::Mat1b in_poly, near;
  {
    RowRuns runs;
    runs.width = bw;
    std::vector<double> xs;
    const size_t n = o.ring.size();
    for (int j = 0; j < bh; ++j, runs.endRow()) {
      const double y = (ry0 + j + 0.5) * res;
      xs.clear();
      for (size_t k = 0, prev = n - 1; k < n; prev = k++) {  // (no modulo: an integer division per edge and row)
        const Eigen::Vector2d& p = o.ring[prev];
        const Eigen::Vector2d& q = o.ring[k];
        if ((p.y() > y) != (q.y() > y)) xs.push_back(p.x() + (y - p.y()) / (q.y() - p.y()) * (q.x() - p.x()));
      }
      std::sort(xs.begin(), xs.end());
      // cells i with xs[k] <= (rx0 + i + 0.5) res < xs[k + 1]
      for (size_t k = 0; k + 1 < xs.size(); k += 2)
        runs.add(static_cast<int>(std::ceil(xs[k] / res - 0.5 - rx0)), static_cast<int>(std::ceil(xs[k + 1] / res - 0.5 - rx0)));
    }
    paintRuns(runs, in_poly);
    paintNearRuns(runs, static_cast<int>(std::round(margin / res)), near);  // a square: Chebyshev distance
  }

  // Visibility from the frame's depth view, in the map's frame: the plane point of cell (i, j)
  // and its camera coordinates are affine in (i, j).
  Eigen::Vector3d pc00 = Eigen::Vector3d::Zero(), a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  if (have_view) {
    const Pose T_cw = T_wc.inverse();
    const Eigen::Matrix3d Rcw = T_cw.rotation.toRotationMatrix();
    const double x = (rx0 + 0.5) * res, y = (ry0 + 0.5) * res;
    pc00 = T_cw * Eigen::Vector3d(x, y, (o.d - o.n.x() * x - o.n.y() * y) / o.n.z());
    a = Rcw * Eigen::Vector3d(res, 0.0, -o.n.x() / o.n.z() * res);
    b = Rcw * Eigen::Vector3d(0.0, res, -o.n.y() / o.n.z() * res);
  }
  uint16_t top = 0;
  const size_t first = static_cast<size_t>(ry0 - R.y0) * R.width + (rx0 - R.x0);  // the block's first cell
  if (!have_view) {
    top = voteWithoutView(bw * bh, memory, in_poly.ptr(0), near.ptr(0), R.inside.data() + first, R.seen.data() + first);
  } else {
    ViewRowVoter voter(cam);
    top = voter.voteBlock(pc00, a, b, bw, bh, in_poly.ptr(0), near.ptr(0), bw, R.inside.data() + first,
                          R.seen.data() + first, R.width);
  }
  const bool saturated = top >= kMaxCount;
  if (saturated) rescale(R);
  timer.emplace(st ? &st->timings.outline : nullptr);  // (the vote's time added)

  // Consensus: cells inside in >= threshold of their votes; the largest 8-connected region,
  // traced through its boundary cells' centres, simplified, then grown by half a cell to the
  // cells' outer edges, and (vote_subcell) each edge moved to where the fraction crosses the
  // threshold between cell centres (vote_outline.hpp).
  // Incremental: the consensus changes only where this frame voted (the block), so only there is
  // it taken anew; the region is re-traced along its border from where it was (outer_border.hpp),
  // which costs its border's length, not its raster's size. The whole raster is taken and
  // scanned for the largest region only without a previous region to follow, or when the
  // followed one has lost more than half its area (split, or voted out).
  long cells = 0;
  if (R.keep.size() != R.inside.size() || saturated) {
    R.keep.resize(R.inside.size());
    consensusMask(R.inside.size(), R.inside.data(), R.seen.data(), params_.vote_threshold, R.keep.data());
    cells += static_cast<long>(R.keep.size());
  } else {
    for (int j = 0; j < bh; ++j) {
      const size_t k = first + static_cast<size_t>(j) * R.width;
      consensusMask(bw, R.inside.data() + k, R.seen.data() + k, params_.vote_threshold, R.keep.data() + k);
    }
    cells += static_cast<long>(bw) * bh;
  }
  const MaskView mask{R.keep.data(), R.width, R.height, static_cast<size_t>(R.width)};
  std::vector<cv::Point> region;
  double region_area = 0.0;
  if (R.has_anchor) {
    region = outerBorderFrom(mask, cv::Point(R.anchor_x - R.x0, R.anchor_y - R.y0), &cells);
    region_area = region.empty() ? 0.0 : cv::contourArea(region);
    if (region_area < 0.5 * R.anchor_area) region.clear();
  }
  if (region.empty()) {
    const cv::Mat1b keep(R.height, R.width, R.keep.data());
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(keep, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cells += static_cast<long>(R.keep.size());
    region_area = 0.0;
    for (auto& c : contours) {
      const double ar = cv::contourArea(c);
      if (ar > region_area) {
        region_area = ar;
        region = std::move(c);
      }
    }
  }
  R.has_anchor = !region.empty() && region_area > 0.0;
  if (!R.has_anchor) return {};
  {
    // The next frame's seed: the middle of the longest run on the region's middle row, well
    // inside it (a cell on its border is voted out as often as in). A run of another region
    // there makes the next frame's trace come out small, and it scans the whole raster.
    int ylo = region.front().y, yhi = ylo, xlo = region.front().x, xhi = xlo;
    for (const cv::Point& p : region) ylo = std::min(ylo, p.y), yhi = std::max(yhi, p.y), xlo = std::min(xlo, p.x), xhi = std::max(xhi, p.x);
    const int y = (ylo + yhi) / 2;
    int best_len = 0, best_mid = region.front().x, run = 0;
    for (int x = xlo; x <= xhi + 1; ++x) {
      if (x <= xhi && mask.at(x, y)) {
        ++run;
      } else {
        if (run > best_len) best_len = run, best_mid = x - 1 - run / 2;
        run = 0;
      }
    }
    cells += xhi - xlo + 1;
    R.anchor_x = R.x0 + (best_len > 0 ? best_mid : region.front().x);
    R.anchor_y = R.y0 + (best_len > 0 ? y : region.front().y);
  }
  R.anchor_area = region_area;
  if (st) st->outline_cells += static_cast<int>(std::min<long>(cells, std::numeric_limits<int>::max()));
  // The simplified region grown to the cells' outer edges depends on its border alone: when that
  // is the last outline's (most frames, on most polygons), so is it.
  bool same = R.border.size() == 2 * region.size();
  for (size_t k = 0; same && k < region.size(); ++k) {
    same = R.border[2 * k] == R.x0 + region[k].x && R.border[2 * k + 1] == R.y0 + region[k].y;
  }
  if (!same) {
    R.border.resize(2 * region.size());
    for (size_t k = 0; k < region.size(); ++k) R.border[2 * k] = R.x0 + region[k].x, R.border[2 * k + 1] = R.y0 + region[k].y;
    std::vector<cv::Point> simple;
    cv::approxPolyDP(region, simple, std::max(0.75, params_.simplify_distance / res), true);
    R.grown.clear();
    if (simple.size() >= 3) {
      Ring2 ring;
      ring.reserve(simple.size());
      for (const auto& q : simple) ring.emplace_back((R.x0 + q.x + 0.5) * res, (R.y0 + q.y + 0.5) * res);
      if (signedArea(ring) < 0.0) std::reverse(ring.begin(), ring.end());
      R.grown = offsetXY(ring, 0.5 * res);
    }
  }
  if (R.grown.empty()) return {};
  if (params_.vote_subcell) return subCellOutline(R.grown, R, res, params_.vote_threshold, kSubCellSamples);
  return R.grown;
}

}  // namespace polygmap::mapping
