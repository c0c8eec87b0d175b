// `polygmap plan`: footsteps and swing trajectories on a saved polygon map (offline).
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <vector>

#include "apps/cli_checks.hpp"
#include "apps/commands.hpp"
#include "io/input_file.hpp"
#include "io/plan_json.hpp"
#include "polygmap/core/error.hpp"
#include "polygmap/planning/footstep_planner.hpp"
#include "polygmap/planning/torso_path.hpp"
#ifdef POLYGMAP_HAVE_ROS
#include "ros/offline.hpp"
#endif

namespace polygmap::apps {

namespace {

struct PlanOptions {
  ConfigOptions config;
  std::string map, from, feet, gait, out, format = "json", kuavo_msg = "current";
  bool kuavo_waypoints = false;
  int steps = -1;
};

// `n` finite numbers from `text` for option `name` (`form` names them).
std::vector<double> parseNumbers(const std::string& text, size_t n, const char* name, const char* form) {
  std::istringstream in(text);
  std::vector<double> v(n);
  for (double& x : v) {
    if (!(in >> x)) throw InputError(std::string(name) + ": expected \"" + form + "\", got '" + text + "'");
  }
  std::string rest;
  if (in >> rest) throw InputError(std::string(name) + ": expected " + std::to_string(n) + " numbers \"" + form + "\", got '" + text + "'");
  for (size_t i = 0; i < n; ++i) {
    // Every 4th number is a yaw (rad), the others coordinates in the map (m).
    const bool yaw = i % 4 == 3;
    const double limit = yaw ? 4 * M_PI : kMaxMapCoordinate;
    if (!(std::abs(v[i]) <= limit)) {
      throw InputError(std::string(name) + ": " + fmtNumber(v[i]) + " in '" + text + "' is outside [-" + fmtNumber(limit) + ", " +
                       fmtNumber(limit) + "]" + (yaw ? " rad" : " m"));
    }
  }
  return v;
}

planning::TorsoPose parseFrom(const std::string& text) {
  const std::vector<double> v = parseNumbers(text, 4, "--from", "x y z yaw");
  planning::TorsoPose t;
  t.position = {v[0], v[1], v[2]};
  t.yaw = v[3];
  return t;
}

void printTable(const planning::Plan& plan) {
  std::printf("%4s %-5s %8s %8s %7s %6s %7s %6s %9s %7s %7s\n", "step", "side", "x", "y", "z", "tread", "height", "lift",
              "clearance", "t_lift", "t_down");
  for (const auto& s : plan.steps) {
    char clr[16];
    if (s.swing.nearest_surface >= 0) std::snprintf(clr, sizeof clr, "%.3f", s.swing.min_clearance);
    else std::snprintf(clr, sizeof clr, "-");
    std::printf("%4d %-5s %8.3f %8.3f %7.3f %6d %7.3f %6.3f %9s %7.2f %7.2f\n", s.index + 1, toString(s.footstep.side),
                s.footstep.position.x(), s.footstep.position.y(), s.footstep.position.z(), s.footstep.tread_id, s.step_height,
                s.swing.lift, clr, s.footstep.t_liftoff, s.footstep.t_touchdown);
  }
}

}  // namespace

void addPlanCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("plan", "Plan footsteps and swing trajectories on a saved polygon map");
  auto* o = new PlanOptions();  // lives as long as the app (the process)
  o->config.addTo(*cmd);
  cmd->add_option("--map", o->map, "map JSON: {\"polygons\": [{\"id\", \"vertices\": [[x, y, z], ...]}]} (polygmap map's map.json)")->required();
  cmd->add_option("--from", o->from, "start torso pose \"x y z yaw\" in the map frame (m, m, m, rad)")->required();
  cmd->add_option("--feet", o->feet,
                  "start soles \"lx ly lz lyaw rx ry rz ryaw\" (m, rad; default: side by side under the torso)");
  cmd->add_option("--gait", o->gait, "DS (double step) or SS (single step); default: planning.gait")->check(CLI::IsMember({"DS", "SS"}));
  cmd->add_option("--steps", o->steps, "footsteps at most; default: planning.max_steps")->check(CLI::Range(1, 1000));
  cmd->add_option("--out", o->out, "plan JSON: {\"kuavo\": foot-pose targets, \"steps\": per-step list}; with --format kuavo-bag a rosbag")->required();
  cmd->add_option("--format", o->format,
                  "json (default) or kuavo-bag: the plan as KUAVO's footstep message on its controller's topic, for rosbag play")
      ->check(CLI::IsMember({"json", "kuavo-bag"}));
  cmd->add_option("--kuavo-msg", o->kuavo_msg, "kuavo-bag message version: current (default), previous (no swingHeightTrajectory) or 6d")
      ->check(CLI::IsMember({"current", "previous", "6d"}));
  cmd->add_flag("--kuavo-waypoints", o->kuavo_waypoints, "kuavo-bag: the swing waypoints at every dt (additionalFootPoseTrajectory)");
  cmd->callback([o] {
    Config cfg = o->config.load();
    if (!o->gait.empty()) cfg.planning.gait = o->gait;
    const planning::TorsoPose start = parseFrom(o->from);
    io::refuseOutputOverInput("--out", o->out, {o->map});
    for (const auto& c : o->config.files) io::refuseOutputOverInput("--out", o->out, {c});
    const std::vector<Polygon3> polygons = readPolygonsJson(o->map);
    std::optional<planning::StartFeet> feet;
    if (!o->feet.empty()) {
      const std::vector<double> v = parseNumbers(o->feet, 8, "--feet", "lx ly lz lyaw rx ry rz ryaw");
      feet = planning::StartFeet{{v[0], v[1], v[2]}, {v[4], v[5], v[6]}, v[3], v[7]};
    }
    const planning::FootstepPlanner planner(cfg.planning, cfg.robot);
    // As the pipeline plans: a turning staircase's torso path follows the map's treads.
    const std::vector<planning::TorsoPose> path = planning::stairTorsoPath(polygons, start, cfg.planning);
    const planning::Plan plan = planner.plan(polygons, start, path, o->steps, nullptr, feet ? &*feet : nullptr);
    std::printf("polygmap plan: %s gait, %zu polygons, from (%.3f, %.3f, %.3f, yaw %.3f)\n", cfg.planning.gait.c_str(),
                polygons.size(), start.position.x(), start.position.y(), start.position.z(), start.yaw);
    std::string wrote = o->out;
    if (o->format == "kuavo-bag") {
#ifdef POLYGMAP_HAVE_ROS
      wrote += " (" + o->kuavo_msg + " message on " + ros1::writeKuavoPlanBag(plan, o->out, o->kuavo_msg, o->kuavo_waypoints) + ")";
#else
      throw InputError("--format kuavo-bag: this polygmap was built without ROS 1 (POLYGMAP_ROS)");
#endif
    } else {
      writePlanJson(plan, o->out);
      if (!plan.ok) throw InputError(plan.message() + " (written to " + o->out + ")");
    }
    printTable(plan);
    std::printf("%zu steps, %.2f s; wrote %s\n", plan.steps.size(), plan.duration, wrote.c_str());
  });
}

}  // namespace polygmap::apps
