// End-to-end tests of `polygmap climb` (the closed loop, full default camera: stairs_4 DS takes
// ~10 s wall on the 2-core machine; at 320x240 the map is too coarse for the 0.28 m treads).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>
#include <sys/wait.h>

namespace {

int run(const std::string& args, std::string* out = nullptr) {
  const std::string log = ::testing::TempDir() + "/climb_cmd_log.txt";
  const int st = std::system((std::string(POLYGMAP_BINARY) + " " + args + " > " + log + " 2>&1").c_str());
  if (out) {
    std::ifstream in(log);
    *out = std::string(std::istreambuf_iterator<char>(in), {});
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(ClimbCommand, Stairs4DoubleStepEndToEnd) {
  const std::string dir = ::testing::TempDir() + "/climb_stairs4_ds";
  std::filesystem::remove_all(dir);
  std::string out;
  ASSERT_EQ(run("climb --scenario stairs_4 --gait DS --quiet --out " + dir, &out), 0) << out;
  EXPECT_NE(out.find("Table I"), std::string::npos) << out;
  EXPECT_NE(out.find("SUCCESS"), std::string::npos) << out;
  std::ifstream in(dir + "/run.json");
  ASSERT_TRUE(in);
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["success"].get<bool>());
  // 4 treads in DS: at least 8 footsteps on the stairs after the approach.
  EXPECT_GE(j["metrics"]["steps"].get<int>(), 8);
  EXPECT_LE(j["metrics"]["e_m_mm"].get<double>(), 5.0);
  EXPECT_GE(j["metrics"]["min_support"].get<double>(), 0.75);
  // Every frame reaches perception (30 Hz camera): the simulated-time rate.
  EXPECT_GE(j["metrics"]["perception_hz_sim"].get<double>(), 29.0);
  EXPECT_EQ(j["metrics"]["refused_out_of_order"].get<long>(), 0);
  for (const char* f : {"/steps.csv", "/trajectories.csv", "/map.json"}) EXPECT_TRUE(std::filesystem::exists(dir + f)) << f;
  EXPECT_TRUE(j["config"].get<std::string>().find("loop.landing_sigma") != std::string::npos);
}

TEST(ClimbCommand, Stairs4SingleStepReplansAtEveryTouchdown) {
  // SS: one foot per tread, replanned online from the current (staggered) soles at every
  // touchdown: every executed step comes from its own plan.
  const std::string dir = ::testing::TempDir() + "/climb_stairs4_ss";
  std::filesystem::remove_all(dir);
  std::string out;
  ASSERT_EQ(run("climb --scenario stairs_4 --gait SS --quiet --out " + dir, &out), 0) << out;
  EXPECT_NE(out.find("SUCCESS"), std::string::npos) << out;
  std::ifstream in(dir + "/run.json");
  ASSERT_TRUE(in);
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["success"].get<bool>());
  const int steps = j["metrics"]["steps"].get<int>();
  EXPECT_GE(steps, 5);  // 4 treads, one foot each, then the feet squared on the top
  EXPECT_GE(j["metrics"]["plans"].get<int>(), steps);
  EXPECT_LE(j["metrics"]["e_m_mm"].get<double>(), 5.0);
  EXPECT_GE(j["metrics"]["min_support"].get<double>(), 0.75);
  EXPECT_GE(j["metrics"]["perception_hz_sim"].get<double>(), 29.0);
  // Alternating feet (single step): no foot swings twice in a row.
  std::ifstream st(dir + "/steps.csv");
  std::string line, prev;
  std::getline(st, line);  // header
  while (std::getline(st, line)) {
    const size_t a = line.find(',', line.find(',') + 1) + 1;
    const std::string side = line.substr(a, line.find(',', a) - a);
    EXPECT_NE(side, prev) << line;
    prev = side;
  }
}

TEST(ClimbCommand, BadInputExitsTwo) {
  std::string out;
  EXPECT_EQ(run("climb --scenario no_such_scenario --quiet", &out), 2) << out;
  EXPECT_EQ(run("climb --scenario stairs_4 --gait XS --quiet", &out), 2) << out;
  EXPECT_NE(out.find("gait"), std::string::npos) << out;
  EXPECT_EQ(run("suite --n 0", &out), 2) << out;
}

}  // namespace
