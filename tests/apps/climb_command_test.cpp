// End-to-end tests of `polygmap climb` (the closed loop, full default camera: stairs_4 DS takes
// ~10 s wall on the 2-core machine; at 320x240 the map is too coarse for the 0.28 m treads).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

namespace {

/// A CSV file as its header and rows of fields (no quoted fields).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i) if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) f.push_back(x);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

Csv readCsv(const std::string& path) {
  Csv c;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return c;
  c.header = splitCsvLine(line);
  while (std::getline(in, line)) if (!line.empty()) c.rows.push_back(splitCsvLine(line));
  return c;
}

int run(const std::string& args, std::string* out = nullptr) {
  const std::string log = ::testing::TempDir() + "/climb_cmd_log_" + std::to_string(::getpid()) + ".txt";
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
  ASSERT_EQ(run("climb --scenario stairs_4 --gait DS --robot kinematic --no-report --quiet --out " + dir, &out), 0) << out;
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
  // The estimator on the run's streams: the fused odometry within a few centimetres of the true
  // base over the whole climb, every trajectory row rated, the base height within 1 cm.
  EXPECT_NE(out.find("odometry vs the true base"), std::string::npos) << out;
  const auto& fused = j["estimation"]["odom_fused"];
  EXPECT_NEAR(j["estimation"]["rate_hz"].get<double>(), 50.0, 1.0);
  EXPECT_GT(fused["samples"].get<int>(), 500);
  EXPECT_GT(fused["rmse_mm"].get<double>(), 0.0);
  EXPECT_LT(fused["rmse_mm"].get<double>(), 30.0);
  EXPECT_LT(fused["max_z_error_mm"].get<double>(), 10.0);
  EXPECT_LE(fused["rmse_mm"].get<double>(), fused["max_error_mm"].get<double>());
  EXPECT_EQ(j["scenario_path"], "scenarios/stairs_4.yaml");  // a name: the tree's file, no machine path

  // frames.csv: one row per processed depth frame, in stamp order, with the stage times (ms) of
  // perception: non-negative, the stages summing to at most the frame's total.
  const Csv fr = readCsv(dir + "/frames.csv");
  const std::vector<std::string> stages = {"validity_ms", "diffusion_ms", "normals_ms", "contours_ms", "planes_ms", "world_ms"};
  for (const auto& c : stages) ASSERT_GE(fr.col(c), 0) << c;
  const int ct = fr.col("t"), ctot = fr.col("total_ms"), cpoly = fr.col("polygons"), cmap = fr.col("map_ms");
  ASSERT_GE(cmap, 0);
  ASSERT_GE(ct, 0);
  ASSERT_GE(ctot, 0);
  ASSERT_GE(cpoly, 0);
  EXPECT_EQ(static_cast<long>(fr.rows.size()), j["metrics"]["frames_processed"].get<long>());
  EXPECT_EQ(j["metrics"]["frame_records_missed"].get<long>(), 0);
  ASSERT_FALSE(fr.rows.empty());
  double prev_t = -1.0, sum_total = 0.0;
  std::vector<double> stage_sum(stages.size(), 0.0);
  int with_polygons = 0;
  double map_total = 0.0;
  for (const auto& row : fr.rows) {
    ASSERT_EQ(row.size(), fr.header.size());
    const double t = std::stod(row[ct]), total = std::stod(row[ctot]);
    EXPECT_GT(t, prev_t);
    prev_t = t;
    EXPECT_GT(total, 0.0);
    EXPECT_LT(total, 10000.0);  // a frame never takes 10 s
    double sum = 0.0;
    for (size_t k = 0; k < stages.size(); ++k) {
      const double v = std::stod(row[fr.col(stages[k])]);
      EXPECT_GE(v, 0.0) << stages[k];
      sum += v;
      stage_sum[k] += v;
    }
    EXPECT_LE(sum, total + 1e-5) << "t " << t;  // + the 6-decimal rounding of 7 values
    sum_total += total;
    if (std::stoi(row[cpoly]) > 0) ++with_polygons;
    const double map_ms = std::stod(row[cmap]);  // the map update, outside perception's total
    EXPECT_GE(map_ms, 0.0);
    EXPECT_LT(map_ms, 10000.0);
    map_total += map_ms;
  }
  EXPECT_GT(map_total, 0.0);
  // Every stage does measurable work over the run; most of the total is in the stages.
  for (size_t k = 0; k < stages.size(); ++k) EXPECT_GT(stage_sum[k], 0.0) << stages[k];
  double stages_total = 0.0;
  for (double v : stage_sum) stages_total += v;
  EXPECT_GT(stages_total, 0.5 * sum_total);
  EXPECT_GT(with_polygons, static_cast<int>(fr.rows.size()) / 2);  // the stairs are in view
  // Frames at the camera rate (30 Hz): consecutive stamps about 1/30 s apart on average.
  EXPECT_NEAR((prev_t - std::stod(fr.rows.front()[ct])) / (fr.rows.size() - 1), 1.0 / 30.0, 0.005);

  // The rest of the cycle per frame: the map update's parts within it, and the whole cycle the
  // sum of its stages; footholds and planning on the frames a plan followed (each plan's).
  const std::vector<std::string> parts = {"map_validate_ms", "map_associate_ms", "map_xy_offset_ms", "map_drift_ms",
                                          "map_merge_ms", "map_vote_ms", "map_outline_ms", "map_prune_ms"};
  for (const char* c : {"estimation_ms", "self_filter_ms", "footholds_ms", "planning_ms", "cycle_ms", "map_voted_cells", "map_outline_cells"}) {
    ASSERT_GE(fr.col(c), 0) << c;
  }
  for (const auto& c : parts) ASSERT_GE(fr.col(c), 0) << c;
  int planned = 0;
  double vote_total = 0.0, estimation_total = 0.0;
  for (const auto& row : fr.rows) {
    const auto v = [&](const std::string& c) { return std::stod(row[fr.col(c)]); };
    double sum = 0.0;
    for (const auto& c : parts) {
      EXPECT_GE(v(c), 0.0) << c;
      sum += v(c);
    }
    EXPECT_LE(sum, v("map_ms") + 1e-4) << "t " << row[ct];  // the parts inside the update's wall time
    const double cycle = v("estimation_ms") + v("self_filter_ms") + v("total_ms") + v("map_ms") + v("footholds_ms") + v("planning_ms");
    EXPECT_NEAR(v("cycle_ms"), cycle, 1e-4) << "t " << row[ct];
    if (v("planning_ms") > 0.0) ++planned;
    vote_total += v("map_vote_ms");
    estimation_total += v("estimation_ms");
  }
  EXPECT_GT(vote_total, 0.0);       // the voted outline ran (merge_shape vote, with the frames' view)
  EXPECT_GT(estimation_total, 0.0);  // the IMU and encoders between frames
  // One plan per step pair in DS, each after some frame (the first plans may follow the same one).
  EXPECT_GE(planned, 1);
  EXPECT_LE(planned, j["metrics"]["plans"].get<int>());
  // run.json: p50 <= p90 <= max per stage over the frames.
  const auto& tj = j["timing_ms"];
  for (const char* stage : {"cycle", "total", "map", "map_vote", "map_outline", "estimation", "planning"}) {
    ASSERT_TRUE(tj.contains(stage)) << stage;
    EXPECT_LE(tj[stage]["p50"].get<double>(), tj[stage]["p90"].get<double>()) << stage;
    EXPECT_LE(tj[stage]["p90"].get<double>(), tj[stage]["max"].get<double>()) << stage;
  }
  EXPECT_EQ(tj["cycle"]["frames"].get<long>(), static_cast<long>(fr.rows.size()));
  EXPECT_EQ(tj["planning"]["plans"].get<int>(), planned);

  // trajectories.csv: has_lidar is 0/1, 0 only before the first LIO sample.
  const Csv tr = readCsv(dir + "/trajectories.csv");
  const int ch = tr.col("has_lidar");
  ASSERT_GE(ch, 0);
  ASSERT_FALSE(tr.rows.empty());
  bool seen = false;
  for (const auto& row : tr.rows) {
    const int h = std::stoi(row[ch]);
    ASSERT_TRUE(h == 0 || h == 1) << row[ch];
    if (seen) {
      EXPECT_EQ(h, 1) << "t " << row[0];
    }
    seen = seen || h == 1;
  }
  EXPECT_TRUE(seen);
}

TEST(ClimbCommand, Stairs4SingleStepReplansAtEveryTouchdown) {
  // SS: one foot per tread, replanned online from the current (staggered) soles at every
  // touchdown: every executed step comes from its own plan.
  const std::string dir = ::testing::TempDir() + "/climb_stairs4_ss";
  std::filesystem::remove_all(dir);
  std::string out;
  ASSERT_EQ(run("climb --scenario stairs_4 --gait SS --robot kinematic --no-report --quiet --out " + dir, &out), 0) << out;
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

TEST(ClimbCommand, NoPlanMeansStandingAndReplanningThenASafeStopWithTheReason) {
  // 0.25 m risers: beyond max_step_up (0.20 m), so no plan up the first riser exists however
  // good the map gets. DS walks up to it (two steps per plan), then stands and replans every
  // 0.5 s for loop.replan_wait (1.5 s): three failed plans, then the safe stop with the reason.
  const std::string dir = ::testing::TempDir() + "/climb_too_high";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string yaml = dir + "/too_high.yaml";
  std::ofstream(yaml) << "name: too_high\ndescription: risers too high to climb\nscene:\n  steps: 3\n  rise: 0.25\n"
                         "  run: 0.30\n  width: 1.0\nstart: {x: -0.8, y: 0.0, yaw_deg: 0.0}\nseed: 3\n";
  std::string out;
  ASSERT_EQ(run("climb --scenario " + yaml + " --gait DS --robot kinematic --no-report --quiet --out " + dir + "/run", &out), 1) << out;
  std::ifstream in(dir + "/run/run.json");
  ASSERT_TRUE(in) << out;
  const auto j = nlohmann::json::parse(in);
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_TRUE(j["safe_stop"].get<bool>());
  EXPECT_EQ(j["scenario_path"], yaml);  // a path: as given
  EXPECT_NE(j["reason"].get<std::string>().find("step too high"), std::string::npos) << j["reason"];
  const int steps = j["metrics"]["steps"].get<int>(), plans = j["metrics"]["plans"].get<int>();
  EXPECT_EQ(steps % 2, 0);
  EXPECT_EQ(plans - steps / 2, 3) << steps << " steps, " << plans << " plans";
  // Every executed step stayed on the floor (surface 1).
  const Csv c = readCsv(dir + "/run/steps.csv");
  ASSERT_EQ(static_cast<int>(c.rows.size()), steps);
  for (const auto& r : c.rows) EXPECT_EQ(r[c.col("surface_id")], "1");
}

TEST(ClimbCommand, BadInputExitsTwo) {
  std::string out;
  EXPECT_EQ(run("climb --scenario no_such_scenario --quiet", &out), 2) << out;
  EXPECT_EQ(run("climb --scenario stairs_4 --gait XS --quiet", &out), 2) << out;
  EXPECT_NE(out.find("gait"), std::string::npos) << out;
  EXPECT_EQ(run("suite --n 0", &out), 2) << out;
}

}  // namespace
