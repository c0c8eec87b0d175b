// The per-frame timing table of the closed loop (sim/frame_timing.hpp): the quantiles, the
// cycle's sum, the plan-only columns and frames.csv's layout.
#include "sim/frame_timing.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "polygmap/core/error.hpp"

namespace polygmap::sim {
namespace {

TEST(FrameTiming, QuantileInterpolatesBetweenOrderStatistics) {
  std::vector<double> v{4.0, 1.0, 3.0, 2.0, 5.0};
  EXPECT_DOUBLE_EQ(quantile(v, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(quantile(v, 0.9), 4.6);  // k = 3.6: 4 + 0.6 (5 - 4)
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 5.0);
  std::vector<double> one{7.0};
  EXPECT_DOUBLE_EQ(quantile(one, 0.9), 7.0);
  std::vector<double> none;
  EXPECT_TRUE(std::isnan(quantile(none, 0.5)));
}

FrameRecord record(double t, double perception, double map, double estimation) {
  FrameRecord f;
  f.stamp = t;
  f.timings.total = perception;
  f.map_ms = map;
  f.estimation_ms = estimation;
  f.self_filter_ms = 0.1;
  f.map.timings.vote = 0.5 * map;
  return f;
}

TEST(FrameTiming, SummaryPerStageAndCycle) {
  std::vector<FrameRecord> r;
  for (int k = 0; k < 11; ++k) r.push_back(record(k / 30.0, 1.0 + k, 0.2 * k, 0.05));
  r[4].plan = {0.3, 2.0};
  r[4].plans = 1;
  const nlohmann::json s = frameTimingSummary(r);
  // perception 1 .. 11: p50 6, p90 10, max 11
  EXPECT_DOUBLE_EQ(s["total"]["p50"].get<double>(), 6.0);
  EXPECT_DOUBLE_EQ(s["total"]["p90"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(s["total"]["max"].get<double>(), 11.0);
  EXPECT_EQ(s["total"]["frames"].get<int>(), 11);
  EXPECT_NEAR(s["map"]["p50"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(s["map_vote"]["max"].get<double>(), 1.0, 1e-12);
  // Footholds and planning over the frames a plan followed only.
  EXPECT_EQ(s["planning"]["plans"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(s["planning"]["p50"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(s["footholds"]["max"].get<double>(), 0.3);
  // The cycle: estimation + self-filter + perception + map (+ footholds + planning): frame 10
  // is 0.05 + 0.1 + 11 + 2 = 13.15; frame 4 is 0.05 + 0.1 + 5 + 0.8 + 2.3 = 8.25.
  EXPECT_NEAR(s["cycle"]["max"].get<double>(), 13.15, 1e-12);
  const auto& cols = frameColumns();
  const auto cycle = std::find_if(cols.begin(), cols.end(), [](const FrameColumn& c) { return std::string(c.name) == "cycle_ms"; });
  ASSERT_NE(cycle, cols.end());
  EXPECT_NEAR(cycle->value(r[4]), 8.25, 1e-12);
  EXPECT_TRUE(frameTimingSummary({}).empty());
}

TEST(FrameTiming, CsvHasOneRowPerFrameAndEveryColumn) {
  const std::string path = (std::filesystem::temp_directory_path() / "polygmap_frame_timing_test.csv").string();
  std::vector<FrameRecord> r{record(0.0, 1.5, 0.25, 0.01), record(1.0 / 30, 2.5, 0.5, 0.02)};
  r[1].polygons = 7;
  writeFramesCsv(r, path);
  std::ifstream in(path);
  std::string header, row0, row1, extra;
  ASSERT_TRUE(std::getline(in, header));
  ASSERT_TRUE(std::getline(in, row0));
  ASSERT_TRUE(std::getline(in, row1));
  EXPECT_FALSE(std::getline(in, extra));
  // The columns the report and the climb's test read, in their order.
  EXPECT_EQ(header.rfind("t,validity_ms,diffusion_ms,normals_ms,contours_ms,planes_ms,world_ms,total_ms,polygons,map_ms,", 0), 0u);
  const auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string c; std::getline(ss, c, ',');) out.push_back(c);
    return out;
  };
  const auto h = split(header), v = split(row1);
  ASSERT_EQ(h.size(), frameColumns().size() + 1);
  ASSERT_EQ(v.size(), h.size());
  EXPECT_EQ(v[8], "7");  // polygons, a count
  EXPECT_NEAR(std::stod(v[7]), 2.5, 1e-9);
  EXPECT_NEAR(std::stod(v[9]), 0.5, 1e-9);
  std::filesystem::remove(path);
  EXPECT_THROW(writeFramesCsv(r, "/nonexistent-dir/frames.csv"), InputError);
}

}  // namespace
}  // namespace polygmap::sim
