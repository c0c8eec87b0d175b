// `polygmap climb`: the simulated closed-loop climb on the robot's own perception (issue 7).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/cli_checks.hpp"
#include "apps/commands.hpp"
#include "apps/report.hpp"
#include "io/atomic_file.hpp"
#include "io/plan_json.hpp"
#include "polygmap/core/error.hpp"
#include "sim/closed_loop.hpp"
#include "sim/frame_timing.hpp"
#include "sim/scenario.hpp"
#include "sim/trajectory_metrics.hpp"

namespace fs = std::filesystem;

namespace polygmap::apps {
namespace {

struct ClimbCmd {
  std::string scenario = "stairs_10";
  std::string gait;  // empty: the config's planning.gait
  std::string robot = "physics";
  bool map_from_truth = false;
  std::string out;
  std::vector<std::string> config_files;
  bool quiet = false;
  bool report = false;     // --report: OUT/report.html, and fail when it cannot be written
  bool no_report = false;  // --no-report: no page (else one is written when the template exists)
};

/// run.json: the run's result (what `polygmap suite --collect` reads) and its settings.
void writeRunJson(const std::string& dir, const sim::ClimbResult& r, const sim::Scenario& sc, const std::string& scenario_arg,
                  const Config& cfg, const std::string& gait,
                  const std::optional<sim::TrajectoryMetrics>& odometry) {
  nlohmann::json j;
  j["polygmap_version"] = polygmapVersion();
  j["scenario"] = sc.name;
  // As given: a path stays as written (relative stays relative); a name is the tree's
  // scenarios/<name>.yaml, not where the tree is on this machine.
  j["scenario_path"] = scenario_arg == sc.path ? sc.path : "scenarios/" + sc.name + ".yaml";
  j["gait"] = gait;
  j["robot"] = r.robot;
  j["map_from_truth"] = r.map_from_truth;
  j["success"] = r.success;
  j["fall"] = r.fall;
  j["safe_stop"] = r.safe_stop;
  j["reason"] = r.reason;
  j["table1"] = {{"T_s", r.sim_time}, {"steps", r.steps}, {"perception_fps", r.perception_hz}, {"e_m_mm", r.e_m * 1e3}};
  j["metrics"] = {{"sim_time_s", r.sim_time},
                  {"wall_time_s", r.wall_time},
                  {"realtime_factor", r.wall_time > 0 ? r.sim_time / r.wall_time : 0.0},
                  {"steps", r.steps},
                  {"plans", r.plans},
                  {"frames", r.frames},
                  {"frames_processed", r.frames_processed},
                  {"perception_hz_sim", r.perception_hz},
                  {"perception_fps_wall", r.perception_fps},
                  {"e_m_mm", r.e_m * 1e3},
                  {"max_height_error_mm", r.max_height_error * 1e3},
                  {"min_support", r.min_support},
                  {"max_penetration_mm", r.max_penetration * 1e3},
                  {"goal_surface", r.goal_surface},
                  {"refused_out_of_order", r.pipeline_stats.refused_out_of_order},
                  {"frames_no_pose", r.pipeline_stats.frames_no_pose},
                  {"frame_records_missed", r.frame_records_missed},
                  {"edge_contact_steps", r.edge_contact_steps}};
  j["timing_ms"] = sim::frameTimingSummary(r.frame_records);  // per stage p50 / p90 / max
  // The state estimator on the run's sensor streams against the true base (mm).
  if (const auto& m = odometry) {
    auto odo = [](const estimation::OdometryMetrics& e) {
      return nlohmann::json{{"samples", e.samples},        {"rmse_mm", e.rmse * 1e3},
                            {"jitter_2hz_mm", e.jitter * 1e3}, {"final_drift_mm", e.final_drift * 1e3},
                            {"max_error_mm", e.max_error * 1e3}, {"max_z_error_mm", e.max_z_error * 1e3}};
    };
    j["estimation"] = {{"rate_hz", m->rate_hz}, {"odom_base", odo(m->base)}, {"odom_lidar", odo(m->lidar)}, {"odom_fused", odo(m->fused)}};
  }
  if (r.robot == "physics") {
    const sim::PhysicsStats& p = r.physics;
    j["physics"] = {{"max_torque_ratio", p.max_torque_ratio},
                    {"max_demand_ratio", p.max_demand_ratio},
                    {"max_torque_joint", p.max_torque_joint},
                    {"max_sole_penetration_mm", p.max_penetration * 1e3},
                    {"edge_contact_ticks", p.edge_contact_ticks},
                    {"touchdowns", p.touchdowns},
                    {"early_touchdowns", p.early_touchdowns},
                    {"late_touchdowns", p.late_touchdowns},
                    {"max_touchdown_delay_ms", p.max_touchdown_delay * 1e3},
                    {"physics_steps", p.sim_steps},
                    {"timestep_s", cfg.physics.timestep}};
  }
  j["settings"] = {{"seed", cfg.sim.seed},
                   {"camera", {{"width", cfg.sim.camera.intrinsics.width}, {"height", cfg.sim.camera.intrinsics.height}, {"rate_hz", cfg.sim.camera.rate_hz}}},
                   {"landing_sigma", cfg.loop.landing_sigma},
                   {"landing_bias", {cfg.loop.landing_bias_x, cfg.loop.landing_bias_y}}};
  j["config"] = dumpConfig(cfg);
  writeFileAtomic(dir + "/run.json", j.dump(2) + "\n");
}

/// The run's data files: steps.csv, trajectories.csv, frames.csv, map.json and (physics)
/// physics.csv, each written atomically.
void writeRunData(const std::string& dir, const sim::ClimbResult& r) {
  std::ostringstream st;
  st << "index,plan,side,t_liftoff,t_touchdown,planned_x,planned_y,planned_z,planned_yaw,executed_x,executed_y,executed_z,"
        "executed_yaw,error_mm,support,surface_id,planned_height,true_height,max_penetration_mm,apex_z,edge_contacts,edge_x,edge_y,"
        "edge_z,edge_contact,failure\n";
  for (const auto& s : r.step_records) {
    char b[1024];
    char edge[96] = ",,";
    if (s.edge_point) std::snprintf(edge, sizeof edge, "%.4f,%.4f,%.4f", s.edge_point->x(), s.edge_point->y(), s.edge_point->z());
    std::snprintf(b, sizeof b, "%d,%d,%s,%.4f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.3f,%.3f,%d,%.5f,%.5f,%.3f,%.4f,%d,%s,\"%s\",\"%s\"\n",
                  s.index, s.plan, toString(s.side), s.t_liftoff, s.t_touchdown, s.planned.x(), s.planned.y(), s.planned.z(),
                  s.planned_yaw, s.executed.x(), s.executed.y(), s.executed.z(), s.executed_yaw, s.error * 1e3, s.support,
                  s.surface_id, s.planned_height, s.true_height, s.max_penetration * 1e3, s.apex, s.edge_contacts, edge,
                  s.edge_contact.c_str(), s.failure.c_str());
    st << b;
  }
  writeFileAtomic(dir + "/steps.csv", st.str());
  std::ostringstream tr;
  tr << "t";
  for (const char* n : {"true_base", "planned_base", "true_left", "true_right", "planned_left", "planned_right", "odom_base",
                        "odom_lidar", "odom_fused"}) {
    tr << "," << n << "_x," << n << "_y," << n << "_z," << n << "_yaw";
  }
  tr << ",has_lidar\n";  // 0: no LIO sample yet (the odom_lidar columns are then meaningless)
  for (const auto& row : r.trajectory) {
    tr << row.t;
    for (const Pose* p : {&row.true_base, &row.planned_base, &row.true_sole[0], &row.true_sole[1], &row.planned_sole[0],
                          &row.planned_sole[1], &row.odom_base, &row.odom_lidar, &row.odom_fused}) {
      char b[128];
      std::snprintf(b, sizeof b, ",%.5f,%.5f,%.5f,%.5f", p->translation.x(), p->translation.y(), p->translation.z(), p->yaw());
      tr << b;
    }
    tr << "," << (row.has_lidar ? 1 : 0) << "\n";
  }
  writeFileAtomic(dir + "/trajectories.csv", tr.str());
  // Per processed depth frame: every stage's wall time in the cycle (sim/frame_timing.hpp).
  sim::writeFramesCsv(r.frame_records, dir + "/frames.csv");
  writePolygonsJson(r.final_map, dir + "/map.json");
  if (r.robot == "physics") {
    // The physical run every 10 ms: the controller's ZMP reference and the measured centre of
    // pressure (from the soles' forces), the true and the reference CoM, the soles' normal
    // forces and the joints' torques.
    std::ostringstream ph;
    ph << "t,zmp_ref_x,zmp_ref_y,cop_x,cop_y,com_x,com_y,com_z,com_ref_x,com_ref_y,force_left,force_right";
    for (const char* n : kLegJointNames) ph << ",tau_" << n;
    ph << "\n";
    for (const auto& p : r.physics_samples) {
      char b[256];
      std::snprintf(b, sizeof b, "%.3f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.2f,%.2f", p.t, p.zmp_reference.x(),
                    p.zmp_reference.y(), p.zmp_measured.x(), p.zmp_measured.y(), p.com.x(), p.com.y(), p.com.z(),
                    p.com_reference.x(), p.com_reference.y(), p.foot_force[0], p.foot_force[1]);
      ph << b;
      for (int i = 0; i < kNumLegJoints; ++i) {
        std::snprintf(b, sizeof b, ",%.2f", p.torque[i]);
        ph << b;
      }
      ph << "\n";
    }
    writeFileAtomic(dir + "/physics.csv", ph.str());
  }
}

int climb(const ClimbCmd& o) {
  const sim::Scenario sc = sim::loadScenario(o.scenario, scenarioDir());
  Config cfg = sim::climbConfig(sc, o.config_files);
  const std::string gait = o.gait.empty() ? cfg.planning.gait : o.gait;
  if (gait != "DS" && gait != "SS") throw InputError("--gait: must be DS or SS, not '" + gait + "'");
  if (o.report && o.no_report) throw InputError("--report and --no-report: give one");
  if (o.report && o.out.empty()) throw InputError("--report: needs --out DIR (the report is DIR/report.html)");
  if (o.report) checkReportTemplate();  // refuse before the climb, not after it
  // Without --report the page comes when it can: an output folder and a bundled template.
  bool report = o.report;
  if (!o.report && !o.no_report && !o.out.empty()) {
    try {
      checkReportTemplate();
      report = true;
    } catch (const InputError&) {
      if (!o.quiet) std::fprintf(stderr, "polygmap climb: no report page (its template was not built: node/npm missing)\n");
    }
  }
  cfg.planning.gait = gait;
  if (!o.out.empty()) {
    // The folder never shows an older result beside this run: a climb killed before it completes
    // leaves no run.json, so a suite counts the case as missing, not as its earlier result.
    std::error_code ec;
    fs::remove(fs::path(o.out) / "run.json", ec);
    if (ec) throw InputError(o.out + "/run.json: cannot remove the earlier result (" + ec.message() + ")");
  }
  const sim::Scene scene = sim::buildScene(sc);
  sim::ClimbOptions opt;
  opt.gait = gait;
  opt.robot = o.robot;
  opt.map_from_truth = o.map_from_truth;
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  if (!o.quiet) {
    std::fprintf(stderr, "polygmap climb: scenario %s (%s), gait %s, %s robot%s, camera %dx%d at %.0f Hz\n", sc.name.c_str(),
                 sc.description.c_str(), gait.c_str(), o.robot.c_str(), o.map_from_truth ? " on the true treads" : "",
                 cfg.sim.camera.intrinsics.width, cfg.sim.camera.intrinsics.height, cfg.sim.camera.rate_hz);
    opt.progress = [tty](const sim::ClimbProgress& p) {
      std::fprintf(stderr, "%sstep %d/%d  t %.1f s  perception %.1f Hz  wall %.1f s%s", tty ? "\r" : "", p.step,
                   p.steps_planned, p.t, p.perception_hz, p.wall, tty ? "   " : "\n");
      std::fflush(stderr);
    };
  }
  const sim::ClimbResult r = sim::runClimb(scene, Pose::fromXYZYaw(sc.start_x, sc.start_y, 0.0, sc.start_yaw), cfg, opt);
  if (!o.quiet && tty) std::fprintf(stderr, "\n");
  const std::optional<sim::TrajectoryMetrics> odometry = sim::trajectoryMetrics(r.trajectory);
  if (const auto& m = odometry) {
    std::printf("odometry vs the true base (mm): fused RMSE %.1f jitter %.2f max |z| %.1f; legs RMSE %.1f; LIO RMSE %.1f\n",
                m->fused.rmse * 1e3, m->fused.jitter * 1e3, m->fused.max_z_error * 1e3, m->base.rmse * 1e3, m->lidar.rmse * 1e3);
  }
  std::printf("Table I  %-12s %-3s %-9s | T (s) %6.1f | steps %3d | perception FPS %5.1f | e_m (mm) %5.1f\n", sc.name.c_str(),
              gait.c_str(), o.robot.c_str(), r.sim_time, r.steps, r.perception_hz, r.e_m * 1e3);
  std::printf("%s: %s (simulated %.1f s in %.1f s wall, %.2fx real time; perception %.0f FPS wall)\n",
              r.success ? "SUCCESS" : "FAILURE", r.reason.c_str(), r.sim_time, r.wall_time,
              r.wall_time > 0 ? r.sim_time / r.wall_time : 0.0, r.perception_fps);
  if (!o.out.empty()) {
    fs::create_directories(o.out);
    writeRunData(o.out, r);
    // For the run report (apps/report.hpp): the true scene and the eroded foothold regions.
    writeSceneJson(o.out, scene, cfg);
    writeFootholdsJson(o.out, r, cfg);
    writeRunJson(o.out, r, sc, o.scenario, cfg, gait, odometry);  // last: the result is there when everything is
    if (report) std::printf("report: %s\n", writeReport(o.out).c_str());
  }
  return r.success ? 0 : 1;
}

}  // namespace

void addClimbCommands(CLI::App& app) {
  {
    auto* o = new ClimbCmd();
    auto* cmd = app.add_subcommand("climb", "Simulated closed-loop stair climb on the robot's own perception (Table I)");
    cmd->add_option("--scenario", o->scenario, "scenario name (scenarios/<name>.yaml) or path to a .yaml (default stairs_10)");
    cmd->add_option("--gait", o->gait, "DS (double step) or SS (single step); default: planning.gait");
    cmd->add_option("--robot", o->robot, "physics (MuJoCo dynamics, walking controller; default) or kinematic (moved along the plan, fast)")
        ->check(CLI::IsMember({"kinematic", "physics"}));
    cmd->add_flag("--map-from-truth", o->map_from_truth,
                  "plan on the scene's true treads from the true pose (judges the robot apart from perception)");
    cmd->add_option("--out", o->out, "folder for run.json, steps.csv, trajectories.csv, map.json");
    cmd->add_option("--config", o->config_files, "YAML file(s) overriding config/default.yaml and the scenario, in order");
    cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
    cmd->add_flag("--report", o->report, "write OUT/report.html (the default when the page template was built); fail if it cannot");
    cmd->add_flag("--no-report", o->no_report, "do not write OUT/report.html");
    cmd->callback([o] {
      const int rc = climb(*o);
      if (rc != 0) std::exit(rc);
    });
  }
}

}  // namespace polygmap::apps
