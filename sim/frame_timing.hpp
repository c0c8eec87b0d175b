#pragma once
/// @file The per-frame timing of the cycle (depth frame -> map -> footholds -> plan) in the closed
/// loop: one column per stage for frames.csv, and each column's p50 / p90 / max for run.json.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/closed_loop.hpp"

namespace polygmap::sim {

/// The record of the pipeline's last processed frame (Pipeline::lastFrame, lastPerception), no plan.
FrameRecord frameRecord(const pipeline::Pipeline& p);

/// The frame's whole cycle, ms: estimation + self-filter + perception + map + footholds + planning.
double cycleMs(const FrameRecord& f);

/// One column of frames.csv: its name and its value for a frame.
struct FrameColumn {
  const char* name;
  double (*value)(const FrameRecord&);
  bool integer = false;  ///< a count (printed without decimals), not a time
};

/// The columns of frames.csv after `t`, in order: perception's stages and total (total_ms),
/// its polygon count, the map update (map_ms), then the rest of the cycle: estimation since the
/// previous frame, the self-filter, the map update's parts (map.timings), footholds and
/// planning (0 on frames no plan followed), the whole cycle (cycle_ms: estimation + self-filter
/// + perception + map + footholds + planning), and the map's raster cells voted on and traced.
/// Times in ms (wall).
const std::vector<FrameColumn>& frameColumns();

/// frames.csv's text: a header "t,<frameColumns() names>" and one row per record.
std::string framesCsv(const std::vector<FrameRecord>& records);
/// Writes framesCsv(records) to `path` atomically (io/atomic_file.hpp).
/// @throws InputError naming `path` when it cannot be written.
void writeFramesCsv(const std::vector<FrameRecord>& records, const std::string& path);

/// Per time column of frameColumns(): {"p50", "p90", "max"} over the records (linear
/// interpolation between order statistics), ms, and "frames": how many; for footholds_ms and
/// planning_ms the frames a plan followed only (their count in "plans"). Empty object for no records.
nlohmann::json frameTimingSummary(const std::vector<FrameRecord>& records);

/// The q-quantile (0..1) of `v` with linear interpolation between order statistics (reorders
/// v); NaN for an empty v.
double quantile(std::vector<double>& v, double q);

}  // namespace polygmap::sim
