// Every outline perception gives is a simple polygon: in the image (each region's polygon, kept
// or not) and in the world's XY plane (each output polygon, what the map's checkPolygon tests).
// Counted over the real frames of tests/data/real, with the default walkability test and with
// every region treated as walkable (max_tilt 90 deg: every region's outline refined, grown and
// projected onto its plane).
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "polygmap/core/simple_polygon.hpp"
#include "polygmap/perception/plane_extractor.hpp"

namespace polygmap::perception {
namespace {

const std::string kData = std::string(POLYGMAP_SOURCE_DIR) + "/tests/data/real/";

Pose levelCamera() {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Pose(R, Eigen::Vector3d::Zero());
}

struct RealFrame {
  const char* file;
  double metres_per_unit, fx, fy, cx, cy;
};
const RealFrame kReal[] = {
    {"cape_tunnel/depth_0.png", 0.001, 575.927, 576.408, 315.150, 230.586},
    {"tum_fr2_desk/1_depth.png", 1.0 / 5000.0, 520.9, 521.0, 325.1, 249.7},
    {"tum_fr2_desk/2_depth.png", 1.0 / 5000.0, 520.9, 521.0, 325.1, 249.7},
};

struct Count {
  int image = 0, image_folded = 0, world = 0, world_folded = 0, undone = 0;
};

Count countFolds(const PerceptionResult& r, const char* what) {
  Count c;
  for (const RegionReport& reg : r.regions) {
    if (reg.polygon_px.size() < 3) continue;
    ++c.image;
    c.undone += reg.moves_undone;
    const bool simple = isSimplePolygon(reg.polygon_px.size(), [&](size_t k) {
      return Eigen::Vector2d(reg.polygon_px[k].x, reg.polygon_px[k].y);
    });
    if (!simple) {
      ++c.image_folded;
      std::printf("  %s: folded image outline (%zu vertices, %.0f px, %s)\n", what, reg.polygon_px.size(), reg.area_px,
                  reg.status);
    }
  }
  for (const Polygon3& P : r.polygons) {
    ++c.world;
    const bool simple = isSimplePolygon(P.vertices.size(), [&](size_t k) { return Eigen::Vector2d(P.vertices[k].head<2>()); });
    if (!simple) {
      ++c.world_folded;
      std::printf("  %s: folded world outline (%zu vertices, %.2f m2)\n", what, P.vertices.size(), P.area);
    }
  }
  return c;
}

TEST(SimpleOutlines, NoFoldedOutlineOnTheRealFrames) {
  Count total;
  for (const RealFrame& f : kReal) {
    const cv::Mat raw = cv::imread(kData + f.file, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(raw.empty()) << f.file;
    const DepthImage img = DepthImage::fromRaw16(raw, f.metres_per_unit);
    CameraIntrinsics K;
    K.fx = f.fx, K.fy = f.fy, K.cx = f.cx, K.cy = f.cy;
    // The defaults, and as a user of a Kinect-class sensor would set them (a 3 cm band for its
    // noise at 2-5 m, smaller regions); each with every region treated as walkable.
    for (const int setting : {0, 1, 2, 3}) {
      const double tilt = setting % 2 ? 90.0 : 25.0;
      PerceptionParams p;
      p.max_tilt_deg = tilt;
      if (setting >= 2) {
        p.ransac.residual_threshold = 0.03;
        p.contours.min_area = 1000.0;
      }
      PlaneExtractor ex(p, K);
      const PerceptionResult r = ex.extract(img, levelCamera());
      ASSERT_TRUE(r.reason.empty()) << r.reason;
      const Count c = countFolds(r, f.file);
      std::printf("%s, %s, max tilt %.0f: %d image outlines (%d folded), %d world outlines (%d folded), %d moves undone\n",
                  f.file, setting >= 2 ? "Kinect settings" : "defaults", tilt, c.image, c.image_folded, c.world,
                  c.world_folded, c.undone);
      total.undone += c.undone;
      total.image += c.image, total.image_folded += c.image_folded;
      total.world += c.world, total.world_folded += c.world_folded;
    }
  }
  EXPECT_GT(total.image, 50);  // the frames have many regions: the count is over something
  EXPECT_GT(total.world, 20);
  // The tunnel's corner refinement and a desk frame's edge growth fold an outline here (see
  // outline_folds_test): undone, not output.
  EXPECT_GT(total.undone, 0);
  EXPECT_EQ(total.image_folded, 0);
  EXPECT_EQ(total.world_folded, 0);
}

}  // namespace
}  // namespace polygmap::perception
