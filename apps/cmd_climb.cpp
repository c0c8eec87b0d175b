// `polygmap climb`: the simulated closed-loop climb on the robot's own perception (issue 7).
// `polygmap suite`: randomised staircases, each run a child `polygmap climb` process.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/cli_checks.hpp"
#include "apps/commands.hpp"
#include "apps/report.hpp"
#include "io/plan_json.hpp"
#include "polygmap/core/error.hpp"
#include "sim/closed_loop.hpp"
#include "sim/scenario.hpp"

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

Config loadClimbConfig(const sim::Scenario& sc, const std::vector<std::string>& files) {
  Config cfg = sim::scenarioConfig(sc, loadConfig({defaultConfigPath()}));
  for (const auto& f : files) applyConfigFile(cfg, f);
  return cfg;
}

void writeOutputs(const std::string& dir, const sim::ClimbResult& r, const sim::Scenario& sc, const Config& cfg,
                  const std::string& gait) {
  fs::create_directories(dir);
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["scenario_path"] = sc.path;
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
  std::ofstream(dir + "/run.json") << j.dump(2) << "\n";

  std::ofstream st(dir + "/steps.csv");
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
  std::ofstream tr(dir + "/trajectories.csv");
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
  // Per processed depth frame: perception's stage wall times (ms) and its polygon count, then
  // the map update's wall time (ms).
  std::ofstream fr(dir + "/frames.csv");
  fr << "t,validity_ms,diffusion_ms,normals_ms,contours_ms,planes_ms,world_ms,total_ms,polygons,map_ms\n";
  for (const auto& f : r.frame_records) {
    const auto& tm = f.timings;
    char b[256];
    std::snprintf(b, sizeof b, "%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%.6f\n", f.stamp, tm.validity, tm.diffusion,
                  tm.normals, tm.contours, tm.planes, tm.world, tm.total, f.polygons, f.map_ms);
    fr << b;
  }
  writePolygonsJson(r.final_map, dir + "/map.json");
  if (r.robot == "physics") {
    // The physical run every 10 ms: the controller's ZMP reference and the measured centre of
    // pressure (from the soles' forces), the true and the reference CoM, the soles' normal
    // forces and the joints' torques.
    std::ofstream ph(dir + "/physics.csv");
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
  }
}

int climb(const ClimbCmd& o) {
  const sim::Scenario sc = sim::loadScenario(o.scenario, scenarioDir());
  Config cfg = loadClimbConfig(sc, o.config_files);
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
  std::printf("Table I  %-12s %-3s %-9s | T (s) %6.1f | steps %3d | perception FPS %5.1f | e_m (mm) %5.1f\n", sc.name.c_str(),
              gait.c_str(), o.robot.c_str(), r.sim_time, r.steps, r.perception_hz, r.e_m * 1e3);
  std::printf("%s: %s (simulated %.1f s in %.1f s wall, %.2fx real time; perception %.0f FPS wall)\n",
              r.success ? "SUCCESS" : "FAILURE", r.reason.c_str(), r.sim_time, r.wall_time,
              r.wall_time > 0 ? r.sim_time / r.wall_time : 0.0, r.perception_fps);
  if (!o.out.empty()) {
    writeOutputs(o.out, r, sc, cfg, gait);
    // For the run report (apps/report.hpp): the true scene and the eroded foothold regions.
    writeSceneJson(o.out, scene, cfg);
    writeFootholdsJson(o.out, r, cfg);
    if (report) std::printf("report: %s\n", writeReport(o.out).c_str());
  }
  return r.success ? 0 : 1;
}

// --- suite ------------------------------------------------------------------------------------

struct SuiteCmd {
  std::string robot = "physics";
  int n = 200;
  int seed = 1;
  int jobs = 0;
  std::string out;
  std::vector<std::string> config_files;
  bool report = false;  // also write OUT/report.html
};

struct SuiteCase {
  int index = 0;
  int seed = 0;
  std::string gait, yaml, desc;
};

std::string fmtNum(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", v);
  return b;
}

/// The class of a failed run (from its run.json): fall, refused plan, missed or short step, edge
/// contact, estimator divergence (a tread planned off its true height: the map and odometry
/// disagree with the world), or other.
std::string failureClass(const nlohmann::json& j) {
  const std::string why = j.value("reason", std::string());
  auto has = [&why](const char* s) { return why.find(s) != std::string::npos; };
  if (j.value("fall", false) || has("fall:")) return "fall";
  if (j.value("safe_stop", false) || has("no plan")) return "refused plan";
  if (has("collision") || has(" hit ")) return "edge contact";
  if (has("planned tread height")) return "estimator divergence";
  if (has("of the sole on surface") || has("no support under") || has("did not complete") || has("no ground under")) {
    return "missed or short step";
  }
  return "other";
}

SuiteCase makeCase(int base_seed, int i) {
  SuiteCase c;
  c.index = i;
  c.seed = base_seed * 100003 + i;
  std::mt19937_64 g(static_cast<uint64_t>(c.seed));
  auto U = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); };
  // Values rounded as they are written (the descending flight must match the ascending one).
  auto R = [](double v, double q) { return std::round(v / q) * q; };
  const double rise = R(U(0.08, 0.18), 1e-4), run = R(U(0.24, 0.36), 1e-4), width = R(U(0.8, 2.0), 1e-3);
  const double nosing = U(0.0, 1.0) < 0.5 ? 0.0 : R(U(0.0, 0.04), 1e-4);
  double spiral = U(0.0, 1.0) < 0.7 ? 0.0 : R(U(1.0, 15.0), 0.01);  // the scene allows 0 or [1, 90] deg
  // A spiral's treads are wedges about its axis: the run is their depth on the walking line
  // (the middle of the width, where the robot starts), so the axis lies run / angle from it.
  // (A fixed 0.25 m column made a 4 deg spiral of 1.6 m width 7 cm deep on the walking line.)
  // The scene allows an inner radius of 0.25-10 m: a gentler turn is raised to fit, a sharper
  // one keeps the 0.25 m column and a deeper tread.
  double inner_radius = 0.0;
  if (spiral > 0.0) {
    const double half = 0.5 * width;
    if (run / (spiral * M_PI / 180.0) - half > 10.0) spiral = std::ceil(run / (10.0 + half) * 180.0 / M_PI * 100.0) / 100.0;
    inner_radius = std::clamp(R(run / (spiral * M_PI / 180.0) - half, 1e-3), 0.25, 10.0);
  }
  const bool dark = U(0.0, 1.0) < 0.2;
  const bool updown = U(0.0, 1.0) < 0.3 && spiral == 0.0;
  const int steps = 3 + static_cast<int>(U(0.0, 4.0));
  const double noise = U(0.5, 1.5), drift = U(0.0, 2.0);
  c.gait = U(0.0, 1.0) < 0.5 ? "DS" : "SS";
  char b[2048];
  std::snprintf(b, sizeof b,
                "name: suite_%d\ndescription: suite case %d\nscene:\n  steps: %d\n  rise: %.4f\n  run: %.4f\n  width: %.3f\n"
                "  nosing: %.4f\n  spiral_angle_deg: %.2f\n%s%s%s"
                "start: {x: -0.8, y: 0.0, yaw_deg: 0.0}\nseed: %d\nconfig:\n  sim:\n    depth_noise:\n      sigma_a: %.5f\n"
                "      sigma_b: %.5f\n    lio:\n      drift_rate: [%.5f, %.5f, %.5f]\n",
                i, i, steps, rise, run, width, nosing, spiral,
                spiral > 0 ? ("  inner_radius: " + fmtNum(inner_radius) + "\n").c_str() : "",
                dark ? "  tread_material: dark\n" : "",
                updown ? (std::string("  landing_depth: 1.0\n  down_steps: ") + std::to_string(steps) + "\n  down_rise: " +
                          fmtNum(rise) + "\n  down_run: " + fmtNum(run) + "\n").c_str()
                       : "",
                c.seed % 1000000, 0.001 * noise, 0.0012 * noise, 0.002 * drift, 0.002 * drift, 0.001 * drift);
  c.yaml = b;
  snprintf(b, sizeof b, "rise %.3f run %.3f width %.2f nosing %.3f spiral %.1f%s%s steps %d noise x%.2f drift x%.2f %s", rise,
           run, width, nosing, spiral, dark ? " dark" : "", updown ? " up+down" : "", steps, noise, drift, c.gait.c_str());
  c.desc = b;
  return c;
}

int suite(const SuiteCmd& o) {
  if (o.n < 1) throw InputError("--n: must be >= 1");
  if (o.report) checkReportTemplate();
  const int jobs = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
  const std::string dir = o.out.empty() ? (fs::temp_directory_path() / ("polygmap_suite_" + std::to_string(::getpid()))).string() : o.out;
  fs::create_directories(dir);
  std::vector<SuiteCase> cases;
  for (int i = 0; i < o.n; ++i) cases.push_back(makeCase(o.seed, i));
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  std::map<pid_t, int> running;
  size_t next = 0, done = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto launch = [&](const SuiteCase& c) {
    const std::string cdir = dir + "/case_" + std::to_string(c.index);
    fs::create_directories(cdir);
    std::ofstream(cdir + "/scenario.yaml") << c.yaml;
    std::vector<std::string> args{exe, "climb", "--scenario", cdir + "/scenario.yaml", "--gait", c.gait, "--robot", o.robot,
                                  "--out", cdir, "--quiet", "--no-report"};
    for (const auto& f : o.config_files) args.insert(args.end(), {"--config", f});
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int fd = ::open((cdir + "/log.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(exe.c_str(), argv.data());
      ::_exit(127);
    }
    if (pid < 0) throw std::runtime_error("suite: fork failed");
    running[pid] = c.index;
  };
  while (done < cases.size()) {
    while (running.size() < static_cast<size_t>(jobs) && next < cases.size()) launch(cases[next++]);
    int status = 0;
    const pid_t pid = ::wait(&status);
    if (pid <= 0) break;
    running.erase(pid);
    ++done;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int w = 30, f = static_cast<int>(w * done / cases.size());
    std::fprintf(stderr, "\r[%s%s] %zu/%zu  %.0f s", std::string(f, '#').c_str(), std::string(w - f, '.').c_str(), done,
                 cases.size(), wall);
    std::fflush(stderr);
  }
  std::fprintf(stderr, "\n");
  int ok = 0;
  std::vector<double> em, fps;
  std::vector<std::string> failures;
  std::map<std::string, int> by_class;
  for (const auto& c : cases) {
    const std::string cdir = dir + "/case_" + std::to_string(c.index);
    std::ifstream in(cdir + "/run.json");
    if (!in) {
      std::ifstream log(cdir + "/log.txt");
      std::string line, last;
      while (std::getline(log, line)) if (!line.empty()) last = line;
      failures.push_back("case " + std::to_string(c.index) + " seed " + std::to_string(c.seed) + " [" + c.desc + "] crashed or refused: " + last);
      ++by_class["crashed or refused"];
      continue;
    }
    const nlohmann::json j = nlohmann::json::parse(in);
    em.push_back(j["metrics"]["e_m_mm"].get<double>());
    fps.push_back(j["metrics"]["perception_hz_sim"].get<double>());
    if (j["success"].get<bool>()) {
      ++ok;
    } else {
      const std::string cls = failureClass(j);
      ++by_class[cls];
      failures.push_back("case " + std::to_string(c.index) + " seed " + std::to_string(c.seed) + " [" + c.desc + "] " + cls +
                         ": " + j["reason"].get<std::string>() + "  (rerun: polygmap climb --scenario " + cdir +
                         "/scenario.yaml --gait " + c.gait + " --robot " + o.robot + ")");
    }
  }
  const auto pct = &suitePercentile;  // the rule suite.json uses too
  std::printf("suite: %d/%d succeeded (%.1f%%), %s robot, seed %d, %d jobs, results in %s\n", ok, o.n, 100.0 * ok / o.n,
              o.robot.c_str(), o.seed, jobs, dir.c_str());
  if (!by_class.empty()) {
    std::printf("failures by class:");
    for (const auto& [cls, count] : by_class) std::printf("  %s %d", cls.c_str(), count);
    std::printf("\n");
  }
  std::printf("e_m (mm): p50 %.1f  p90 %.1f  p99 %.1f  max %.1f;  perception (frames per sim s): p50 %.1f  min %.1f\n",
              pct(em, 0.5), pct(em, 0.9), pct(em, 0.99), pct(em, 1.0), pct(fps, 0.5), pct(fps, 0.0));
  for (const auto& f : failures) std::printf("FAIL %s\n", f.c_str());
  // suite.json (and the suite report) from the cases' run.json files.
  std::vector<SuiteCaseInfo> infos;
  for (const auto& c : cases) {
    const std::string cdir = dir + "/case_" + std::to_string(c.index);
    infos.push_back({c.index, c.seed, c.gait, c.desc, cdir, cdir + "/scenario.yaml"});
  }
  writeSuiteJson(dir, o.n, o.seed, jobs, infos);
  if (o.report) std::printf("report: %s\n", writeReport(dir).c_str());
  return ok == o.n ? 0 : 1;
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
  {
    auto* o = new SuiteCmd();
    auto* cmd = app.add_subcommand("suite", "Randomised staircases in parallel: success rate, e_m percentiles, failures");
    cmd->add_option("--robot", o->robot, "physics (default) or kinematic, as climb --robot")->check(CLI::IsMember({"kinematic", "physics"}));
    cmd->add_option("--n", o->n, "number of runs, in [1, 100000] (default 200)")->check(integerIn(1, 100000));
    // Case i's seed is seed * 100003 + i: 20000 keeps it inside an int.
    cmd->add_option("--seed", o->seed, "suite seed, in [0, 20000] (each case's seed derives from it)")->check(integerIn(0, 20000));
    cmd->add_option("--jobs", o->jobs, "parallel runs, in [0, 256] (default and 0: all cores)")->check(integerIn(0, 256));
    cmd->add_option("--out", o->out, "folder for the cases (default: a temporary folder)");
    cmd->add_option("--config", o->config_files, "YAML file(s) passed to every run");
    cmd->add_flag("--report", o->report, "also write OUT/report.html (success rate, e_m percentiles, failures with seeds)");
    cmd->callback([o] {
      const int rc = suite(*o);
      if (rc != 0) std::exit(rc);
    });
  }
}

}  // namespace polygmap::apps
