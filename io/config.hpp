#pragma once
/// @file The whole system's configuration: one struct per stage, loaded from YAML.
///
/// `config/default.yaml` holds every parameter with its documentation and the paper's value.
/// `loadConfig(files)` starts from the compiled-in defaults, applies each file in turn (a later
/// file overrides only the keys it names), validates every value and cross-parameter rule, and
/// throws `InputError("<file>: <key>: <reason>")` on the first problem.

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "polygmap/core/humanoid.hpp"
#include "polygmap/core/param_registry.hpp"
#include "polygmap/perception/perception_params.hpp"
#include "polygmap/foothold/foothold_params.hpp"
#include "polygmap/mapping/map_params.hpp"
#include "polygmap/estimation/estimation_params.hpp"
#include "polygmap/planning/planning_params.hpp"
#include "sim/loop_params.hpp"
#include "sim/physics/physics_params.hpp"
#include "sim/sim_params.hpp"

namespace polygmap {

/// Every parameter of the system, grouped by stage (the YAML's top-level sections).
struct Config {
  HumanoidDimensions robot;  ///< "robot": the humanoid's dimensions
  sim::SimParams sim;        ///< "sim": the simulated world's sensors and scripted walk
  perception::PerceptionParams perception;  ///< "perception": depth frame -> world stair polygons
  estimation::EstimationParams estimation;  ///< "estimation": leg Kalman filter, orientation, LIO fusion

  mapping::MapParams mapping;           ///< "mapping": the polygon map across frames
  foothold::FootholdParams foothold;    ///< "foothold": foothold generation from the map
  planning::PlanningParams planning;    ///< "planning": footsteps and swing trajectories
  sim::LoopParams loop;                 ///< "loop": the simulated closed-loop climb (executor errors, step judge)
  sim::PhysicsParams physics;           ///< "physics": the physical robot (MuJoCo settings, walking controller)

  Config() = default;
  Config(const Config&) = default;
  Config& operator=(const Config&) = default;
};

/// Binds every field of `cfg` to its dotted key.
void registerConfig(ParamRegistry& reg, Config& cfg);

/// Applies the keys of one parsed YAML document to `cfg`; `source` names it in errors.
void applyConfigYaml(Config& cfg, const YAML::Node& root, const std::string& source);

/// Applies one YAML config file to `cfg` (only the keys it names). Throws InputError naming
/// the file (cannot open, invalid YAML with its line, or a bad key/value).
void applyConfigFile(Config& cfg, const std::string& path);

/// Compiled-in defaults overridden by each file in order. Throws InputError naming file and key.
Config loadConfig(const std::vector<std::string>& files);

/// The shipped default config file (config/default.yaml under the source tree).
std::string defaultConfigPath();

/// The config as flat `key: value` lines, every key with its current value (for run.json).
std::string dumpConfig(const Config& cfg);

/// The config as flat `key: value` YAML with every number in its shortest exact form (it reads
/// back as the same double): applied to any config, it gives `cfg` bit for bit — a file a run
/// can be repeated from (a suite case's config.yaml). dumpConfig's 10 digits do not promise that.
std::string exactConfigYaml(const Config& cfg);

/// The config as nested, documented YAML (each key with its doc line and allowed range):
/// what `config/default.yaml` holds for the compiled-in defaults (`polygmap config --defaults`).
std::string documentedConfigYaml(const Config& cfg);

/// Every key of a YAML document, flattened to dotted form (leaves only).
std::vector<std::string> flattenYamlKeys(const YAML::Node& root);

}  // namespace polygmap
