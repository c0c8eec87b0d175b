// `polygmap report RUN_DIR`: the run (or suite) report page, see apps/report.hpp.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "apps/commands.hpp"
#include "apps/report.hpp"
#include "io/input_file.hpp"
#include "polygmap/core/error.hpp"

#ifndef POLYGMAP_REPORT_TEMPLATE
#define POLYGMAP_REPORT_TEMPLATE ""
#endif

namespace fs = std::filesystem;

namespace polygmap::apps {
namespace {

constexpr const char* kDataMarker = "__POLYGMAP_RUN_DATA__";

std::string readText(const fs::path& p) { return io::readTextFile(p.string(), "run file"); }

nlohmann::json readJson(const fs::path& p) {
  try {
    return nlohmann::json::parse(readText(p));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(p.string() + ": not valid JSON (" + std::string(e.what()) + ")");
  }
}

}  // namespace

std::string reportTemplatePath() {
  if (const char* env = std::getenv("POLYGMAP_REPORT_TEMPLATE"); env && *env) return env;
  return POLYGMAP_REPORT_TEMPLATE;
}

void checkReportTemplate() {
  const std::string p = reportTemplatePath();
  if (p.empty() || !fs::is_regular_file(p)) {
    throw InputError("report: page template '" + p +
                     "' not found (build the report_bundle target; it needs node and npm at configure time)");
  }
}

nlohmann::json reportData(const std::string& run_dir) {
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw InputError(run_dir + ": not a folder");
  nlohmann::json d;
  d["source"] = run_dir;  // as given: the page names no path of the machine it was made on
  if (fs::is_regular_file(dir / "run.json")) {
    d["kind"] = "run";
    d["run"] = readJson(dir / "run.json");
    // What the page reads of it: an object with the outcome and the metrics.
    const std::string rj = (dir / "run.json").string();
    if (!d["run"].is_object()) throw InputError(rj + ": expected an object (a `polygmap climb --out` run.json)");
    if (!d["run"].contains("success") || !d["run"]["success"].is_boolean()) throw InputError(rj + ": success: expected true or false");
    if (!d["run"].contains("metrics") || !d["run"]["metrics"].is_object()) throw InputError(rj + ": metrics: expected an object");
    nlohmann::json missing = nlohmann::json::array();
    nlohmann::json files = nlohmann::json::object();
    for (const char* f : {"steps.csv", "trajectories.csv", "frames.csv"}) {
      if (fs::is_regular_file(dir / f)) files[f] = readText(dir / f);
      else missing.push_back(f);
    }
    // The physical robot's samples (ZMP, forces, torques): only a physics run has them.
    if (fs::is_regular_file(dir / "physics.csv")) files["physics.csv"] = readText(dir / "physics.csv");
    d["files"] = files;
    for (const char* f : {"map", "scene", "footholds"}) {
      const fs::path p = dir / (std::string(f) + ".json");
      if (fs::is_regular_file(p)) d[f] = readJson(p);
      else missing.push_back(p.filename().string());
    }
    d["missing"] = missing;
  } else if (fs::is_regular_file(dir / "suite.json")) {
    d["kind"] = "suite";
    d["suite"] = readJson(dir / "suite.json");
    const std::string sj = (dir / "suite.json").string();
    if (!d["suite"].is_object()) throw InputError(sj + ": expected an object (a `polygmap suite --out` suite.json)");
    if (!d["suite"].contains("cases") || !d["suite"]["cases"].is_array()) throw InputError(sj + ": cases: expected a list");
  } else {
    throw InputError(run_dir + ": no run.json (a `polygmap climb --out` folder) or suite.json (a `polygmap suite --out` folder)");
  }
  return d;
}

std::string renderReport(const std::string& template_html, const nlohmann::json& data) {
  const size_t at = template_html.find(kDataMarker);
  if (at == std::string::npos || template_html.find(kDataMarker, at + 1) != std::string::npos) {
    throw InputError("report: the page template must contain the data marker exactly once");
  }
  // '<' only occurs inside JSON strings, where \u003c is the same character: the data can then
  // never close the <script> element (nor open a comment) it is embedded in.
  const std::string json = data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string safe;
  safe.reserve(json.size() + json.size() / 64);
  for (char c : json) {
    if (c == '<') safe += "\\u003c";
    else safe += c;
  }
  std::string html;
  html.reserve(template_html.size() + safe.size());
  html.append(template_html, 0, at).append(safe).append(template_html, at + std::string(kDataMarker).size());
  return html;
}

std::string writeReport(const std::string& run_dir, const std::string& out) {
  checkReportTemplate();
  const nlohmann::json data = reportData(run_dir);
  const std::string html = renderReport(readText(reportTemplatePath()), data);
  const std::string path = out.empty() ? (fs::path(run_dir) / "report.html").string() : out;
  std::vector<std::string> inputs;
  for (const char* f : {"run.json", "suite.json", "steps.csv", "trajectories.csv", "frames.csv", "physics.csv", "map.json",
                        "scene.json", "footholds.json"}) {
    inputs.push_back((fs::path(run_dir) / f).string());
  }
  io::refuseOutputOverInput("--out", path, inputs);
  if (fs::is_directory(path)) throw InputError(path + ": is a directory (--out names the page file, e.g. DIR/report.html)");
  const std::string tmp = path + ".partial";
  {
    std::ofstream o(tmp, std::ios::binary);
    if (!o) throw InputError(path + ": cannot write");
    o << html;
    if (!o) throw InputError(path + ": write failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(tmp, ec);
    throw InputError(path + ": cannot write (" + why + ")");
  }
  return path;
}

void addReportCommand(CLI::App& app) {
  struct Opts {
    std::string dir, out;
  };
  auto* o = new Opts();  // lives as long as the app (the process)
  auto* cmd = app.add_subcommand("report", "Write RUN_DIR/report.html: the run (or suite) as one self-contained web page");
  cmd->add_option("RUN_DIR", o->dir, "a `polygmap climb --out` or `polygmap suite --out` folder")->required();
  cmd->add_option("--out", o->out, "output file (default RUN_DIR/report.html)");
  cmd->callback([o] {
    const std::string path = writeReport(o->dir, o->out);
    std::printf("report: %s (%.0f KiB)\n", path.c_str(), static_cast<double>(fs::file_size(path)) / 1024.0);
  });
}

}  // namespace polygmap::apps
