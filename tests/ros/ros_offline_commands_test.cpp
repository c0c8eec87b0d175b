// End-to-end tests of `polygmap export` and `polygmap replay` through the built binary: a short
// stairs_4 recording written as a bag and replayed through the node's pipeline (every exported
// depth frame processed, the same plan on every replay), and bad input (exit 2, one line).
#include <gtest/gtest.h>

#include "../command_runner.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

using polygmap::test_util::slurp;

using RunResult = polygmap::test_util::CommandResult;

int lineCount(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

class RosOfflineCommands : public ::testing::Test {
 protected:
  static fs::path dir() { return fs::temp_directory_path() / ("polygmap_roscmd_" + std::to_string(::getpid())); }

  static RunResult run(const std::string& args) { return polygmap::test_util::runPolygmap(args, dir()); }

  // One recording shared by the tests: the first 5 s of stairs_4 (standing, then walking to the
  // first riser), depth at 10 Hz.
  static void SetUpTestSuite() {
    fs::remove_all(dir());
    fs::create_directories(dir());
    std::ofstream((dir() / "cam.yaml").string()) << "sim:\n  camera:\n    rate_hz: 10\n";
    const RunResult r = run("sim record --scenario stairs_4 --duration 5 --config '" + (dir() / "cam.yaml").string() +
                            "' --out '" + (dir() / "ds").string() + "'");
    recorded_ = r.code == 0;
    if (!recorded_) std::fprintf(stderr, "sim record failed: %s\n", r.err.c_str());
  }
  static void TearDownTestSuite() { fs::remove_all(dir()); }

  // Depth frames listed in the dataset's depth.txt (comment lines start with '#').
  static int datasetDepthFrames() {
    std::ifstream in((dir() / "ds" / "depth.txt").string());
    int n = 0;
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#') ++n;
    return n;
  }

  static bool recorded_;
};
bool RosOfflineCommands::recorded_ = false;

TEST_F(RosOfflineCommands, ExportedBagReplaysEveryFrameAndTheSamePlanTwice) {
  ASSERT_TRUE(recorded_);
  const std::string bag = (dir() / "run.bag").string();
  const RunResult ex = run("export --dataset '" + (dir() / "ds").string() + "' --bag '" + bag + "'");
  ASSERT_EQ(ex.code, 0) << ex.err;
  ASSERT_TRUE(fs::exists(bag));
  const int frames = datasetDepthFrames();
  ASSERT_GT(frames, 20);  // 5 s at 10 Hz
  std::smatch m;
  ASSERT_TRUE(std::regex_search(ex.err, m, std::regex("(\\d+) depth frames"))) << ex.err;
  EXPECT_EQ(std::stoi(m[1]), frames);

  const std::string plan1 = (dir() / "plan1.json").string(), plan2 = (dir() / "plan2.json").string();
  const RunResult r1 = run("replay '" + bag + "' --out '" + plan1 + "'");
  ASSERT_EQ(r1.code, 0) << r1.err;
  ASSERT_TRUE(std::regex_search(r1.err, m, std::regex("(\\d+) frames processed, (\\d+) plans ok, (\\d+) messages refused")))
      << r1.err;
  EXPECT_EQ(std::stoi(m[1]), frames);  // every exported frame reaches the pipeline
  EXPECT_GT(std::stoi(m[2]), 0);       // the robot in front of stairs_4 has a plan
  EXPECT_EQ(std::stoi(m[3]), 0);       // a dataset the simulator wrote has no invalid message
  EXPECT_NE(r1.out.find("map polygons"), std::string::npos) << r1.out;

  const nlohmann::json plan = nlohmann::json::parse(slurp(plan1));
  ASSERT_TRUE(plan.contains("ok"));
  if (plan["ok"].get<bool>()) {
    ASSERT_TRUE(plan.contains("timeTrajectory") && plan.contains("footIndexTrajectory")) << plan.dump().substr(0, 400);
    EXPECT_GT(plan["timeTrajectory"].size(), 0u);
    EXPECT_EQ(plan["timeTrajectory"].size(), plan["footIndexTrajectory"].size());
  }

  // Replay is deterministic: the merger orders the bag's messages the same way every time.
  const RunResult r2 = run("replay '" + bag + "' --out '" + plan2 + "'");
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(slurp(plan1), slurp(plan2));
}

TEST_F(RosOfflineCommands, ExportKeepsAnExistingBagUnlessForced) {
  ASSERT_TRUE(recorded_);
  const std::string bag = (dir() / "kept.bag").string();
  std::ofstream(bag) << "precious";
  const RunResult r = run("export --dataset '" + (dir() / "ds").string() + "' --bag '" + bag + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("exists"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(bag), "precious");  // nothing already written is lost
  const RunResult f = run("export --force --dataset '" + (dir() / "ds").string() + "' --bag '" + bag + "'");
  EXPECT_EQ(f.code, 0) << f.err;
  EXPECT_NE(slurp(bag), "precious");
}

TEST_F(RosOfflineCommands, BadInputExitsTwoWithOneLine) {
  const std::string missing = (dir() / "nope").string();
  const RunResult e1 = run("export --dataset '" + missing + "' --bag '" + (dir() / "x.bag").string() + "'");
  EXPECT_EQ(e1.code, 2) << e1.err;
  EXPECT_EQ(lineCount(e1.err), 1) << e1.err;
  EXPECT_FALSE(fs::exists(dir() / "x.bag"));

  const RunResult r1 = run("replay '" + missing + ".bag'");
  EXPECT_EQ(r1.code, 2) << r1.err;
  EXPECT_EQ(lineCount(r1.err), 1) << r1.err;

  const std::string garbage = (dir() / "garbage.bag").string();
  std::ofstream(garbage) << "#ROSBAG V2.0\nthis is not a bag\n";
  const RunResult r2 = run("replay '" + garbage + "'");
  EXPECT_EQ(r2.code, 2) << r2.err;
  EXPECT_EQ(lineCount(r2.err), 1) << r2.err;

  const std::string empty = (dir() / "empty.bag").string();
  std::ofstream{empty};
  const RunResult r3 = run("replay '" + empty + "'");
  EXPECT_EQ(r3.code, 2) << r3.err;
  EXPECT_EQ(lineCount(r3.err), 1) << r3.err;
}

}  // namespace
