#pragma once
/// @file The `polygmap` command line: each job is a sub-command added by one function.
/// A sub-command's callback throws `InputError` for bad input; main prints it as one line
/// ("polygmap: error: ...") and exits with code 2.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "io/config.hpp"

namespace polygmap::apps {

/// Exit code for bad input or configuration.
constexpr int kExitBadInput = 2;

/// `--config FILE` options shared by the commands: the default config, then each user file.
struct ConfigOptions {
  std::vector<std::string> files;
  void addTo(CLI::App& cmd);
  Config load() const;
};

void addConfigCommand(CLI::App& app);
/// `polygmap segment --depth FILE.png --camera camera.yaml [--pose ...] --out DIR` or `--dataset DIR`.
void addSegmentCommand(CLI::App& app);
/// `polygmap estimate --dataset DIR [--csv FILE] [--trajectory FILE] [--gt-treads]`: the state
/// estimator over a recording; RMSE / jitter / drift of odom_base, odom_lidar, odom_fused.
void addEstimateCommand(CLI::App& app);
/// `polygmap plan --map MAP.json --from "x y z yaw" [--gait DS|SS] [--steps N] --out plan.json`.
void addPlanCommand(CLI::App& app);
/// `polygmap map --dataset DIR --out OUT`: perception + polygon map + footholds over a dataset.
void addMapCommand(CLI::App& app);
/// `polygmap report RUN_DIR [--out FILE]`: RUN_DIR/report.html, one self-contained page (apps/report.hpp).
void addReportCommand(CLI::App& app);
#ifdef POLYGMAP_HAVE_ROS
/// `polygmap replay BAG [--out plan.json]` and `polygmap export --dataset DIR --bag OUT.bag` (apps/cmd_ros.cpp).
void addRosCommands(CLI::App& app);
#endif
#ifdef POLYGMAP_HAVE_SIM
void addSimCommands(CLI::App& app);
/// `polygmap climb [--scenario S] [--gait DS|SS] [--out DIR]` (apps/cmd_climb.cpp).
void addClimbCommands(CLI::App& app);
/// `polygmap suite [--n N] [--seed S] [--jobs J]`, `--emit DIR`, `--collect DIR` (apps/cmd_suite.cpp).
void addSuiteCommand(CLI::App& app);
#endif

/// The directory that holds the built-in scenarios (scenarios/ under the source tree).
std::string scenarioDir();

/// This build's version: the project's version and the commit it was built from
/// ("0.1.0+e296e760e41d", "-dirty" with uncommitted changes). `polygmap --version` prints it;
/// run.json and a suite's manifest.json record it.
std::string polygmapVersion();

}  // namespace polygmap::apps
