// ViewRowVoter against the voted outline's visibility rule written plainly, per cell and with
// branches (polygon_map_vote.cpp states it): the same counts, cell for cell, on random rows that
// run into and out of the image, behind the camera and out of range, over random depths.
#include "polygmap/mapping/vote_kernels.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

using namespace polygmap::mapping;
using polygmap::CameraIntrinsics;

namespace {

constexpr int kW = 64, kH = 48;

struct Fixture {
  std::vector<float> depth;
  ViewCamera cam;
  explicit Fixture(std::mt19937& rng) : depth(static_cast<size_t>(kW) * kH) {
    std::uniform_real_distribution<float> z(0.1f, 3.5f), kind(0.0f, 1.0f);
    for (float& d : depth) {
      const float k = kind(rng);
      d = k < 0.1f ? 0.0f : k < 0.15f ? std::numeric_limits<float>::quiet_NaN() : z(rng);
    }
    cam.depth = depth.data();
    cam.stride = kW;
    cam.intrinsics = CameraIntrinsics{kW, kH, 50.0, 45.0, 31.5, 23.5};  // width, height, fx, fy, cx, cy
    cam.min_range = 0.25f;
    cam.max_range = 3.0f;
    cam.depth_margin = 0.012f;
    cam.occlusion_margin = 0.05f;
    // Noise margins (3 sigma: 24 mm at 1 m, 78 mm at 2 m) above the fixed ones beyond ~0.6 m
    // (depth margin) and ~1.6 m (occlusion), so that they decide many of the random cells.
    cam.noise_sigma_a = 0.002f, cam.noise_sigma_b = 0.006f, cam.noise_sigmas = 3.0f;
    cam.border_px = 3;
    cam.memory = 7;
  }
};

struct Row {
  Eigen::Vector3d p, a, q;
};

// A row of cells that sweeps across the view: it starts somewhere around the camera (possibly
// behind it or beyond the range) and steps 1-6 cm a cell in a random direction.
Row randomRow(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Row r;
  r.p = Eigen::Vector3d(1.5 * u(rng), 1.2 * u(rng), 1.6 + 1.8 * u(rng));
  r.a = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized() * (0.035 + 0.025 * u(rng));
  r.q = Eigen::Vector3d(0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng));
  return r;
}

// Whether cell i's plane point projects into the image within range, and its pixel.
bool pixelOf(const ViewCamera& c, const Eigen::Vector3d& pt, int& u, int& w) {
  if (!(pt.z() >= c.min_range && pt.z() <= c.max_range)) return false;
  const Eigen::Vector2d px = c.intrinsics.project(pt);
  u = static_cast<int>(std::lround(px.x()));
  w = static_cast<int>(std::lround(px.y()));
  return u >= 0 && w >= 0 && u < c.intrinsics.width && w < c.intrinsics.height;
}

// The rule, per cell, as polygon_map_vote.cpp states it.
uint16_t plainVote(const ViewCamera& c, const Row& r, int n, const uint8_t* in_poly, const uint8_t* near,
                   uint16_t* inside, uint16_t* seen) {
  uint16_t top = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d pt = r.p + i * r.a + r.q;
    int verdict = in_poly[i] ? 2 : (near[i] ? 1 : 0);  // 0: none, 1: outside, 2: inside
    bool in_view = false, through = false, hidden = false, at_border = false;
    int u = 0, w = 0;
    if (pixelOf(c, pt, u, w)) {
      at_border = u < c.border_px || w < c.border_px || u >= c.intrinsics.width - c.border_px || w >= c.intrinsics.height - c.border_px;
      const float z = c.depth[w * c.stride + u];
      if (z >= c.min_range && z <= c.max_range) {
        const float pz = static_cast<float>(pt.z()), e = z - pz;
        const float sigma = c.noise_sigmas * (c.noise_sigma_a + c.noise_sigma_b * pz * pz);
        const float depth_margin = std::max(c.depth_margin, sigma), occlusion_margin = std::max(c.occlusion_margin, sigma);
        in_view = !(e < -depth_margin);
        through = e > depth_margin;
        hidden = e < -occlusion_margin;
      }
    }
    if (in_poly[i]) verdict = (through || hidden) ? 1 : 2;
    else if (!in_view) verdict = 0;
    else if (through) verdict = 1;
    else if (at_border) verdict = 0;
    if (verdict == 0) continue;
    ++seen[i];
    if (verdict == 2) ++inside[i];
    if (seen[i] >= c.memory) {
      seen[i] = static_cast<uint16_t>(seen[i] / 2);
      inside[i] = static_cast<uint16_t>(inside[i] / 2);
    }
    top = std::max(top, seen[i]);
  }
  return top;
}

}  // namespace

TEST(ViewRowVoter, SpanHoldsEveryCellThatProjectsIntoTheImageAndLittleMore) {
  std::mt19937 rng(11);
  Fixture f(rng);
  const int n = 150;
  int clipped = 0, empty = 0, partial = 0;
  for (int t = 0; t < 4000; ++t) {
    const Row r = randomRow(rng);
    int i0 = -1, i1 = -1;
    ViewRowVoter::viewSpan(f.cam, r.p, r.a, r.q, n, i0, i1);
    ASSERT_LE(0, i0);
    ASSERT_LE(i0, i1);
    ASSERT_LE(i1, n);
    int count = 0;
    for (int i = 0; i < n; ++i) {
      int u = 0, w = 0;
      if (!pixelOf(f.cam, r.p + i * r.a + r.q, u, w)) continue;
      ++count;
      ASSERT_GE(i, i0) << "row " << t << " cell " << i;
      ASSERT_LT(i, i1) << "row " << t << " cell " << i;
    }
    EXPECT_LE(i1 - i0, count + 4) << "row " << t;  // the projection is one interval of cells
    clipped += i1 - i0 < n;
    empty += i0 == i1;
    partial += count > 0 && count < n;
  }
  // The rows do exercise the clipping: many cross the image's edges, many miss it.
  EXPECT_GT(partial, 400);
  EXPECT_GT(empty, 400);
  EXPECT_GT(clipped, 3000);
}

TEST(ViewRowVoter, VotesAsThePlainRuleCellForCell) {
  std::mt19937 rng(5);
  Fixture f(rng);
  const int n = 137;
  std::uniform_int_distribution<int> mask(0, 3), count(0, 6);
  ViewRowVoter voter(f.cam);
  long votes_inside = 0, votes_outside = 0, none = 0, halved = 0, noise_decided = 0;
  ViewCamera fixed = f.cam;  // the same view without the noise margins
  fixed.noise_sigmas = 0.0f;
  for (int t = 0; t < 3000; ++t) {
    std::vector<uint8_t> in_poly(n), near(n);
    std::vector<uint16_t> ins(n), seen(n);
    for (int i = 0; i < n; ++i) {
      const int m = mask(rng);
      in_poly[i] = m == 0 ? 255 : 0;
      near[i] = m <= 1 ? 255 : 0;
      seen[i] = static_cast<uint16_t>(count(rng));
      ins[i] = static_cast<uint16_t>(std::uniform_int_distribution<int>(0, seen[i])(rng));
    }
    std::vector<uint16_t> ins_ref = ins, seen_ref = seen;
    // Each row votes twice (a second frame), so the counts also reach `memory` and are halved.
    for (int k = 0; k < 2; ++k) {
      const Row r = randomRow(rng);
      const std::vector<uint16_t> before_ins = ins_ref, before_seen = seen_ref;
      std::vector<uint16_t> ins_fixed = ins_ref, seen_fixed = seen_ref;
      plainVote(fixed, r, n, in_poly.data(), near.data(), ins_fixed.data(), seen_fixed.data());
      const uint16_t top_ref = plainVote(f.cam, r, n, in_poly.data(), near.data(), ins_ref.data(), seen_ref.data());
      for (int i = 0; i < n; ++i) noise_decided += ins_fixed[i] != ins_ref[i] || seen_fixed[i] != seen_ref[i];
      const uint16_t top = voter.vote(r.p, r.a, r.q, n, in_poly.data(), near.data(), ins.data(), seen.data());
      ASSERT_EQ(top, top_ref) << "row " << t;
      for (int i = 0; i < n; ++i) {
        ASSERT_EQ(ins[i], ins_ref[i]) << "row " << t << " cell " << i;
        ASSERT_EQ(seen[i], seen_ref[i]) << "row " << t << " cell " << i;
        if (seen_ref[i] < before_seen[i]) ++halved;
        else if (seen_ref[i] == before_seen[i]) ++none;
        else if (ins_ref[i] > before_ins[i]) ++votes_inside;
        else ++votes_outside;
      }
    }
  }
  // Every kind of verdict occurs, many times.
  EXPECT_GT(votes_inside, 10000);
  EXPECT_GT(votes_outside, 10000);
  EXPECT_GT(none, 10000);
  EXPECT_GT(halved, 10000);
  // ... and the noise margins decide many of them.
  EXPECT_GT(noise_decided, 1000);
}

// A block of rows (row j at offset j b) inside larger rasters, voted at once: the counts of
// every row as the plain rule gives them row by row, and the cells between the rows' ends and
// the rasters' strides untouched.
TEST(ViewRowVoter, ABlockVotesAsItsRowsOneByOne) {
  std::mt19937 rng(13);
  Fixture f(rng);
  ViewRowVoter voter(f.cam);
  std::uniform_int_distribution<int> mask(0, 3), count(0, 6), size(1, 40), pad(0, 9);
  long voted = 0;
  for (int t = 0; t < 300; ++t) {
    const int n = size(rng), rows = size(rng);
    const size_t mask_stride = n + pad(rng), count_stride = n + pad(rng);
    std::vector<uint8_t> in_poly(mask_stride * rows), near(mask_stride * rows);
    std::vector<uint16_t> ins(count_stride * rows), seen(count_stride * rows);
    for (size_t i = 0; i < in_poly.size(); ++i) {
      const int m = mask(rng);
      in_poly[i] = m == 0 ? 255 : 0;
      near[i] = m <= 1 ? 255 : 0;
    }
    for (size_t i = 0; i < seen.size(); ++i) {
      seen[i] = static_cast<uint16_t>(count(rng));
      ins[i] = static_cast<uint16_t>(std::uniform_int_distribution<int>(0, seen[i])(rng));
    }
    const Row r = randomRow(rng);
    const Eigen::Vector3d b = Eigen::Vector3d(r.a.y(), -r.a.x(), 0.3 * r.a.z());  // across the rows
    std::vector<uint16_t> ins_ref = ins, seen_ref = seen;
    uint16_t top_ref = 0;
    for (int j = 0; j < rows; ++j) {
      const Row rj{r.p, r.a, double(j) * b};
      top_ref = std::max(top_ref, plainVote(f.cam, rj, n, in_poly.data() + j * mask_stride, near.data() + j * mask_stride,
                                            ins_ref.data() + j * count_stride, seen_ref.data() + j * count_stride));
    }
    const uint16_t top = voter.voteBlock(r.p, r.a, b, n, rows, in_poly.data(), near.data(), mask_stride, ins.data(),
                                         seen.data(), count_stride);
    ASSERT_EQ(top, top_ref) << "block " << t;
    for (size_t i = 0; i < seen.size(); ++i) {
      ASSERT_EQ(ins[i], ins_ref[i]) << "block " << t << " cell " << i;
      ASSERT_EQ(seen[i], seen_ref[i]) << "block " << t << " cell " << i;
    }
    for (int j = 0; j < rows; ++j)
      for (int i = 0; i < n; ++i) voted += seen_ref[j * count_stride + i] != 0;
  }
  EXPECT_GT(voted, 20000);
}

TEST(RowRuns, NearRunsEqualOpenCVsRectangleDilationOfTheRuns) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> size(1, 90), radius(0, 7), coin(0, 3);
  long painted = 0, grown = 0;
  for (int t = 0; t < 400; ++t) {
    RowRuns runs;
    runs.width = size(rng);
    const int rows = size(rng);
    // Per row 0-3 disjoint runs in order (a polygon's scanline spans, some reaching past the
    // raster's sides, which add clips), rows of none between.
    for (int j = 0; j < rows; ++j, runs.endRow()) {
      int x = std::uniform_int_distribution<int>(-5, runs.width / 2)(rng);
      for (int k = 0, nk = coin(rng); k < nk; ++k) {
        const int len = std::uniform_int_distribution<int>(0, 25)(rng);
        runs.add(x, x + len);
        x += len + 1 + coin(rng) * 4;
      }
    }
    ASSERT_EQ(runs.rows(), rows);
    const int k = radius(rng);
    cv::Mat1b in, ours, theirs;
    paintRuns(runs, in);
    ASSERT_EQ(in.size(), cv::Size(runs.width, rows));
    for (int j = 0; j < rows; ++j)  // every run painted, nothing else
      for (int i = 0, r = runs.first[j]; i < runs.width; ++i) {
        while (r < runs.first[j + 1] && runs.runs[r].second <= i) ++r;
        const bool on = r < runs.first[j + 1] && runs.runs[r].first <= i;
        ASSERT_EQ(in(j, i), on ? 255 : 0);
      }
    paintNearRuns(runs, k, ours);
    cv::dilate(in, theirs, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * k + 1, 2 * k + 1)));
    ASSERT_EQ(ours.size(), in.size());
    ASSERT_EQ(cv::countNonZero(ours != theirs), 0) << "trial " << t << ", " << runs.width << " x " << rows << ", k " << k;
    painted += cv::countNonZero(in);
    grown += cv::countNonZero(ours) - cv::countNonZero(in);
  }
  EXPECT_GT(painted, 20000);
  EXPECT_GT(grown, 20000);
}

// The consensus: kept where inside >= threshold x seen (and inside > 0), exactly at the
// threshold's 1/1024 steps, and never for a cell without votes.
TEST(ConsensusMask, KeepsTheCellsInsideInAtLeastTheThresholdOfTheirVotes) {
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> count(0, 40);
  const int n = 5000;
  std::vector<uint16_t> ins(n), seen(n);
  for (int i = 0; i < n; ++i) {
    seen[i] = static_cast<uint16_t>(count(rng));
    ins[i] = static_cast<uint16_t>(std::uniform_int_distribution<int>(0, seen[i])(rng));
  }
  seen[0] = ins[0] = 0;       // no votes
  seen[1] = 10, ins[1] = 5;   // exactly half
  seen[2] = 10, ins[2] = 4;   // just under
  seen[3] = 60000, ins[3] = 30000;  // large counts do not overflow
  for (const double threshold : {0.5, 0.3, 0.75}) {
    std::vector<uint8_t> keep(n, 7);
    consensusMask(n, ins.data(), seen.data(), threshold, keep.data());
    const long thr = std::lround(threshold * 1024.0);
    int kept = 0;
    for (int i = 0; i < n; ++i) {
      const bool want = ins[i] > 0 && long(ins[i]) * 1024 >= thr * long(seen[i]);
      ASSERT_EQ(keep[i], want ? 255 : 0) << "cell " << i << " threshold " << threshold;
      kept += want;
    }
    EXPECT_GT(kept, 500);
    EXPECT_LT(kept, n - 500);
  }
  std::vector<uint8_t> keep(4);
  consensusMask(4, ins.data(), seen.data(), 0.5, keep.data());
  EXPECT_EQ(keep[0], 0);
  EXPECT_EQ(keep[1], 255);
  EXPECT_EQ(keep[2], 0);
  EXPECT_EQ(keep[3], 255);
}

TEST(VoteWithoutView, CountsAndHalvesAsThePlainRule) {
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> mask(0, 2), count(0, 9);
  const int n = 1000, memory = 8;
  std::vector<uint8_t> in_poly(n), near(n);
  std::vector<uint16_t> ins(n), seen(n);
  for (int i = 0; i < n; ++i) {
    const int m = mask(rng);
    in_poly[i] = m == 0 ? 255 : 0;
    near[i] = m <= 1 ? 255 : 0;  // in the polygon implies near it
    // Counts below memory, except some cells far from the polygon above it (as after two map
    // polygons' votes were summed): a cell without a vote is left alone.
    seen[i] = static_cast<uint16_t>(m == 2 && i % 7 == 0 ? memory + 3 : std::min(count(rng), memory - 1));
    ins[i] = static_cast<uint16_t>(std::uniform_int_distribution<int>(0, seen[i])(rng));
  }
  std::vector<uint16_t> ins_ref = ins, seen_ref = seen;
  uint16_t top_ref = 0;
  int halved = 0;
  for (int i = 0; i < n; ++i) {
    if (in_poly[i]) ++ins_ref[i];
    if (!near[i]) continue;
    ++seen_ref[i];
    if (seen_ref[i] >= memory) {
      seen_ref[i] = static_cast<uint16_t>(seen_ref[i] / 2);
      ins_ref[i] = static_cast<uint16_t>(ins_ref[i] / 2);
      ++halved;
    }
    top_ref = std::max(top_ref, seen_ref[i]);
  }
  EXPECT_EQ(voteWithoutView(n, memory, in_poly.data(), near.data(), ins.data(), seen.data()), top_ref);
  EXPECT_EQ(ins, ins_ref);
  EXPECT_EQ(seen, seen_ref);
  EXPECT_GT(halved, 50);
  for (int i = 0; i < n; i += 7) {
    if (near[i]) continue;
    EXPECT_EQ(seen[i], memory + 3) << i;
  }
}

TEST(ViewFootprint, HoldsEveryPlanePointTheViewSeesAndLittleMore) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Fixture f(rng);  // 64 x 48, depths 0.25-3 m
  int seen_planes = 0, missed_planes = 0;
  for (int t = 0; t < 300; ++t) {
    // A camera 0.5-1.5 m up looking forward and 20-80 deg down, yawed anyhow; a plane at most
    // 25 deg from horizontal, 0-1.2 m high.
    const double yaw = M_PI * u(rng), pitch = (50.0 + 30.0 * u(rng)) * M_PI / 180.0;
    const Eigen::Vector3d fwd(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch), -std::sin(pitch));
    const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Matrix3d R_wc;
    R_wc.col(0) = right;  // optical x: right, y: down, z: forward
    R_wc.col(2) = fwd;
    R_wc.col(1) = fwd.cross(right);
    const Eigen::Vector3d t_wc(u(rng), u(rng), 1.0 + 0.5 * u(rng));
    const Eigen::Vector3d n = Eigen::Vector3d(0.45 * u(rng), 0.45 * u(rng), 1.0).normalized();
    const double d = n.dot(Eigen::Vector3d(0.0, 0.0, 0.6 + 0.6 * u(rng)));
    Eigen::Vector2d lo, hi;
    const bool any = viewFootprint(f.cam, R_wc, t_wc, n, d, lo, hi);
    // Plane points on a 2 cm grid over 8 x 8 m around the camera: those in view lie in the box.
    Eigen::Vector2d vlo = Eigen::Vector2d::Constant(1e9), vhi = -vlo;
    int in_view = 0;
    for (double x = t_wc.x() - 4.0; x <= t_wc.x() + 4.0; x += 0.02)
      for (double y = t_wc.y() - 4.0; y <= t_wc.y() + 4.0; y += 0.02) {
        const Eigen::Vector3d p(x, y, (d - n.x() * x - n.y() * y) / n.z());
        int pu = 0, pw = 0;
        if (!pixelOf(f.cam, R_wc.transpose() * (p - t_wc), pu, pw)) continue;
        ++in_view;
        ASSERT_TRUE(any) << "trial " << t;
        ASSERT_GE(x, lo.x() - 1e-9) << "trial " << t;
        ASSERT_LE(x, hi.x() + 1e-9) << "trial " << t;
        ASSERT_GE(y, lo.y() - 1e-9) << "trial " << t;
        ASSERT_LE(y, hi.y() + 1e-9) << "trial " << t;
        vlo = vlo.cwiseMin(Eigen::Vector2d(x, y));
        vhi = vhi.cwiseMax(Eigen::Vector2d(x, y));
      }
    if (in_view > 250) {
      ++seen_planes;
      // Tight: the box is the footprint's, to the grid step plus the half pixel of the border
      // (3.3 cm at 3 m with fy = 45), stretched on a plane the rays graze.
      EXPECT_LT((vlo - lo).cwiseAbs().maxCoeff(), 0.10) << "trial " << t;
      EXPECT_LT((vhi - hi).cwiseAbs().maxCoeff(), 0.10) << "trial " << t;
    } else if (in_view == 0 && !any) {
      ++missed_planes;
    }
  }
  EXPECT_GT(seen_planes, 100);
  EXPECT_GT(missed_planes, 5);  // planes above the camera's view, or beyond its range
}
