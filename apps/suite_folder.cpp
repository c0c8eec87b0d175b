// The suite folder: emitting its cases, reading back its manifest and each case's result
// (apps/suite.hpp).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/suite.hpp"
#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "polygmap/core/error.hpp"
#include "sim/scenario.hpp"

namespace fs = std::filesystem;

namespace polygmap::apps {
namespace {

constexpr const char* kFormat = "polygmap-suite";
constexpr int kFormatVersion = 1;
constexpr const char* kCaseFiles[] = {"scenario.yaml", "config.yaml", "climb.args"};

/// FNV-1a, 64 bits: tells a file changed since it was written (not a defence against forgery).
std::string checksum(const std::string& text) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char b[32];
  std::snprintf(b, sizeof b, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return b;
}

std::optional<std::string> readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The climb arguments of a case, relative to the suite folder.
std::vector<std::string> climbArgs(const std::string& id, const std::string& gait, const std::string& robot) {
  const std::string d = "cases/" + id;
  return {"climb", "--scenario", d + "/scenario.yaml", "--config", d + "/config.yaml", "--gait", gait, "--robot", robot,
          "--out", d + "/run", "--quiet", "--no-report"};
}

std::string joinArgs(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

/// The last non-empty line of a case's log.txt, or what the log's absence or emptiness says.
std::string logTail(const fs::path& log) {
  const auto text = readText(log);
  if (!text) return "not run: no log.txt";
  std::istringstream in(*text);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last.empty() ? "log.txt is empty: killed, or still running" : "log.txt: " + last;
}

}  // namespace

SuiteManifest emitSuite(const std::string& dir, const SuiteParams& p) {
  const fs::path root(dir);
  if (fs::exists(root / "manifest.json")) {
    throw InputError((root / "manifest.json").string() +
                     ": a suite is already emitted here (collect it with --collect, or emit into another folder)");
  }
  if (fs::exists(root / "cases")) throw InputError((root / "cases").string() + ": exists (emit into a new or empty folder)");
  std::vector<std::string> all{defaultConfigPath()};
  all.insert(all.end(), p.config_files.begin(), p.config_files.end());
  (void)loadConfig(all);  // a bad config file is refused before anything is written

  SuiteManifest m{p, polygmapVersion(), {}};
  nlohmann::json cases = nlohmann::json::array();
  for (int i = 0; i < p.n; ++i) {
    const SuiteCase c = makeCase(p.seed, i);
    ManifestCase mc{i, c.seed, caseId(i), c.gait, c.desc, climbArgs(caseId(i), c.gait, p.robot)};
    const fs::path cdir = root / "cases" / mc.id;
    fs::create_directories(cdir);
    writeFileAtomic((cdir / "scenario.yaml").string(), c.yaml);
    const sim::Scenario sc = sim::loadScenario((cdir / "scenario.yaml").string(), scenarioDir());
    Config cfg = sim::climbConfig(sc, p.config_files);
    cfg.planning.gait = c.gait;
    const std::string texts[] = {
        c.yaml,
        "# The whole config case " + mc.id + " runs with (config/default.yaml, the scenario's overrides, the suite's\n"
        "# --config files, the case's gait), every number exact. Written by `polygmap suite`.\n" + exactConfigYaml(cfg),
        joinArgs(mc.climb_args) + "\n"};
    nlohmann::json files = nlohmann::json::object();
    for (size_t k = 0; k < std::size(kCaseFiles); ++k) {
      if (k > 0) writeFileAtomic((cdir / kCaseFiles[k]).string(), texts[k]);
      files[kCaseFiles[k]] = checksum(texts[k]);
    }
    cases.push_back({{"index", i}, {"id", mc.id}, {"seed", c.seed}, {"gait", c.gait}, {"desc", c.desc},
                     {"dir", "cases/" + mc.id}, {"climb", mc.climb_args}, {"files", files}});
    m.cases.push_back(std::move(mc));
  }
  nlohmann::json config_files = nlohmann::json::array();
  for (const auto& f : p.config_files) config_files.push_back(fs::absolute(f).lexically_normal().string());
  const nlohmann::json j = {{"format", kFormat},   {"format_version", kFormatVersion}, {"polygmap_version", m.version},
                            {"n", p.n},            {"seed", p.seed},                   {"robot", p.robot},
                            {"local", p.local},    {"config_files", config_files},     {"cases", cases}};
  writeFileAtomic((root / "manifest.json").string(), j.dump(1) + "\n");  // last: the folder is complete
  return m;
}

SuiteManifest readSuite(const std::string& dir) {
  const fs::path root(dir);
  const std::string mf = (root / "manifest.json").string();
  const auto text = readText(mf);
  if (!text) throw InputError(mf + ": cannot read (not a folder made by `polygmap suite --emit`)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(mf + ": not valid JSON (" + e.what() + ")");
  }
  auto bad = [&mf](const std::string& what) { return InputError(mf + ": " + what); };
  if (!j.is_object() || j.value("format", std::string()) != kFormat) throw bad("not a polygmap suite manifest");
  if (!j.contains("format_version") || !j["format_version"].is_number_integer() || j["format_version"].get<int>() != kFormatVersion) {
    throw bad("format_version " + (j.contains("format_version") ? j["format_version"].dump() : std::string("missing")) +
              ", this polygmap reads " + std::to_string(kFormatVersion));
  }
  SuiteManifest m;
  try {
    m.version = j.at("polygmap_version").get<std::string>();
    m.params.n = j.at("n").get<int>();
    m.params.seed = j.at("seed").get<int>();
    m.params.robot = j.at("robot").get<std::string>();
    m.params.local = j.at("local").get<bool>();
    m.params.config_files = j.at("config_files").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw bad(std::string("missing or mistyped field (") + e.what() + ")");
  }
  if (m.version != polygmapVersion()) {
    throw bad("emitted by polygmap " + m.version + ", this is polygmap " + polygmapVersion() +
              " (collect with the polygmap that emitted it, or emit the suite again)");
  }
  if (m.params.robot != "physics" && m.params.robot != "kinematic") throw bad("robot '" + m.params.robot + "': not physics or kinematic");
  if (m.params.n < 1 || !j.contains("cases") || !j["cases"].is_array() || static_cast<int>(j["cases"].size()) != m.params.n) {
    throw bad("cases: expected a list of n = " + std::to_string(m.params.n) + " cases");
  }
  for (int i = 0; i < m.params.n; ++i) try {
    const nlohmann::json& e = j["cases"][i];
    const SuiteCase c = makeCase(m.params.seed, i);
    ManifestCase mc{i, c.seed, caseId(i), c.gait, c.desc, climbArgs(caseId(i), c.gait, m.params.robot)};
    const bool same = e.is_object() && e.value("index", -1) == i && e.value("id", std::string()) == mc.id &&
                      e.value("seed", -1) == c.seed && e.value("gait", std::string()) == c.gait &&
                      e.value("desc", std::string()) == c.desc && e.value("climb", std::vector<std::string>()) == mc.climb_args &&
                      e.contains("files") && e["files"].is_object();
    if (!same) throw bad("case " + std::to_string(i) + " is not the case seed " + std::to_string(m.params.seed) + " makes (edited by hand?)");
    for (const char* name : kCaseFiles) {
      const fs::path f = root / "cases" / mc.id / name;
      const auto content = readText(f);
      if (!content) throw InputError(f.string() + ": missing (manifest.json lists it)");
      if (checksum(*content) != e["files"].value(name, std::string())) {
        throw InputError(f.string() + ": changed since it was emitted (edited by hand?); emit the suite again");
      }
    }
    m.cases.push_back(std::move(mc));
  } catch (const nlohmann::json::exception& e) {
    throw bad("case " + std::to_string(i) + ": mistyped field (" + e.what() + ")");
  }
  return m;
}

bool isLocalSuite(const std::string& dir) {
  const std::string mf = (fs::path(dir) / "manifest.json").string();
  const auto text = readText(mf);
  if (!text) return false;
  const nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
  if (!j.is_object() || j.value("format", std::string()) != kFormat) throw InputError(mf + ": not a polygmap suite manifest");
  return j.contains("local") && j["local"].is_boolean() && j["local"].get<bool>();
}

CaseOutcome readCaseOutcome(const std::string& dir, const SuiteManifest& m, const ManifestCase& c) {
  const fs::path cdir = fs::path(dir) / "cases" / c.id;
  const std::string rj = (cdir / "run" / "run.json").string();
  CaseOutcome o;
  const auto text = readText(rj);
  if (!text) {
    o.state = CaseOutcome::State::missing;
    o.problem = rj + ": no result (" + logTail(cdir / "log.txt") + ")";
    return o;
  }
  o.state = CaseOutcome::State::broken;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    o.problem = rj + ": truncated or corrupt, not valid JSON (" + e.what() + ")";
    return o;
  }
  // The fields the summary reads, with their types.
  const char* missing = nullptr;
  if (!j.is_object()) missing = "a JSON object";
  else if (!j.contains("success") || !j["success"].is_boolean()) missing = "success";
  else if (!j.contains("reason") || !j["reason"].is_string()) missing = "reason";
  else if (!j.contains("polygmap_version") || !j["polygmap_version"].is_string()) missing = "polygmap_version";
  else if (!j.contains("metrics") || !j["metrics"].is_object()) missing = "metrics";
  else {
    for (const char* k : {"e_m_mm", "perception_hz_sim", "sim_time_s", "steps"}) {
      if (!missing && (!j["metrics"].contains(k) || !j["metrics"][k].is_number())) missing = k;
    }
  }
  if (missing) {
    o.problem = rj + ": truncated or corrupt, lacks " + missing;
    return o;
  }
  if (j["polygmap_version"] != m.version) {
    o.problem = rj + ": written by polygmap " + j["polygmap_version"].get<std::string>() + ", not by the suite's " + m.version;
    return o;
  }
  const std::string scenario = j.value("scenario", std::string()), robot = j.value("robot", std::string()),
                    gait = j.value("gait", std::string());
  const int seed = j.contains("settings") && j["settings"].is_object() ? j["settings"].value("seed", -1) : -1;
  if (scenario != "suite_" + std::to_string(c.index) || robot != m.params.robot || gait != c.gait || seed != c.seed % 1000000) {
    o.problem = rj + ": the result of another run (scenario " + scenario + ", " + robot + " robot, gait " + gait + ", seed " +
                std::to_string(seed) + "), not of case " + std::to_string(c.index);
    return o;
  }
  o.state = CaseOutcome::State::finished;
  o.run = std::move(j);
  return o;
}

}  // namespace polygmap::apps
