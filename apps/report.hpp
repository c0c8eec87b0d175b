#pragma once
/// @file The run report (issue 9): one self-contained HTML page per run or suite folder, made
/// from the page template bundled at build time (report/, `report_bundle` target: three.js and
/// uPlot inlined) with the folder's data embedded as JSON.
///
/// A run folder (`polygmap climb --out DIR`) must hold run.json; steps.csv, trajectories.csv,
/// map.json, scene.json, footholds.json and frames.csv are embedded when present (the page says
/// which are missing). A suite folder (`polygmap suite --out DIR`) holds suite.json.

#include <string>

#include <nlohmann/json.hpp>

namespace polygmap::apps {

/// The page template: $POLYGMAP_REPORT_TEMPLATE when set, else the build's bundle.
std::string reportTemplatePath();
/// Throws InputError (one line) when the template does not exist.
void checkReportTemplate();
/// The data object the page reads (kind "run" or "suite"). Throws InputError when the folder
/// has neither run.json nor suite.json or a file is not valid JSON.
nlohmann::json reportData(const std::string& run_dir);
/// `template_html` with its data marker replaced by `data` (every '<' escaped as \u003c, so
/// the JSON cannot end its script element). Throws InputError when the marker is not there once.
std::string renderReport(const std::string& template_html, const nlohmann::json& data);
/// Writes the report of `run_dir` to `out` (empty: RUN_DIR/report.html); returns the path.
std::string writeReport(const std::string& run_dir, const std::string& out = "");

}  // namespace polygmap::apps

#ifdef POLYGMAP_HAVE_SIM
#include <vector>

#include "io/config.hpp"
#include "sim/closed_loop.hpp"
#include "sim/scene.hpp"

namespace polygmap::apps {

/// scene.json: the true scene for the report's 3D view — boxes {name, center, quat [w, x, y, z],
/// half, surface_id, material}, prisms {footprint [[x, y]], z_bottom, z_top, surface_id},
/// surfaces {id, name, height, polygon [[x, y]]}, route, and the foot rectangle {length, width,
/// ankle_to_toe} (sole origin under the ankle, x forward). World frame, m.
void writeSceneJson(const std::string& dir, const sim::Scene& scene, const Config& cfg);

/// footholds.json: the eroded foothold regions of the run's final map, generated (FootholdGenerator,
/// the config's foothold parameters) at every executed step's liftoff from the fused base pose
/// and the planned soles of that instant (odometry frame, like the map): {"note", "steps": [{step,
/// t, layers: [{z, z_min, z_max, outlines: [[[x, y], ...]]}], primary, secondary, reason}]}.
/// Outlines trace the centres of the border cells (the region reaches g_res/2 further).
void writeFootholdsJson(const std::string& dir, const sim::ClimbResult& r, const Config& cfg);

/// What the suite report needs of one case: who it is and what it gave.
struct SuiteCaseInfo {
  int index = 0, seed = 0;
  std::string gait, desc, scenario;  ///< scenario: the case's scenario.yaml (to rerun it)
  std::string state;                 ///< finished, missing or broken
  nlohmann::json run;                ///< finished: its run.json
  std::string problem;               ///< missing or broken: why (names the file)
};
/// suite.json: {n, seed, robot, succeeded, success_rate_pct, unfinished [indices], e_m_mm {p50,
/// p90, p99, max}, perception_hz {p50, min}, cases [{index, seed, gait, desc, scenario, state,
/// success, reason, failure_class, T_s, steps, perception_hz, e_m_mm}]}. A case that is not
/// finished has success false, its problem as reason and failure_class "no result" (missing) or
/// "broken result". Percentiles: nearest rank on the finished runs. Returns what it wrote.
nlohmann::json writeSuiteJson(const std::string& dir, int n, int seed, const std::string& robot,
                              const std::vector<SuiteCaseInfo>& cases);

/// The nearest-rank percentile the suite prints (0 for no values).
double suitePercentile(std::vector<double> v, double p);

}  // namespace polygmap::apps
#endif
