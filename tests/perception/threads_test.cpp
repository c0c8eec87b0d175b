// A frame run with worker threads (PerceptionParams::threads) gives the output of one thread, bit
// for bit: every polygon's vertices, plane and figures, every region report, and the images the
// stages make (filtered depth, normal colour, edges). Frames: the synthetic staircase from three
// views (one with 40 % dropouts, the dropout fill's dense path), the real frames of
// tests/data/real, and a frame of clutter (many small regions).
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "polygmap/perception/plane_extractor.hpp"
#include "synthetic_stairs.hpp"
#include "synthetic_surfaces.hpp"

namespace polygmap::perception {
namespace {

struct Frame {
  std::string name;
  DepthImage depth;
  CameraIntrinsics K;
  Pose T;
  PerceptionParams params;
};

Pose levelCamera() {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Pose(R, Eigen::Vector3d::Zero());
}

std::vector<Frame> frames() {
  std::vector<Frame> out;
  const testing::BoxStairs s;
  const CameraIntrinsics K;
  testing::NoiseModel noise, dark;
  dark.dropout = 0.4;
  const Pose T1 = testing::lookingDown({0.0, 0.0, 1.2}, 50.0);
  const Pose T2 = testing::lookingDown({0.25, 0.05, 1.3}, 45.0, 0.1);
  out.push_back({"stairs", testing::renderStairs(s, K, T1, noise, 1), K, T1, {}});
  out.push_back({"stairs turned", testing::renderStairs(s, K, T2, noise, 2), K, T2, {}});
  out.push_back({"stairs 40% dropouts", testing::renderStairs(s, K, T1, dark, 3), K, T1, {}});
  // Clutter: 40 small blocks of random heights and tilts on the floor.
  testing::SlabScene clutter;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int i = 0; i < 40; ++i) {
    testing::Slab b;
    b.x0 = 0.6 + 2.0 * U(rng), b.y0 = -1.2 + 2.4 * U(rng);
    b.x1 = b.x0 + 0.1 + 0.3 * U(rng), b.y1 = b.y0 + 0.1 + 0.3 * U(rng);
    b.h0 = 0.05 + 0.3 * U(rng), b.gx = 0.2 * (U(rng) - 0.5), b.gy = 0.2 * (U(rng) - 0.5);
    clutter.slabs.push_back(b);
  }
  PerceptionParams small;
  small.contours.min_area = 500.0;  // many regions, many fits
  out.push_back({"clutter", testing::renderSlabs(clutter, K, T1, noise, 4), K, T1, small});
  struct Real {
    const char* file;
    double scale, fx, fy, cx, cy;
  };
  for (const Real& r : {Real{"cape_tunnel/depth_0.png", 0.001, 575.927, 576.408, 315.150, 230.586},
                        Real{"tum_fr2_desk/1_depth.png", 1.0 / 5000.0, 520.9, 521.0, 325.1, 249.7},
                        Real{"tum_fr2_desk/2_depth.png", 1.0 / 5000.0, 520.9, 521.0, 325.1, 249.7}}) {
    const cv::Mat raw =
        cv::imread(std::string(POLYGMAP_SOURCE_DIR) + "/tests/data/real/" + r.file, cv::IMREAD_UNCHANGED);
    EXPECT_FALSE(raw.empty()) << r.file;
    CameraIntrinsics Kr;
    Kr.fx = r.fx, Kr.fy = r.fy, Kr.cx = r.cx, Kr.cy = r.cy;
    PerceptionParams all;
    all.max_tilt_deg = 90.0;  // every region's outline grown and projected
    out.push_back({r.file, DepthImage::fromRaw16(raw, r.scale), Kr, levelCamera(), all});
  }
  return out;
}

bool sameImage(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y) {
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

void expectIdentical(const PerceptionResult& a, const PerceptionResult& b, const std::string& what) {
  ASSERT_EQ(a.reason, b.reason) << what;
  EXPECT_EQ(a.valid_pixels, b.valid_pixels) << what;
  ASSERT_EQ(a.polygons.size(), b.polygons.size()) << what;
  for (size_t i = 0; i < a.polygons.size(); ++i) {
    const Polygon3 &p = a.polygons[i], &q = b.polygons[i];
    ASSERT_EQ(p.vertices.size(), q.vertices.size()) << what << " polygon " << i;
    for (size_t k = 0; k < p.vertices.size(); ++k) EXPECT_EQ(p.vertices[k], q.vertices[k]) << what << " polygon " << i;
    EXPECT_EQ(p.normal, q.normal) << what;
    EXPECT_EQ(p.offset, q.offset) << what;
    EXPECT_EQ(p.area, q.area) << what;
    EXPECT_EQ(p.inlier_ratio, q.inlier_ratio) << what;
    EXPECT_EQ(p.rms_residual, q.rms_residual) << what;
  }
  ASSERT_EQ(a.regions.size(), b.regions.size()) << what;
  for (size_t i = 0; i < a.regions.size(); ++i) {
    const RegionReport &r = a.regions[i], &s = b.regions[i];
    EXPECT_EQ(r.polygon_px, s.polygon_px) << what << " region " << i;
    EXPECT_EQ(r.area_px, s.area_px) << what;
    EXPECT_STREQ(r.status, s.status) << what;
    EXPECT_EQ(r.kept, s.kept) << what;
    EXPECT_EQ(r.polygon_index, s.polygon_index) << what;
    EXPECT_EQ(r.moves_undone, s.moves_undone) << what;
  }
}

TEST(Threads, PooledFramesAreIdenticalToOneThread) {
  int polygons = 0, regions = 0;
  for (const Frame& f : frames()) {
    PerceptionParams p1 = f.params;
    p1.threads = 1;
    PlaneExtractor one(p1, f.K);
    const PerceptionResult ref = one.extract(f.depth, f.T);
    ASSERT_TRUE(ref.reason.empty()) << f.name << ": " << ref.reason;
    polygons += static_cast<int>(ref.polygons.size());
    regions += static_cast<int>(ref.regions.size());
    for (const int threads : {2, 3, 4}) {
      PerceptionParams pn = f.params;
      pn.threads = threads;
      PlaneExtractor many(pn, f.K);
      EXPECT_EQ(many.threads(), threads);
      PerceptionResult r;
      for (int rep = 0; rep < 2; ++rep) {  // a cold and a warm frame
        many.extract(f.depth, f.T, r);
        const std::string what = f.name + ", " + std::to_string(threads) + " threads, run " + std::to_string(rep);
        expectIdentical(ref, r, what);
        EXPECT_TRUE(sameImage(one.filteredDepth(), many.filteredDepth())) << what;
        EXPECT_TRUE(sameImage(one.processingValid(), many.processingValid())) << what;
        EXPECT_TRUE(sameImage(one.normalColour(), many.normalColour())) << what;
        EXPECT_TRUE(sameImage(one.edges(), many.edges())) << what;
      }
    }
  }
  EXPECT_GT(polygons, 15);  // the frames give polygons and regions to compare
  EXPECT_GT(regions, 40);
}

}  // namespace
}  // namespace polygmap::perception
