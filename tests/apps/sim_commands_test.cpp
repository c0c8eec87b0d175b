// End-to-end tests of `polygmap sim mjcf|record` and bad input, through the built binary.
#include <gtest/gtest.h>

#include "../command_runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "io/dataset.hpp"
#include "polygmap/core/error.hpp"
#include "sim/mujoco_world.hpp"

extern char** environ;

using namespace polygmap;
namespace fs = std::filesystem;

namespace {

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("polygmap_simcmd_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string operator/(const std::string& s) const { return (path_ / s).string(); }

 private:
  fs::path path_;
};

using polygmap::test_util::slurp;

void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

using RunResult = polygmap::test_util::CommandResult;

/// Runs `polygmap <args>` (args already shell-quoted) with stdout/stderr captured in `tmp`.
RunResult run(const std::string& args, const TempDir& tmp) { return polygmap::test_util::runPolygmap(args, fs::path(tmp / "")); }

/// The last non-empty line of a text, and how many non-empty lines it has.
size_t nonEmptyLines(const std::string& s) {
  std::istringstream in(s);
  std::string l;
  size_t n = 0;
  while (std::getline(in, l)) n += l.empty() ? 0 : 1;
  return n;
}

}  // namespace

TEST(SimCommands, MjcfPrintsLoadableModel) {
  TempDir tmp;
  const RunResult r = run("sim mjcf --scenario stairs_4", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("<mujoco"), std::string::npos);
  EXPECT_NE(r.out.find("surface_"), std::string::npos);
  sim::MujocoWorld world = sim::MujocoWorld::fromXml(r.out);  // throws InputError if MuJoCo refuses it
  EXPECT_NE(world.model(), nullptr);
}

TEST(SimCommands, RecordWritesAConsistentDataset) {
  TempDir tmp;
  const std::string out = tmp / "rec";
  const RunResult r = run("sim record --scenario stairs_4 --duration 2 --out '" + out + "'", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("frames 61/61"), std::string::npos) << r.err;  // the progress line
  EXPECT_FALSE(fs::exists(out + ".partial"));

  const io::Dataset ds = io::readDataset(out);
  // Rates: frames at 30 Hz, IMU and encoders at 500 Hz, LIO at 20 Hz, over t in [0, 2].
  EXPECT_EQ(ds.frames.size(), 61u);
  EXPECT_NEAR(static_cast<double>(ds.imu.size()), 1001.0, 1.0);
  EXPECT_NEAR(static_cast<double>(ds.joints.size()), 1001.0, 1.0);
  EXPECT_EQ(ds.contacts.size(), ds.joints.size());
  EXPECT_EQ(ds.base_groundtruth.size(), ds.joints.size());
  EXPECT_NEAR(static_cast<double>(ds.lio.size()), 41.0, 1.0);
  EXPECT_EQ(ds.camera_groundtruth.size(), ds.frames.size());
  EXPECT_NEAR(ds.frames.back().t, 2.0, 1e-9);
  EXPECT_NEAR(ds.imu.back().t - ds.imu.front().t, 2.0, 1e-9);
  for (const auto& l : ds.lio) EXPECT_GE(l.t_arrival, l.t);

  // camera.yaml: the default L515-like camera on the torso, in mm.
  EXPECT_EQ(ds.camera.intrinsics.width, 640);
  EXPECT_EQ(ds.camera.intrinsics.height, 480);
  EXPECT_EQ(ds.camera.depth_scale, 1000.0);
  ASSERT_TRUE(ds.camera.T_base_camera.has_value());
  ASSERT_TRUE(ds.camera.T_base_lidar.has_value());
  // The optical axis looks forward and down in base_link.
  const Eigen::Vector3d axis = ds.camera.T_base_camera->rotation * Eigen::Vector3d::UnitZ();
  EXPECT_GT(axis.x(), 0.0);
  EXPECT_LT(axis.z(), 0.0);

  // The camera ground truth is the base ground truth composed with the extrinsic (up to the
  // body-vibration jitter, a few mm / tenths of a degree).
  // (Base poses are at 500 Hz, frames at 30 Hz: compare with the nearest base sample, < 1 ms away.)
  size_t j = 0;
  for (const auto& c : ds.camera_groundtruth) {
    while (j + 1 < ds.base_groundtruth.size() &&
           std::abs(ds.base_groundtruth[j + 1].t - c.t) <= std::abs(ds.base_groundtruth[j].t - c.t)) {
      ++j;
    }
    ASSERT_NEAR(ds.base_groundtruth[j].t, c.t, 1e-3);
    const Pose expect = ds.base_groundtruth[j].pose * *ds.camera.T_base_camera;
    EXPECT_LT((expect.translation - c.pose.translation).norm(), 0.02) << "t = " << c.t;
    EXPECT_LT(expect.rotation.angularDistance(c.pose.rotation), 0.03) << "t = " << c.t;
  }

  // Ground truth surfaces: stairs_4 has 4 treads at 0.13 m rises, and the label images name them.
  std::set<int> ids;
  int treads = 0;
  for (const auto& s : ds.surfaces) {
    ids.insert(s.id);
    if (s.name.rfind("tread_", 0) == 0) {
      ++treads;
      EXPECT_NEAR(std::fmod(s.height + 1e-9, 0.13), 0.0, 1e-6) << s.name;
    }
  }
  EXPECT_EQ(treads, 4);
  std::set<int> seen;
  double valid = 0;
  for (size_t i = 0; i < ds.frames.size(); i += 20) {
    ASSERT_TRUE(ds.hasLabels(i));
    const cv::Mat1i labels = ds.labels(i);
    for (int id : labels) seen.insert(id);
    valid += ds.depth(i).countValid(0.25f, 4.0f) / (640.0 * 480.0);
  }
  for (int id : seen) EXPECT_TRUE(id == 0 || ids.count(id)) << "label " << id << " is not a surface";
  EXPECT_GE(seen.size(), 3u);  // background/0, the floor and at least one tread in view
  EXPECT_GT(valid / 4.0, 0.5);

  // The folder is not overwritten without --force.
  const RunResult again = run("sim record --scenario stairs_4 --duration 0.1 --out '" + out + "'", tmp);
  EXPECT_EQ(again.code, 2);
  EXPECT_EQ(nonEmptyLines(again.err), 1u) << again.err;  // refused before anything is set up or printed
  EXPECT_NE(again.err.find("already exists (use --force to replace it)"), std::string::npos) << again.err;
  EXPECT_EQ(io::readDataset(out).frames.size(), 61u);
}

// SIGINT stops the recording cleanly: exit non-zero, only <dir>.partial is left.
TEST(SimCommands, InterruptedRecordLeavesOnlyPartial) {
  TempDir tmp;
  const std::string out = tmp / "rec";
  writeText(tmp / "small.yaml", "sim:\n  camera: {width: 160, height: 120, fx: 115, fy: 115, cx: 79.5, cy: 59.5}\n");
  const std::string cfg = tmp / "small.yaml";
  const std::string log = tmp / "stderr.txt";
  std::vector<std::string> args{POLYGMAP_BINARY, "sim", "record", "--scenario", "stairs_4", "--duration", "60",
                                "--config", cfg, "--out", out};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, POLYGMAP_BINARY, &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  // Wait until a few frames are on disk, then interrupt.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    if (nonEmptyLines(slurp(out + ".partial/depth.txt")) >= 5) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal instead of stopping cleanly";
  EXPECT_NE(WEXITSTATUS(status), 0);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::exists(out + ".partial/camera.yaml"));
  EXPECT_NE(slurp(log).find("interrupted"), std::string::npos) << slurp(log);
  // What is in .partial is readable as far as it got (every listed frame was written whole).
  EXPECT_GE(io::readDataset(out + ".partial").frames.size(), 3u);
}

TEST(SimCommands, MalformedScenarioExits2NamingFileAndKey) {
  TempDir tmp;
  writeText(tmp / "bad.yaml", "scene:\n  steps: lots\n  rise: 0.13\n");
  for (const char* sub : {"mjcf", "record --duration 0.1 --out x"}) {
    const RunResult r = run(std::string("sim ") + sub + " --scenario '" + (tmp / "bad.yaml") + "'", tmp);
    EXPECT_EQ(r.code, 2) << sub << ": " << r.err;
    EXPECT_EQ(nonEmptyLines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("bad.yaml"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("steps"), std::string::npos) << r.err;
  }
  const RunResult unknown = run("sim mjcf --scenario no_such_scenario", tmp);
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("no_such_scenario"), std::string::npos) << unknown.err;
}

TEST(SimCommands, MalformedMjcfExits2) {
  TempDir tmp;
  writeText(tmp / "broken.xml", "<mujoco><worldbody><geom type=\"box\" size=\"1 1\"></worldbody>\n");
  writeText(tmp / "user.yaml", "scene: {mjcf: broken.xml}\n");
  const RunResult r = run("sim mjcf --scenario '" + (tmp / "user.yaml") + "'", tmp);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(nonEmptyLines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("broken.xml"), std::string::npos) << r.err;
}

TEST(SimCommands, BadConfigExits2) {
  TempDir tmp;
  writeText(tmp / "bad.yaml", "robot:\n  thigh: 3\n");
  const RunResult c = run("config --config '" + (tmp / "bad.yaml") + "'", tmp);
  EXPECT_EQ(c.code, 2);
  EXPECT_EQ(nonEmptyLines(c.err), 1u) << c.err;
  EXPECT_NE(c.err.find("bad.yaml: robot.thigh: value 3 out of range"), std::string::npos) << c.err;
  const RunResult r = run("sim record --scenario stairs_4 --duration 0.1 --config '" + (tmp / "bad.yaml") + "' --out '" +
                              (tmp / "rec") + "'", tmp);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("robot.thigh"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "rec"));
  EXPECT_FALSE(fs::exists(tmp / "rec.partial"));
}
