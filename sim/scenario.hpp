#pragma once
/// @file Scenario files (YAML, `scenarios/<name>.yaml`): a scene (a parametric staircase or a user
/// MJCF file), the robot's start pose, sensor settings as overrides of the system config, and a
/// random seed.
///
/// Format (every key optional except `scene`):
///
///     name: stairs_4                       # defaults to the file's stem
///     description: the paper's indoor stairs
///     scene:                               # a StairSpec (keys as in sim/stair_scene.hpp) ...
///       steps: 4
///       rise: 0.13
///       run: 0.28
///       tread_materials: [matte, dark]     # per step surface, route order
///     # ... or a user MJCF scene:  scene: {mjcf: my_scene.xml}  (relative to the scenario file)
///     start: {x: -0.8, y: 0.0, yaw_deg: 0.0}   # robot base on the floor, world frame
///     seed: 7                              # overrides sim.seed
///     config:                              # overrides, same keys/validation as config/default.yaml
///       sim: {depth_noise: {enabled: false}}
///
/// Unknown keys, wrong types and out-of-range values throw InputError("<file>: <key>: <reason>").

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "io/config.hpp"
#include "sim/scene.hpp"
#include "sim/stair_scene.hpp"

namespace polygmap::sim {

/// A loaded scenario.
struct Scenario {
  std::string name;         ///< e.g. "stairs_4"
  std::string description;
  std::string path;         ///< the scenario file it was loaded from
  StairSpec stairs;         ///< the staircase (when mjcf_path is empty)
  std::string mjcf_path;    ///< non-empty: a user MJCF scene (absolute or relative to the cwd)
  double start_x = 0.0;     ///< robot base start position in the world, m
  double start_y = 0.0;
  double start_yaw = 0.0;   ///< robot heading at the start, rad
  YAML::Node config;        ///< overrides of the system config (null = none)
  int seed = 1;             ///< random seed of every noise source (sim.seed)
};

/// Loads `name_or_path`: a path to a .yaml file, or a scenario name looked up as
/// `<scenario_dir>/<name>.yaml`. Validates every key, including the config overrides (applied to
/// the compiled-in defaults).
/// @throws InputError "<file>: <key>: <reason>" (one line); an unknown name lists the available.
Scenario loadScenario(const std::string& name_or_path, const std::string& scenario_dir);

/// The names of the scenarios in `scenario_dir` (the .yaml stems), sorted.
std::vector<std::string> listScenarios(const std::string& scenario_dir);

/// The scenario's scene: buildStairScene(stairs), or sceneFromMjcfFile(mjcf_path).
Scene buildScene(const Scenario& scenario);

/// `base` with the scenario's config overrides applied and sim.seed set to its seed.
/// @throws InputError naming the scenario file and key.
Config scenarioConfig(const Scenario& scenario, const Config& base);

/// The config a climb of `scenario` runs with: config/default.yaml, the scenario's overrides and
/// seed, then each of `files` in order. @throws InputError naming the file and key.
Config climbConfig(const Scenario& scenario, const std::vector<std::string>& files);

}  // namespace polygmap::sim
