// End-to-end tests of `polygmap map` through the built binary: a short stairs_4 recording (the
// approach, 5 Hz camera: a few seconds), the map and foothold outputs, the printed evaluation,
// the foot-on-tread check at every chosen foothold, and bad input (exit 2, one line).
#include <gtest/gtest.h>

#include "../command_runner.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

using polygmap::test_util::slurp;

using RunResult = polygmap::test_util::CommandResult;

class MapCommand : public ::testing::Test {
 protected:
  static fs::path dir() { return fs::temp_directory_path() / ("polygmap_mapcmd_" + std::to_string(::getpid())); }

  static RunResult run(const std::string& args) { return polygmap::test_util::runPolygmap(args, dir()); }

  // One recording shared by the tests: stairs_4, the first 8 s (standing, walking up to the first riser and onto the
  // first treads), depth at 5 Hz.
  static void SetUpTestSuite() {
    fs::remove_all(dir());
    fs::create_directories(dir());
    std::ofstream((dir() / "cam.yaml").string()) << "sim:\n  camera:\n    rate_hz: 5\n";
    const RunResult r = run("sim record --scenario stairs_4 --duration 8 --config '" + (dir() / "cam.yaml").string() +
                            "' --out '" + (dir() / "ds").string() + "'");
    recorded_ = r.code == 0;
    if (!recorded_) std::fprintf(stderr, "sim record failed: %s\n", r.err.c_str());
  }
  static void TearDownTestSuite() { fs::remove_all(dir()); }

  static bool recorded_;
};
bool MapCommand::recorded_ = false;

TEST_F(MapCommand, WritesMapAndFootholdsAndEvaluates) {
  ASSERT_TRUE(recorded_);
  const std::string out = (dir() / "out").string();
  const RunResult r = run("map --dataset '" + (dir() / "ds").string() + "' --foothold-every 1 --out '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("polygmap map: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("missed "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("perception outlines, every frame"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("footholds: "), std::string::npos) << r.out;

  const auto map = nlohmann::json::parse(slurp(out + "/map.json"));
  ASSERT_TRUE(map.contains("polygons"));
  EXPECT_EQ(map["poses"], "groundtruth");
  // With ground-truth poses the odometry has not drifted: its offset against the map is only the
  // map's own error (outlines on the 1 cm vote raster, heights within the 5 mm above).
  EXPECT_NE(r.out.find("odometry against the map at the end: "), std::string::npos) << r.out;
  ASSERT_EQ(map["odometry_offset"].size(), 3u);
  EXPECT_LT(std::hypot(map["odometry_offset"][0].get<double>(), map["odometry_offset"][1].get<double>()), 0.005);
  EXPECT_LT(std::abs(map["odometry_offset"][2].get<double>()), 0.005);
  // From the floor the camera sees the floor and the treads ahead: tread_1 and tread_2 are
  // mapped once each, at their true heights (0.13 and 0.26 m) within 5 mm, IoU >= 0.85.
  int treads_ok = 0;
  for (const auto& s : map["evaluation"]["surfaces"]) {
    const std::string name = s["name"];
    if (name != "tread_1" && name != "tread_2") continue;
    EXPECT_EQ(s["matches"], 1) << name;
    EXPECT_LE(std::abs(s["height_error"].get<double>()), 0.005) << name;
    EXPECT_GE(s["iou"].get<double>(), 0.85) << name;
    ++treads_ok;
  }
  EXPECT_EQ(treads_ok, 2);
  EXPECT_EQ(map["evaluation"]["duplicated"], 0);
  // Nothing mapped that is not a true surface. (The robot's own legs are cut out of each frame
  // as in the pipeline; on this short recording nothing of them reaches the map either way, on
  // the whole stairs_10 walk 9 knee tops 0.5 m above the treads did without the cut.)
  EXPECT_EQ(map["evaluation"]["spurious"], 0);

  // Every chosen foothold p*: the foot rectangle lies entirely on the true tread, centred within
  // 5 mm. stairs_4's tread is 0.28 m and the foot 0.26 m: 1 cm per side if perfectly centred, so
  // ">= 1 cm to spare" leaves no play at all; what is tested is the achievable part, >= 5 mm.
  // Measured on this recording: 7.4-9.8 mm (2.0-4.4 with the footholds and the voted outlines on
  // the cells' edges instead of between cell centres); on the whole 30 Hz walk min 8.7, median 9.2 mm.
  const auto fh = nlohmann::json::parse(slurp(out + "/footholds.json"))["footholds"];
  int checked = 0;
  for (const auto& f : fh) {
    if (!f.contains("primary")) {
      EXPECT_FALSE(f["reason"].get<std::string>().empty());  // "none" always says why
      continue;
    }
    ASSERT_TRUE(f["primary"].contains("true_margin"));
    EXPECT_GE(f["primary"]["true_margin"].get<double>(), 0.005) << "t = " << f["t"];
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

TEST_F(MapCommand, SaysWhatTheMapRefusedAndWhy) {
  // With mapping.min_area above a 0.28 m x 1 m tread's area, every tread polygon the camera
  // gives is refused as too small (the floor, larger, is not): the count by reason is printed
  // and map.json lists each refusal with its frame, reason and area.
  ASSERT_TRUE(recorded_);
  const std::string out = (dir() / "out_refused").string();
  std::ofstream((dir() / "big_min_area.yaml").string()) << "mapping:\n  min_area: 0.35\n";
  const RunResult r = run("map --dataset '" + (dir() / "ds").string() + "' --config '" +
                          (dir() / "big_min_area.yaml").string() + "' --out '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto map = nlohmann::json::parse(slurp(out + "/map.json"));
  ASSERT_TRUE(map.contains("rejected"));
  const auto& rej = map["rejected"];
  const int total = map["totals"]["rejected"].get<int>();
  EXPECT_GT(total, 0);
  EXPECT_EQ(static_cast<int>(rej.size()), total);
  const std::string small = "smaller than mapping.min_area";
  EXPECT_EQ(map["totals"]["rejected_by"][small].get<int>(), total);
  EXPECT_NE(r.out.find("rejected " + std::to_string(total) + " (" + std::to_string(total) + " " + small + ")"),
            std::string::npos)
      << r.out;
  double last_t = -1.0;
  for (const auto& e : rej) {
    EXPECT_EQ(e["reason"], small);
    EXPECT_GT(e["area"].get<double>(), 0.0);
    EXPECT_LT(e["area"].get<double>(), 0.35 / std::cos(25.0 * M_PI / 180.0));  // XY area < 0.35 m^2, tilt <= 25 deg
    EXPECT_GE(e["t"].get<double>(), last_t);  // in frame order
    EXPECT_GE(e["polygon"].get<int>(), 0);
    last_t = e["t"].get<double>();
  }
}

TEST_F(MapCommand, FusedPosesRunTheStateEstimator) {
  ASSERT_TRUE(recorded_);
  const std::string out = (dir() / "out_fused").string();
  const RunResult r = run("map --dataset '" + (dir() / "ds").string() + "' --poses fused --out '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("fused poses from the state estimator"), std::string::npos) << r.out;
  const auto map = nlohmann::json::parse(slurp(out + "/map.json"));
  EXPECT_EQ(map["poses"], "fused");
  EXPECT_GE(map["polygons"].size(), 2u);
  // Footholds in the odometry frame are checked where the robot would place them (moved by the
  // pose error at their time): no overhang, as with ground-truth poses.
  EXPECT_NE(r.out.find("checked where the robot would place them"), std::string::npos) << r.out;
  const auto fh = nlohmann::json::parse(slurp(out + "/footholds.json"))["footholds"];
  int checked = 0;
  for (const auto& f : fh) {
    if (!f.contains("primary") || !f["primary"].contains("true_margin")) continue;
    EXPECT_GE(f["primary"]["true_margin"].get<double>(), 0.005) << "t = " << f["t"];
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

TEST_F(MapCommand, BadInputExitsWithOneLine) {
  for (const std::string& args : {std::string("map --dataset /nonexistent/ds --out ") + (dir() / "o1").string(),
                                 "map --dataset '" + (dir() / "ds").string() + "' --poses magic --out '" + (dir() / "o2").string() + "'"}) {
    const RunResult r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("polygmap: error: "), std::string::npos) << r.err;
  }
}

}  // namespace
