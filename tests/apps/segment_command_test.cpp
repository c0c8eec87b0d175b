// End-to-end tests of `polygmap segment`: one 16-bit depth PNG + camera.yaml -> polygons.json and
// overlay.png; --dataset mode (per-frame time and polygon count, accuracy with ground truth);
// bad input (size mismatch with the intrinsics, 8-bit PNG, all-zero depth, unreadable file) exits 2
// with a one-line error.
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "../command_runner.hpp"
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../perception/synthetic_stairs.hpp"
#include "io/dataset.hpp"

namespace polygmap {
namespace {

namespace fs = std::filesystem;

struct Tmp : test_util::ScratchDir {
  Tmp() : ScratchDir("segcmd") {}
};

using polygmap::test_util::slurp;

using CmdResult = polygmap::test_util::CommandResult;
CmdResult runCmd(const std::string& args, const Tmp& tmp) { return polygmap::test_util::runPolygmap(args, tmp.dir); }

void writeCamera(const std::string& path, const CameraIntrinsics& K) {
  std::ofstream(path) << "width: " << K.width << "\nheight: " << K.height << "\nfx: " << K.fx << "\nfy: " << K.fy
                      << "\ncx: " << K.cx << "\ncy: " << K.cy << "\ndepth_scale: 1000\n";
}

// "tx ty tz qx qy qz qw" of a pose.
std::string poseArg(const Pose& T) {
  const Eigen::Quaterniond q(T.R());
  std::ostringstream os;
  os.precision(12);
  os << T.translation.x() << " " << T.translation.y() << " " << T.translation.z() << " " << q.x() << " " << q.y() << " "
     << q.z() << " " << q.w();
  return os.str();
}

const Pose kCam = testing::lookingDown({0.0, 0.0, 1.2}, 50.0);

DepthImage stairsFrame() { return testing::renderStairs(testing::BoxStairs{}, CameraIntrinsics{}, kCam, testing::NoiseModel{}, 1); }

// One line on stderr, exit 2.
void expectOneLineError(const CmdResult& r, const std::string& needle) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(SegmentCommand, OnePngGivesPolygonsJsonAndOverlay) {
  Tmp tmp;
  const CameraIntrinsics K;
  writeCamera(tmp / "camera.yaml", K);
  ASSERT_TRUE(cv::imwrite(tmp / "depth.png", stairsFrame().toRaw16(0.001)));
  const CmdResult r = runCmd("segment --depth '" + (tmp / "depth.png") + "' --camera '" + (tmp / "camera.yaml") +
                                 "' --pose \"" + poseArg(kCam) + "\" --out '" + (tmp / "out") + "'",
                             tmp);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const nlohmann::json j = nlohmann::json::parse(slurp(tmp / "out/polygons.json"));
  ASSERT_TRUE(j.contains("polygons"));
  // The floor and the three treads of the 4-step staircase in view (the top one is cut by the
  // image border), at their heights (0, 0.15, 0.30, 0.45 m) with up normals.
  std::vector<double> heights;
  for (const auto& p : j["polygons"]) {
    double z = 0.0;
    for (const auto& v : p["vertices"]) z += v[2].get<double>();
    z /= static_cast<double>(p["vertices"].size());
    heights.push_back(z);
    EXPECT_GT(p["normal"][2].get<double>(), std::cos(2.0 * M_PI / 180.0));
    EXPECT_GT(p["area"].get<double>(), 0.1);
    EXPECT_GE(p["vertices"].size(), 3u);
  }
  std::sort(heights.begin(), heights.end());
  ASSERT_GE(heights.size(), 4u) << r.out;
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(heights[k], 0.15 * k, 0.005);
  EXPECT_TRUE(j.contains("regions"));
  EXPECT_GT(j["timings_ms"]["total"].get<double>(), 0.0);
  const cv::Mat ov = cv::imread(tmp / "out/overlay.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(ov.empty());
  EXPECT_EQ(ov.cols, 640);
  EXPECT_EQ(ov.rows, 480);
  EXPECT_EQ(ov.channels(), 3);
  // Kept polygons are drawn in green.
  int green = 0;
  for (int y = 0; y < ov.rows; ++y)
    for (int x = 0; x < ov.cols; ++x) {
      const cv::Vec3b c = ov.at<cv::Vec3b>(y, x);
      green += c[1] == 255 && c[0] == 0 && c[2] == 0;
    }
  EXPECT_GT(green, 500);
}

TEST(SegmentCommand, DatasetPrintsPerFrameTimeCountAndAccuracy) {
  Tmp tmp;
  const CameraIntrinsics K;
  io::DatasetCamera cam;
  cam.intrinsics = K;
  const testing::BoxStairs s;
  {
    io::DatasetWriter w(tmp / "ds", cam);
    std::vector<Surface> surfaces;
    for (int k = 1; k <= s.steps; ++k) {
      double x1, x2, y1, y2;
      s.treadExtent(k, x1, x2, y1, y2);
      Surface t;
      t.id = k + 1;
      t.name = "tread_" + std::to_string(k);
      t.height = s.height(k);
      t.polygon.vertices = {{x1, y1, t.height}, {x2, y1, t.height}, {x2, y2, t.height}, {x1, y2, t.height}};
      t.polygon.normal = Eigen::Vector3d::UnitZ();
      t.polygon.offset = t.height;
      t.polygon.id = t.id;
      surfaces.push_back(t);
    }
    // The floor around the stairs: in front, and on both sides of the flight.
    const double xe = s.xEnd() + 3.0, hw = 0.5 * s.width;
    const double rects[3][4] = {{-1.0, s.x0, -3.0, 3.0}, {s.x0, xe, hw, 3.0}, {s.x0, xe, -3.0, -hw}};
    for (int i = 0; i < 3; ++i) {
      const auto& q = rects[i];
      Surface floor;
      floor.id = 10 + i;
      floor.name = "floor_" + std::to_string(i);
      floor.polygon.vertices = {{q[0], q[2], 0.0}, {q[1], q[2], 0.0}, {q[1], q[3], 0.0}, {q[0], q[3], 0.0}};
      floor.polygon.normal = Eigen::Vector3d::UnitZ();
      floor.polygon.id = floor.id;
      surfaces.push_back(floor);
    }
    w.setSurfaces(surfaces);
    for (int i = 0; i < 3; ++i) {
      const Pose T = testing::lookingDown({0.05 * i, 0.0, 1.2}, 50.0);
      DepthImage d = testing::renderStairs(s, K, T, testing::NoiseModel{}, 10 + i);
      d.stamp = 0.1 * i;
      w.addFrame(d);
      w.addCameraPose({d.stamp, T});
    }
    w.finish();
  }
  const CmdResult r = runCmd("segment --dataset '" + (tmp / "ds") + "' --out '" + (tmp / "seg") + "'", tmp);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  for (int i = 0; i < 3; ++i) EXPECT_NE(r.out.find("frame " + std::to_string(i) + " t="), std::string::npos) << r.out;
  // Where each frame's time went, per stage, and the stages' medians over the frames.
  EXPECT_NE(r.out.find(" ms (validity "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stage medians, ms: validity "), std::string::npos) << r.out;
  const nlohmann::json seg = nlohmann::json::parse(slurp(tmp / "seg/segment.json"));
  ASSERT_EQ(seg["frames"].size(), 3u);
  for (const auto& f : seg["frames"]) {
    const auto& t = f["timings_ms"];
    double sum = 0.0;
    for (const char* k : {"validity", "diffusion", "normals", "contours", "planes", "world"}) {
      ASSERT_TRUE(t.contains(k)) << k;
      EXPECT_GE(t[k].get<double>(), 0.0) << k;
      sum += t[k].get<double>();
    }
    EXPECT_GT(t["diffusion"].get<double>(), 0.0);
    // The stages are the frame's parts: they add up to at most its total (the rest: checks, output).
    EXPECT_LE(sum, t["total"].get<double>() * 1.0001 + 1e-6);
    EXPECT_EQ(t["total"].get<double>(), f["ms"].get<double>());
  }
  EXPECT_TRUE(seg["stage_median_ms"].contains("planes"));
  // Every outline checked for self-crossings: the regions' in the image, the polygons' in XY.
  EXPECT_NE(r.out.find("outlines crossing themselves: 0 of "), std::string::npos) << r.out;
  EXPECT_GT(seg["outlines"]["image"].get<int>(), 6);
  EXPECT_GT(seg["outlines"]["world"].get<int>(), 6);
  EXPECT_EQ(seg["outlines"]["image_crossing"].get<int>(), 0);
  EXPECT_EQ(seg["outlines"]["world_crossing"].get<int>(), 0);
  EXPECT_NE(r.out.find(" ms, "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("polygons"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 frames: median"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("accuracy:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 not on a walkable surface"), std::string::npos) << r.out;
}

TEST(SegmentCommand, ThreadsGiveTheSameOutputAndABadCountIsRefused) {
  // perception.threads 1 and 3: the same polygons.json (timings aside); 65 is out of range.
  Tmp tmp;
  const CameraIntrinsics K;
  writeCamera(tmp / "camera.yaml", K);
  ASSERT_TRUE(cv::imwrite(tmp / "depth.png", stairsFrame().toRaw16(0.001)));
  nlohmann::json out[2];
  for (int i = 0; i < 2; ++i) {
    const std::string cfg = tmp / ("threads" + std::to_string(i) + ".yaml");
    std::ofstream(cfg) << "perception:\n  threads: " << (i == 0 ? 1 : 3) << "\n";
    const CmdResult r = runCmd("segment --config '" + cfg + "' --depth '" + (tmp / "depth.png") + "' --camera '" +
                                   (tmp / "camera.yaml") + "' --pose \"" + poseArg(kCam) + "\" --out '" +
                                   (tmp / ("out" + std::to_string(i))) + "'",
                               tmp);
    ASSERT_EQ(r.code, 0) << r.err;
    out[i] = nlohmann::json::parse(slurp(tmp / ("out" + std::to_string(i)) + "/polygons.json"));
    out[i].erase("timings_ms");
  }
  EXPECT_GE(out[0]["polygons"].size(), 4u);
  EXPECT_EQ(out[0], out[1]);
  std::ofstream(tmp / "bad.yaml") << "perception:\n  threads: 65\n";
  expectOneLineError(runCmd("segment --config '" + (tmp / "bad.yaml") + "' --depth '" + (tmp / "depth.png") +
                                "' --camera '" + (tmp / "camera.yaml") + "' --out '" + (tmp / "bad") + "'",
                            tmp),
                     "perception.threads");
}

TEST(SegmentCommand, BadInputExitsTwoWithOneLineError) {
  Tmp tmp;
  const CameraIntrinsics K;
  writeCamera(tmp / "camera.yaml", K);
  const std::string cam = " --camera '" + (tmp / "camera.yaml") + "' --out '" + (tmp / "out") + "'";
  const DepthImage frame = stairsFrame();
  // Size mismatch with the intrinsics.
  cv::Mat small;
  cv::resize(frame.toRaw16(0.001), small, cv::Size(320, 240), 0, 0, cv::INTER_NEAREST);
  ASSERT_TRUE(cv::imwrite(tmp / "small.png", small));
  expectOneLineError(runCmd("segment --depth '" + (tmp / "small.png") + "'" + cam, tmp), "320x240");
  // 8-bit instead of 16-bit.
  cv::Mat eight;
  frame.toRaw16(0.001).convertTo(eight, CV_8U, 1.0 / 16.0);
  ASSERT_TRUE(cv::imwrite(tmp / "eight.png", eight));
  expectOneLineError(runCmd("segment --depth '" + (tmp / "eight.png") + "'" + cam, tmp), "16-bit");
  // All-zero depth.
  ASSERT_TRUE(cv::imwrite(tmp / "zero.png", cv::Mat(480, 640, CV_16UC1, cv::Scalar(0))));
  expectOneLineError(runCmd("segment --depth '" + (tmp / "zero.png") + "'" + cam, tmp), "no valid depth");
  // Unreadable: missing, and not an image.
  expectOneLineError(runCmd("segment --depth '" + (tmp / "missing.png") + "'" + cam, tmp), "no such file");
  std::ofstream(tmp / "junk.png") << "not a png";
  expectOneLineError(runCmd("segment --depth '" + (tmp / "junk.png") + "'" + cam, tmp), "not a PNG file");
  EXPECT_FALSE(fs::exists(tmp / "out/polygons.json"));
}

}  // namespace
}  // namespace polygmap
