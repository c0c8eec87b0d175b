// Files the run report needs beyond the climb's own outputs (issue 9): the true scene, the eroded
// foothold regions and the suite summary. See apps/report.hpp.
#ifdef POLYGMAP_HAVE_SIM
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "apps/report.hpp"
#include "apps/suite.hpp"
#include "io/atomic_file.hpp"
#include "polygmap/core/error.hpp"
#include "polygmap/foothold/foothold_generator.hpp"

namespace fs = std::filesystem;

namespace polygmap::apps {
namespace {

// Rounded to 0.1 mm: the page needs no more, and the files stay small.
double r4(double v) { return std::round(v * 1e4) / 1e4; }
nlohmann::json xyz(const Eigen::Vector3d& p) { return {r4(p.x()), r4(p.y()), r4(p.z())}; }

void writeJsonFile(const std::string& path, const nlohmann::json& j) { writeFileAtomic(path, j.dump() + "\n"); }

}  // namespace

void writeSceneJson(const std::string& dir, const sim::Scene& scene, const Config& cfg) {
  nlohmann::json j;
  j["name"] = scene.name;
  j["boxes"] = nlohmann::json::array();
  for (const auto& b : scene.boxes) {
    const auto& q = b.pose.rotation;
    j["boxes"].push_back({{"name", b.name}, {"center", xyz(b.pose.translation)}, {"quat", {q.w(), q.x(), q.y(), q.z()}},
                          {"half", xyz(b.half_size)}, {"surface_id", b.surface_id}, {"material", toString(b.material)}});
  }
  j["prisms"] = nlohmann::json::array();
  for (const auto& p : scene.prisms) {
    nlohmann::json fp = nlohmann::json::array();
    for (const auto& v : p.footprint) fp.push_back({r4(v.x()), r4(v.y())});
    j["prisms"].push_back({{"name", p.name}, {"footprint", fp}, {"z_bottom", r4(p.z_bottom)}, {"z_top", r4(p.z_top)},
                           {"surface_id", p.surface_id}, {"material", toString(p.material)}});
  }
  j["surfaces"] = nlohmann::json::array();
  for (const auto& s : scene.surfaces) {
    nlohmann::json poly = nlohmann::json::array();
    for (const auto& v : s.polygon.vertices) poly.push_back({r4(v.x()), r4(v.y())});
    j["surfaces"].push_back({{"id", s.id}, {"name", s.name}, {"height", r4(s.height)}, {"polygon", poly},
                             {"material", toString(s.material)}});
  }
  j["route"] = scene.route;
  const auto& f = cfg.robot.foot;
  j["foot"] = {{"length", f.length}, {"width", f.width}, {"ankle_to_toe", f.ankle_to_toe}};
  writeJsonFile(dir + "/scene.json", j);
}

void writeFootholdsJson(const std::string& dir, const sim::ClimbResult& r, const Config& cfg) {
  nlohmann::json j;
  j["note"] = "eroded foothold regions of the final map at each step's liftoff (odometry frame)";
  j["steps"] = nlohmann::json::array();
  if (r.trajectory.empty() || r.final_map.empty()) {
    writeJsonFile(dir + "/footholds.json", j);
    return;
  }
  const foothold::FootholdGenerator gen(cfg.foothold, cfg.robot.foot);
  for (const auto& s : r.step_records) {
    // The trajectory row at (or just before) the liftoff.
    auto it = std::upper_bound(r.trajectory.begin(), r.trajectory.end(), s.t_liftoff,
                               [](double t, const sim::TrajectoryRow& row) { return t < row.t; });
    if (it != r.trajectory.begin()) --it;
    const sim::TrajectoryRow& row = *it;
    const foothold::FootholdResult fr = gen.generate(r.final_map, row.odom_fused, row.planned_sole[0], row.planned_sole[1]);
    nlohmann::json layers = nlohmann::json::array();
    for (const auto& L : fr.layers) {
      if (L.eroded.empty() || L.eroded_cells == 0) continue;
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(L.eroded.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      nlohmann::json outlines = nlohmann::json::array();
      for (const auto& c : contours) {
        std::vector<cv::Point> simple;
        cv::approxPolyDP(c, simple, 1.0, true);
        if (simple.size() < 3) continue;
        nlohmann::json o = nlohmann::json::array();
        for (const auto& p : simple) {
          const Eigen::Vector2d b = fr.cellCentre(p.y, p.x);
          const Eigen::Vector3d w = fr.T_world_base_yaw * Eigen::Vector3d(b.x(), b.y(), 0.0);
          o.push_back({r4(w.x()), r4(w.y())});
        }
        outlines.push_back(o);
      }
      layers.push_back({{"z", r4(0.5 * (L.z_min + L.z_max))}, {"z_min", r4(L.z_min)}, {"z_max", r4(L.z_max)}, {"outlines", outlines}});
    }
    nlohmann::json e = {{"step", s.index}, {"t", s.t_liftoff}, {"layers", layers}, {"reason", fr.reason}};
    e["primary"] = fr.primary ? xyz(fr.primary->position) : nlohmann::json();
    e["secondary"] = fr.secondary ? xyz(fr.secondary->position) : nlohmann::json();
    j["steps"].push_back(e);
  }
  writeJsonFile(dir + "/footholds.json", j);
}

double suitePercentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::min<double>(v.size() - 1, std::floor(p * (v.size() - 1) + 0.5)))];
}

nlohmann::json writeSuiteJson(const std::string& dir, int n, int seed, const std::string& robot,
                              const std::vector<SuiteCaseInfo>& cases) {
  nlohmann::json j;
  j["n"] = n;
  j["seed"] = seed;
  j["robot"] = robot;
  j["cases"] = nlohmann::json::array();
  j["unfinished"] = nlohmann::json::array();
  std::vector<double> em, hz;
  int ok = 0;
  for (const auto& c : cases) {
    nlohmann::json e = {{"index", c.index}, {"seed", c.seed},         {"gait", c.gait},
                        {"desc", c.desc},   {"scenario", c.scenario}, {"state", c.state}};
    if (c.state == "finished") {
      const nlohmann::json& run = c.run;
      e["success"] = run.value("success", false);
      e["reason"] = run.value("reason", std::string());
      if (!e["success"].get<bool>()) e["failure_class"] = failureClass(run);
      e["T_s"] = run["metrics"].value("sim_time_s", 0.0);
      e["steps"] = run["metrics"].value("steps", 0);
      e["perception_hz"] = run["metrics"].value("perception_hz_sim", 0.0);
      e["e_m_mm"] = run["metrics"].value("e_m_mm", 0.0);
      em.push_back(e["e_m_mm"].get<double>());
      hz.push_back(e["perception_hz"].get<double>());
      if (e["success"].get<bool>()) ++ok;
    } else {
      e["success"] = false;
      e["reason"] = c.problem;
      e["failure_class"] = c.state == "missing" ? "no result" : "broken result";
      j["unfinished"].push_back(c.index);
    }
    j["cases"].push_back(e);
  }
  j["succeeded"] = ok;
  j["success_rate_pct"] = n > 0 ? 100.0 * ok / n : 0.0;
  j["e_m_mm"] = {{"p50", suitePercentile(em, 0.5)}, {"p90", suitePercentile(em, 0.9)}, {"p99", suitePercentile(em, 0.99)},
                 {"max", suitePercentile(em, 1.0)}};
  j["perception_hz"] = {{"p50", suitePercentile(hz, 0.5)}, {"min", suitePercentile(hz, 0.0)}};
  writeJsonFile(dir + "/suite.json", j);
  return j;
}

}  // namespace polygmap::apps
#endif  // POLYGMAP_HAVE_SIM
