// polygmap: perceptive stair climbing for humanoid robots — the command line.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "apps/commands.hpp"
#include "polygmap/core/error.hpp"

#ifndef POLYGMAP_SOURCE_DIR
#define POLYGMAP_SOURCE_DIR "."
#endif

namespace polygmap::apps {

void ConfigOptions::addTo(CLI::App& cmd) {
  cmd.add_option("--config", files, "YAML file(s) overriding config/default.yaml, applied in order");
}

Config ConfigOptions::load() const {
  std::vector<std::string> all{defaultConfigPath()};
  all.insert(all.end(), files.begin(), files.end());
  return loadConfig(all);
}

/// `s` with every control character (a newline or NUL echoed from a bad file) replaced by '?', so
/// an error message is always one line.
std::string oneLine(std::string s) {
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return s;
}

std::string scenarioDir() { return std::string(POLYGMAP_SOURCE_DIR) + "/scenarios"; }

void addConfigCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("config", "Validate and print the configuration");
  auto* opts = new ConfigOptions();  // lives as long as the app (the process)
  opts->addTo(*cmd);
  auto* defaults = new bool(false);
  cmd->add_flag("--defaults", *defaults, "print the documented compiled-in defaults (config/default.yaml)");
  cmd->callback([opts, defaults] {
    if (*defaults) {
      std::fputs(documentedConfigYaml(Config()).c_str(), stdout);
      return;
    }
    std::fputs(dumpConfig(opts->load()).c_str(), stdout);
  });
}

}  // namespace polygmap::apps

int main(int argc, char** argv) {
  using namespace polygmap;
  CLI::App app{"polygmap: perceptive stair climbing for humanoid robots"};
  app.require_subcommand(1);
  app.set_version_flag("--version", apps::polygmapVersion());
  apps::addConfigCommand(app);
  apps::addSegmentCommand(app);
  apps::addEstimateCommand(app);
  apps::addPlanCommand(app);
  apps::addMapCommand(app);
  apps::addReportCommand(app);
#ifdef POLYGMAP_HAVE_ROS
  apps::addRosCommands(app);
#endif
#ifdef POLYGMAP_HAVE_SIM
  apps::addSimCommands(app);
  apps::addClimbCommands(app);
  apps::addSuiteCommand(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "polygmap: error: %s\n", e.what());
    return apps::kExitBadInput;
  } catch (const InputError& e) {
    std::fprintf(stderr, "polygmap: error: %s\n", apps::oneLine(e.what()).c_str());
    return apps::kExitBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the system refuses (an --out that is a file, unwritable, too long): a bad path given,
    // named first, with what was tried and why ("cannot create directories: Not a directory").
    std::string what = e.what();
    if (what.rfind("filesystem error: ", 0) == 0) what.erase(0, 18);
    if (const auto b = what.find(" ["); b != std::string::npos) what.erase(b);
    std::fprintf(stderr, "polygmap: error: %s: %s\n", apps::oneLine(e.path1().string()).c_str(), apps::oneLine(what).c_str());
    return apps::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polygmap: internal error: %s\n", apps::oneLine(e.what()).c_str());
    return 1;
  }
  return 0;
}
