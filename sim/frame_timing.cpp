#include "sim/frame_timing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "io/atomic_file.hpp"
#include "polygmap/core/error.hpp"

namespace polygmap::sim {

double cycleMs(const FrameRecord& f) {
  return f.estimation_ms + f.self_filter_ms + f.timings.total + f.map_ms + f.plan.footholds + f.plan.planning;
}

FrameRecord frameRecord(const pipeline::Pipeline& p) {
  const pipeline::FrameReport& f = p.lastFrame();
  FrameRecord r;
  r.stamp = f.stamp;
  r.timings = p.lastPerception().timings;
  r.polygons = f.polygons;
  r.map_ms = f.map_ms;
  r.estimation_ms = f.estimation_ms;
  r.self_filter_ms = f.self_filter_ms;
  r.map = f.map;
  return r;
}

namespace {

bool isPlanColumn(const char* name) { return !std::strcmp(name, "footholds_ms") || !std::strcmp(name, "planning_ms"); }

}  // namespace

const std::vector<FrameColumn>& frameColumns() {
  static const std::vector<FrameColumn> columns = {
      {"validity_ms", [](const FrameRecord& f) { return f.timings.validity; }},
      {"diffusion_ms", [](const FrameRecord& f) { return f.timings.diffusion; }},
      {"normals_ms", [](const FrameRecord& f) { return f.timings.normals; }},
      {"contours_ms", [](const FrameRecord& f) { return f.timings.contours; }},
      {"planes_ms", [](const FrameRecord& f) { return f.timings.planes; }},
      {"world_ms", [](const FrameRecord& f) { return f.timings.world; }},
      {"total_ms", [](const FrameRecord& f) { return f.timings.total; }},
      {"polygons", [](const FrameRecord& f) { return double(f.polygons); }, true},
      {"map_ms", [](const FrameRecord& f) { return f.map_ms; }},
      {"estimation_ms", [](const FrameRecord& f) { return f.estimation_ms; }},
      {"self_filter_ms", [](const FrameRecord& f) { return f.self_filter_ms; }},
      {"map_validate_ms", [](const FrameRecord& f) { return f.map.timings.validate; }},
      {"map_associate_ms", [](const FrameRecord& f) { return f.map.timings.associate; }},
      {"map_xy_offset_ms", [](const FrameRecord& f) { return f.map.timings.xy_offset; }},
      {"map_drift_ms", [](const FrameRecord& f) { return f.map.timings.drift; }},
      {"map_merge_ms", [](const FrameRecord& f) { return f.map.timings.merge; }},
      {"map_vote_ms", [](const FrameRecord& f) { return f.map.timings.vote; }},
      {"map_outline_ms", [](const FrameRecord& f) { return f.map.timings.outline; }},
      {"map_prune_ms", [](const FrameRecord& f) { return f.map.timings.prune; }},
      {"footholds_ms", [](const FrameRecord& f) { return f.plan.footholds; }},
      {"planning_ms", [](const FrameRecord& f) { return f.plan.planning; }},
      {"cycle_ms", cycleMs},
      {"map_voted_cells", [](const FrameRecord& f) { return double(f.map.voted_cells); }, true},
      {"map_outline_cells", [](const FrameRecord& f) { return double(f.map.outline_cells); }, true},
  };
  return columns;
}

std::string framesCsv(const std::vector<FrameRecord>& records) {
  std::ostringstream out;
  out << "t";
  for (const FrameColumn& c : frameColumns()) out << "," << c.name;
  out << "\n";
  char b[64];
  for (const FrameRecord& f : records) {
    std::snprintf(b, sizeof b, "%.4f", f.stamp);
    out << b;
    for (const FrameColumn& c : frameColumns()) {
      std::snprintf(b, sizeof b, c.integer ? ",%.0f" : ",%.6f", c.value(f));
      out << b;
    }
    out << "\n";
  }
  return out.str();
}

void writeFramesCsv(const std::vector<FrameRecord>& records, const std::string& path) {
  writeFileAtomic(path, framesCsv(records));
}

double quantile(std::vector<double>& v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double k = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(k)), hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (k - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

nlohmann::json frameTimingSummary(const std::vector<FrameRecord>& records) {
  nlohmann::json j = nlohmann::json::object();
  if (records.empty()) return j;
  std::vector<double> v;
  for (const FrameColumn& c : frameColumns()) {
    if (c.integer) continue;
    const bool plan_only = isPlanColumn(c.name);
    v.clear();
    for (const FrameRecord& f : records) {
      if (!plan_only || f.plans > 0) v.push_back(c.value(f));
    }
    if (v.empty()) continue;
    nlohmann::json s = {{"p50", quantile(v, 0.5)}, {"p90", quantile(v, 0.9)}, {"max", v.back()}};
    s[plan_only ? "plans" : "frames"] = v.size();
    j[std::string(c.name, std::strlen(c.name) - 3)] = s;  // without "_ms"
  }
  return j;
}

}  // namespace polygmap::sim
