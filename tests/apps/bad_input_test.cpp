// The bad-input regression suite: every command run on bad files and flags, one case per class
// of bad input (a hang, a non-regular file, a duplicate YAML key, an out-of-range number, an
// output equal to an input, ...). Each case asserts the exit code, that stderr is one line
// "polygmap: error: ..." holding the expected words (the file or flag and what is wrong), and that
// no output that looks complete is left behind. Every run is killed after 60 s, so a hang fails
// its case instead of the suite.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "../command_runner.hpp"
#include "../planning/stair_polygons.hpp"
#include "io/dataset.hpp"
#include "io/plan_json.hpp"

namespace polygmap {
namespace {

namespace fs = std::filesystem;

/// One bad input: what to prepare, the command (every "@" is replaced by the scratch folder),
/// the exit code, the words stderr's one line must hold, and paths that must not exist after.
struct Case {
  std::string name;
  std::function<void(const fs::path&)> setup;
  std::string args;
  int code = 2;
  std::vector<std::string> words;
  std::vector<std::string> absent;
  std::vector<std::string> unchanged = {};  ///< inputs that must keep their content
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::string expand(const std::string& s, const fs::path& dir) {
  std::string out;
  for (char c : s) out += c == '@' ? dir.string() : std::string(1, c);
  return out;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

/// A small valid dataset (64x48 camera, two flat frames, base ground truth) at `dir`.
void writeSmallDataset(const fs::path& dir) {
  io::Dataset ds;
  auto& K = ds.camera.intrinsics;
  K.width = 64, K.height = 48, K.fx = K.fy = 50, K.cx = 31.5, K.cy = 23.5;
  for (int i = 0; i < 2; ++i) {
    io::DepthFrame f;
    f.t = 0.1 * (i + 1);
    f.depth = DepthImage::fromRaw16(cv::Mat(48, 64, CV_16UC1, cv::Scalar(1500)), 0.001, f.t);
    f.depth_file = "depth/" + std::to_string(i + 1) + ".png";
    ds.frames.push_back(f);
    ds.camera_groundtruth.push_back({f.t, Pose()});
    ds.base_groundtruth.push_back({f.t, Pose()});
  }
  io::writeDataset(ds, dir.string());
}

/// The standard scratch folder: ds/ (a dataset), cam.yaml, depth.png, map.json (4 stairs).
void baseFiles(const fs::path& dir) {
  writeSmallDataset(dir / "ds");
  fs::copy_file(dir / "ds/camera.yaml", dir / "cam.yaml");
  const io::Dataset ds = io::readDataset((dir / "ds").string());
  fs::copy_file(dir / "ds" / ds.frames.front().depth_file, dir / "depth.png");
  std::ofstream(dir / "map.json") << polygonsToJson(test::stairPolygons(test::Stairs())).dump();
}

void fifo(const fs::path& p) { ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0) << p; }

/// A map file holding `polygons` (JSON text of the list's elements).
void mapFile(const fs::path& p, const std::string& polygons) { write(p, "{\"polygons\": [" + polygons + "]}"); }

const char* kSquare = R"({"id": 1, "vertices": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]})";

/// camera.yaml of the small dataset with `key: value` replaced.
void cameraWith(const fs::path& p, const std::string& key, const std::string& value) {
  std::ifstream in(p);
  std::string out, line;
  while (std::getline(in, line)) out += (line.rfind(key + ":", 0) == 0 ? key + ": " + value : line) + "\n";
  in.close();
  write(p, out);
}

/// A page template with the data marker, so `report` runs where the web page was not built.
void reportTemplate(const fs::path& d) {
  write(d / "tpl.html", "<html>__POLYGMAP_RUN_DATA__</html>");
  ::setenv("POLYGMAP_REPORT_TEMPLATE", (d / "tpl.html").c_str(), 1);
}

/// A PNG signature and IHDR chunk declaring `w` x `h` 16-bit grayscale, then `tail`.
std::string pngHeader(uint32_t w, uint32_t h, const std::string& tail) {
  std::string s("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16);
  for (uint32_t v : {w, h}) {
    for (int k = 3; k >= 0; --k) s += static_cast<char>((v >> (8 * k)) & 0xff);
  }
  s += std::string("\x10\0\0\0\0\0\0\0", 9);  // depth 16, gray, no interlace; CRC (wrong) 0
  return s + tail;
}

std::vector<Case> cases() {
  const std::string seg = "segment --camera '@/cam.yaml' --out '@/out' --depth ";
  const std::string plan = "plan --from '0 0 0.9 0' --out '@/plan.json' ";
  return {
      // --- hangs: a FIFO where a file is expected, an unbounded duration ---------------------------
      {"segment_depth_fifo", [](const fs::path& d) { fifo(d / "fifo.png"); }, seg + "'@/fifo.png'", 2,
       {"fifo.png", "not a regular file"}, {"out/polygons.json"}},
      {"plan_map_fifo", [](const fs::path& d) { fifo(d / "m.json"); }, plan + "--map '@/m.json'", 2,
       {"m.json", "not a regular file"}, {"plan.json"}},
      {"config_fifo", [](const fs::path& d) { fifo(d / "c.yaml"); }, "config --config '@/c.yaml'", 2,
       {"c.yaml", "not a regular file"}, {}},
      {"dataset_depth_txt_fifo",
       [](const fs::path& d) {
         fs::remove(d / "ds/depth.txt");
         fifo(d / "ds/depth.txt");
       },
       "segment --dataset '@/ds'", 2, {"depth.txt", "not a regular file"}, {}},
      {"dataset_png_fifo",
       [](const fs::path& d) {
         const std::string png = (d / "ds" / io::readDataset((d / "ds").string()).frames.back().depth_file).string();
         fs::remove(png);
         fifo(png);
       },
       "segment --dataset '@/ds'", 2, {"depth.txt:", ".png: is not a regular file"}, {}},
      {"sim_record_duration_huge", nullptr, "sim record --scenario stairs_4 --out '@/rec' --duration 1e308", 2,
       {"--duration", "1e+308", "[0, 3600]"}, {"rec", "rec.partial"}},
      {"sim_record_duration_nan", nullptr, "sim record --scenario stairs_4 --out '@/rec' --duration nan", 2,
       {"--duration", "nan"}, {"rec", "rec.partial"}},
      // --- a directory where a file is expected ---------------------------------------------------
      {"config_dir", [](const fs::path& d) { fs::create_directories(d / "cfgdir"); }, "config --config '@/cfgdir'", 2,
       {"cfgdir: is a directory, not a config file"}, {}},
      {"camera_dir", [](const fs::path& d) { fs::create_directories(d / "camdir"); },
       "segment --camera '@/camdir' --out '@/out' --depth '@/depth.png'", 2, {"camdir: is a directory"}, {"out/polygons.json"}},
      {"depth_png_dir", [](const fs::path& d) { fs::create_directories(d / "d.png"); }, seg + "'@/d.png'", 2,
       {"d.png: is a directory"}, {"out/polygons.json"}},
      {"map_dir", [](const fs::path& d) { fs::create_directories(d / "mapdir"); }, plan + "--map '@/mapdir'", 2,
       {"mapdir: is a directory, not a map file"}, {"plan.json"}},
      {"scenario_dir", [](const fs::path& d) { fs::create_directories(d / "sc.yaml"); }, "sim mjcf --scenario '@/sc.yaml'", 2,
       {"sc.yaml: is a directory, not a scenario file"}, {}},
      {"scenario_mjcf_dir",
       [](const fs::path& d) {
         fs::create_directories(d / "scene.xml");
         write(d / "s.yaml", "scene:\n  mjcf: scene.xml\n");
       },
       "sim mjcf --scenario '@/s.yaml'", 2, {"scene.xml: is a directory, not a MJCF file"}, {}},
      {"urdf_dir",
       [](const fs::path& d) {
         fs::create_directories(d / "robot.urdf");
         write(d / "k.yaml", "estimation:\n  kinematics:\n    source: urdf\n    urdf: " + (d / "robot.urdf").string() + "\n");
       },
       "estimate --dataset '@/ds' --config '@/k.yaml'", 2, {"robot.urdf: is a directory, not a URDF file"}, {}},
      {"urdf_not_urdf",
       [](const fs::path& d) {
         write(d / "robot.urdf", "<html><body>not a robot</body></html>\n");
         write(d / "k.yaml", "estimation:\n  kinematics:\n    source: urdf\n    urdf: " + (d / "robot.urdf").string() + "\n");
       },
       "estimate --dataset '@/ds' --config '@/k.yaml'", 2, {"robot.urdf: not a URDF robot description"}, {}},
      // A number beyond a double's range is a JSON error of its own class (nlohmann's out_of_range,
      // not parse_error; found by the input fuzzer).
      {"dataset_treads_number_overflow", [](const fs::path& d) { write(d / "ds/treads.json", "{\"surfaces\": [1E5634628]}"); },
       "segment --dataset '@/ds'", 2, {"treads.json: invalid JSON", "number overflow"}, {}},
      {"map_number_overflow", [](const fs::path& d) { mapFile(d / "m.json", "{\"id\": 1e99999}"); },
       plan + "--map '@/m.json'", 2, {"m.json: invalid JSON", "number overflow"}, {"plan.json"}},
      {"dataset_treads_dir",
       [](const fs::path& d) {
         fs::remove(d / "ds/treads.json");
         fs::create_directories(d / "ds/treads.json");
       },
       "segment --dataset '@/ds'", 2, {"treads.json: is a directory"}, {}},
      {"dataset_imu_dir", [](const fs::path& d) { fs::create_directories(d / "ds/imu.csv"); }, "segment --dataset '@/ds'", 2,
       {"imu.csv: is a directory"}, {}},
      // --- duplicate YAML keys, runaway nesting ---------------------------------------------------
      {"config_duplicate_key", [](const fs::path& d) { write(d / "c.yaml", "robot:\n  thigh: 0.3\n  thigh: 0.4\n"); },
       "config --config '@/c.yaml'", 2, {"c.yaml: duplicate key 'thigh' (line 3)"}, {}},
      {"camera_duplicate_key",
       [](const fs::path& d) { std::ofstream(d / "cam.yaml", std::ios::app) << "fx: 10\n"; },
       seg + "'@/depth.png'", 2, {"cam.yaml:", "duplicate key 'fx'"}, {"out/polygons.json"}},
      {"scenario_duplicate_key",
       [](const fs::path& d) { write(d / "s.yaml", "scene:\n  steps: 3\n  steps: 4\n"); }, "sim mjcf --scenario '@/s.yaml'", 2,
       {"s.yaml: duplicate key 'steps' (line 3)"}, {}},
      {"scenario_nul_byte", [](const fs::path& d) { write(d / "s.yaml", std::string("scene:\n  steps: 4\0\n  rise: 0.13\n", 32)); },
       "sim mjcf --scenario '@/s.yaml'", 2, {"s.yaml: a NUL byte (line 2): not a YAML text file"}, {}},
      {"scenario_key_with_newline", [](const fs::path& d) { write(d / "s.yaml", "scene:\n  steps: 3\n\"na\\nme\": x\n"); },
       "sim mjcf --scenario '@/s.yaml'", 2, {"s.yaml: na\\x0ame: unknown key"}, {}},
      {"config_deep_nesting", [](const fs::path& d) { write(d / "c.yaml", std::string(3000, '[')); },
       "config --config '@/c.yaml'", 2, {"c.yaml: nested deeper than 32 levels"}, {}},
      // --- numbers range-checked where they are read ----------------------------------------------
      {"map_every_zero", nullptr, "map --dataset '@/ds' --out '@/out' --every 0", 2, {"--every", "'0' is not an integer in [1, 1000000]"},
       {"out/map.json"}},
      {"map_every_negative", nullptr, "map --dataset '@/ds' --out '@/out' --every -1", 2, {"--every"}, {"out/map.json"}},
      {"map_drift_after_nan", nullptr, "map --dataset '@/ds' --out '@/out' --inject-drift 0.1 --drift-after nan", 2,
       {"--drift-after", "nan is not a finite number"}, {"out/map.json"}},
      {"map_inject_drift_huge", nullptr, "map --dataset '@/ds' --out '@/out' --inject-drift 1e308", 2,
       {"--inject-drift", "1e308", "[-10, 10]"}, {"out/map.json"}},
      {"imu_huge",
       [](const fs::path& d) { write(d / "ds/imu.csv", "t,ax,ay,az,gx,gy,gz\n0.1,0,0,9.8,0,0,0\n0.2,0,0,1e300,0,0,0\n"); },
       "segment --dataset '@/ds'", 2, {"imu.csv:3: az: 1e+300 is outside"}, {}},
      {"groundtruth_z_huge",
       [](const fs::path& d) { write(d / "ds/groundtruth.txt", "0.1 0 0 1e300 0 0 0 1\n0.2 0 0 0 0 0 0 1\n"); },
       "segment --dataset '@/ds'", 2, {"groundtruth.txt:1: tz: 1e+300 is outside"}, {}},
      {"camera_fx_huge", [](const fs::path& d) { cameraWith(d / "cam.yaml", "fx", "1e308"); }, seg + "'@/depth.png'", 2,
       {"cam.yaml:", "fx: 1e+308 is outside [1, 100000] px"}, {"out/polygons.json"}},
      {"camera_depth_scale_tiny", [](const fs::path& d) { cameraWith(d / "cam.yaml", "depth_scale", "1e-9"); }, seg + "'@/depth.png'", 2,
       {"cam.yaml:", "depth_scale: 1e-09 is outside"}, {"out/polygons.json"}},
      {"camera_1x1",
       [](const fs::path& d) {
         cameraWith(d / "cam.yaml", "width", "1");
         cameraWith(d / "cam.yaml", "height", "1");
       },
       seg + "'@/depth.png'", 2, {"cam.yaml:", "width: expected an integer in [16, 65535] px"}, {"out/polygons.json"}},
      {"map_bow_tie", [](const fs::path& d) { mapFile(d / "m.json", R"({"id": 1, "vertices": [[0,0,0],[2,2,0],[2,0,0],[0,1,0]]})"); },
       plan + "--map '@/m.json'", 2, {"m.json: polygons[0]: self-intersecting outline"}, {"plan.json"}},
      {"map_vertex_off_plane",
       [](const fs::path& d) {
         mapFile(d / "m.json", R"({"id": 1, "normal": [0,0,1], "offset": 0, "vertices": [[0,0,0],[1,0,0],[1,1,0.5],[0,1,0]]})");
       },
       plan + "--map '@/m.json'", 2, {"m.json: polygons[0]: a vertex is 0.5 m off the polygon's plane"}, {"plan.json"}},
      {"map_duplicate_ids", [](const fs::path& d) { mapFile(d / "m.json", std::string(kSquare) + "," + kSquare); },
       plan + "--map '@/m.json'", 2, {"m.json: polygons[1].id: duplicate id 1"}, {"plan.json"}},
      {"map_negative_id", [](const fs::path& d) { mapFile(d / "m.json", R"({"id": -3, "vertices": [[0,0,0],[1,0,0],[1,1,0]]})"); },
       plan + "--map '@/m.json'", 2, {"m.json: polygons[0].id: expected a non-negative integer"}, {"plan.json"}},
      {"map_string_id", [](const fs::path& d) { mapFile(d / "m.json", R"({"id": "a", "vertices": [[0,0,0],[1,0,0],[1,1,0]]})"); },
       plan + "--map '@/m.json'", 2, {"m.json: polygons[0].id"}, {"plan.json"}},
      {"map_missing_id", [](const fs::path& d) { mapFile(d / "m.json", R"({"vertices": [[0,0,0],[1,0,0],[1,1,0]]})"); },
       plan + "--map '@/m.json'", 2, {"m.json: polygons[0].id"}, {"plan.json"}},
      {"map_vertex_huge", [](const fs::path& d) { mapFile(d / "m.json", R"({"id": 1, "vertices": [[0,0,0],[1e308,0,0],[1,1,0]]})"); },
       plan + "--map '@/m.json'", 2, {"m.json: polygons[0].vertices[1]: coordinate outside"}, {"plan.json"}},
      {"map_too_many_polygons",
       [](const fs::path& d) {
         std::string list;
         for (int i = 0; i < 10001; ++i) {
           const std::string x = std::to_string(i % 100), y = std::to_string(i / 100);  // spread: only the count is wrong
           list += (i ? "," : "") + std::string(R"({"id": )") + std::to_string(i) + R"(, "vertices": [[)" + x + "," + y + ",0],[" + x +
                   ".5," + y + ",0],[" + x + ".5," + y + ".5,0]]}";
         }
         mapFile(d / "m.json", list);
       },
       plan + "--map '@/m.json'", 2, {"m.json: 10001 polygons, more than the 10000"}, {"plan.json"}},
      {"map_too_many_stacked",
       [](const fs::path& d) {
         std::string list;  // 129 triangles over the same place, 0.1 m apart in height
         for (int i = 0; i < 129; ++i) {
           const std::string z = std::to_string(0.1 * i);
           list += (i ? "," : "") + std::string(R"({"id": )") + std::to_string(i) + R"(, "vertices": [[0,0,)" + z + "],[1,0," + z + "],[1,1," + z + "]]}";
         }
         mapFile(d / "m.json", list);
       },
       plan + "--map '@/m.json'", 2, {"m.json: 129 polygons over one place", "more than the 128 a map may stack"}, {"plan.json"}},
      {"plan_from_z_huge", nullptr, "plan --map '@/map.json' --from '0 0 1e6 0' --out '@/plan.json'", 2, {"--from", "1e+06"}, {"plan.json"}},
      {"plan_feet_nan", nullptr, "plan --map '@/map.json' --from '0 0 0.9 0' --feet '0 0.1 0 0 0 -0.1 nan 0' --out '@/plan.json'", 2,
       {"--feet"}, {"plan.json"}},
      {"mjcf_box_size_nan",
       [](const fs::path& d) {
         write(d / "box.xml", R"(<mujoco><worldbody><geom name="tread" type="box" size="nan 1 1"/></worldbody></mujoco>)");
         write(d / "s.yaml", "scene:\n  mjcf: box.xml\n");
       },
       "sim mjcf --scenario '@/s.yaml'", 2, {"box.xml: geom 'tread': non-finite"}, {}},
      // --- outputs: never over an input; nothing the user did not ask for; no empty success ---------
      {"plan_out_is_map", nullptr, "plan --map '@/map.json' --from '0 0 0.9 0' --out '@/map.json'", 2,
       {"--out", "map.json: is the input"}, {}, {"map.json"}},
      {"estimate_csv_in_dataset", nullptr, "estimate --dataset '@/ds' --csv '@/ds/camera.yaml'", 2,
       {"--csv", "is inside the input folder"}, {}, {"ds/camera.yaml"}},
      {"map_out_is_dataset", nullptr, "map --dataset '@/ds' --out '@/ds'", 2, {"--out", "is the input"}, {"ds/map.json"}},
      {"depth_txt_only_comments", [](const fs::path& d) { write(d / "ds/depth.txt", "# no frames\n\n"); },
       "map --dataset '@/ds' --out '@/out'", 2, {"depth.txt: lists no depth frames"}, {"out/map.json", "out"}},
      {"depth_txt_dir",
       [](const fs::path& d) {
         fs::remove(d / "ds/depth.txt");
         fs::create_directories(d / "ds/depth.txt");
       },
       "map --dataset '@/ds' --out '@/out'", 2, {"depth.txt: is a directory"}, {"out/map.json"}},
      {"report_run_json_list",
       [](const fs::path& d) {
         reportTemplate(d);
         write(d / "run/run.json", "[1, 2]");
       },
       "report '@/run'", 2, {"run.json: expected an object"}, {"run/report.html", "run/report.html.partial"}},
      {"report_success_string",
       [](const fs::path& d) {
         reportTemplate(d);
         write(d / "run/run.json", R"({"success": "yes", "metrics": {}})");
       },
       "report '@/run'", 2, {"run.json: success: expected true or false"}, {"run/report.html", "run/report.html.partial"}},
      {"report_out_is_input",
       [](const fs::path& d) {
         reportTemplate(d);
         write(d / "run/run.json", R"({"success": true, "metrics": {}})");
       },
       "report '@/run' --out '@/run/run.json'", 2, {"--out", "run.json: is the input"}, {}, {"run/run.json"}},
      {"report_out_is_dir",
       [](const fs::path& d) {
         reportTemplate(d);
         write(d / "run/run.json", R"({"success": true, "metrics": {}})");
         fs::create_directories(d / "pages");
       },
       "report '@/run' --out '@/pages'", 2, {"pages: is a directory"}, {"pages.partial"}},
      {"segment_out_is_file", [](const fs::path& d) { write(d / "out", "a file"); }, seg + "'@/depth.png'", 2,
       {"out: cannot create the output folder"}, {}, {"out"}},
      {"segment_polygons_json_is_dir", [](const fs::path& d) { fs::create_directories(d / "out/polygons.json/x"); },
       seg + "'@/depth.png'", 2, {"out/polygons.json: is a folder, not a file"}, {"out/overlay.png"}},
      {"segment_dataset_out_file_is_dir", [](const fs::path& d) { fs::create_directories(d / "out/segment.json"); },
       "segment --dataset '@/ds' --out '@/out'", 2, {"out/segment.json: is a folder, not a file"}, {}},
      {"map_footholds_json_is_dir", [](const fs::path& d) { fs::create_directories(d / "out/footholds.json"); },
       "map --dataset '@/ds' --out '@/out'", 2, {"out/footholds.json: is a folder, not a file"}, {"out/map.json"}},
      // --- PNG headers checked before decoding ----------------------------------------------------
      {"png_huge_header", [](const fs::path& d) { write(d / "huge.png", pngHeader(32000, 32000, std::string(2000, 'x'))); },
       seg + "'@/huge.png'", 2, {"huge.png: size 32000x32000 does not match camera.yaml 64x48"}, {"out/polygons.json"}},
      {"png_corrupt_data", [](const fs::path& d) { write(d / "bad.png", pngHeader(64, 48, std::string(200, 'x'))); },
       seg + "'@/bad.png'", 2, {"bad.png:"}, {"out/polygons.json"}},
  };
}

class BadInput : public ::testing::TestWithParam<Case> {};

TEST_P(BadInput, ExitsWithOneLineNamingTheProblemAndWritesNothing) {
  const Case& c = GetParam();
  const fs::path dir = fs::temp_directory_path() / ("polygmap_badinput_" + std::to_string(::getpid()) + "_" + c.name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  baseFiles(dir);
  if (c.setup) c.setup(dir);
  const fs::path logs = dir / "logs";
  fs::create_directories(logs);
  std::vector<std::pair<std::string, std::string>> before;
  for (const auto& u : c.unchanged) before.emplace_back(u, test_util::slurp(dir / u));
  const test_util::CommandResult r = test_util::runPolygmapFor(60, expand(c.args, dir), logs);
  ::unsetenv("POLYGMAP_REPORT_TEMPLATE");
  EXPECT_EQ(r.code, c.code) << c.args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("polygmap: error: ", 0), 0u) << r.err;
  for (const auto& w : c.words) EXPECT_NE(r.err.find(w), std::string::npos) << "'" << w << "' not in: " << r.err;
  for (const auto& a : c.absent) EXPECT_FALSE(fs::exists(dir / a)) << a << " was written";
  for (const auto& [f, text] : before) EXPECT_EQ(test_util::slurp(dir / f), text) << f << " was changed";
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Commands, BadInput, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

}  // namespace
}  // namespace polygmap
