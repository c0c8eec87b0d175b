#include "sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/input_file.hpp"
#include "polygmap/core/error.hpp"

namespace polygmap::sim {
namespace {

namespace fs = std::filesystem;

std::string lineOf(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? " (line " + std::to_string(m.line + 1) + ")" : std::string();
}

/// Sets one registered scalar key from a YAML scalar (the registry checks type and range).
void setLeaf(ParamRegistry& reg, const std::string& key, const YAML::Node& n) {
  const ParamRegistry::Entry* e = reg.find(key);
  if (!e) throw InputError(key + ": unknown key" + lineOf(n));
  if (!n.IsScalar()) throw InputError(key + ": expected a single value" + lineOf(n));
  using T = ParamRegistry::Type;
  try {
    switch (e->type) {
      case T::Double: {
        double v;
        if (!YAML::convert<double>::decode(n, v)) throw InputError(key + ": expected a number, got '" + n.Scalar() + "'");
        reg.setDouble(key, v);
        break;
      }
      case T::Int: {
        long long v;
        if (!YAML::convert<long long>::decode(n, v)) throw InputError(key + ": expected an integer, got '" + n.Scalar() + "'");
        reg.setInt(key, v);
        break;
      }
      case T::Bool: {
        bool v;
        if (!YAML::convert<bool>::decode(n, v)) throw InputError(key + ": expected true or false, got '" + n.Scalar() + "'");
        reg.setBool(key, v);
        break;
      }
      case T::String: reg.setString(key, n.Scalar()); break;
      case T::Vector3: throw InputError(key + ": unsupported type");
    }
  } catch (const InputError& err) {
    throw InputError(std::string(err.what()) + lineOf(n));
  }
}

std::string scalarString(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) throw InputError(key + ": expected a string" + lineOf(n));
  return n.Scalar();
}

void parseScene(const YAML::Node& node, const std::string& file, Scenario& sc) {
  if (!node.IsMap()) throw InputError("scene: expected a map (stair parameters, or mjcf: <file>)" + lineOf(node));
  if (node["mjcf"]) {
    for (const auto& kv : node) {
      if (kv.first.Scalar() != "mjcf") throw InputError("scene." + kv.first.Scalar() + ": unknown key next to scene.mjcf" + lineOf(kv.first));
    }
    const std::string p = scalarString(node["mjcf"], "scene.mjcf");
    if (p.empty()) throw InputError("scene.mjcf: empty path" + lineOf(node["mjcf"]));
    fs::path path(p);
    if (path.is_relative()) path = fs::path(file).parent_path() / path;
    sc.mjcf_path = path.lexically_normal().string();
    return;
  }
  ParamRegistry reg;
  StairSpecMaterialNames names;
  registerParams(reg.root().scope("scene"), sc.stairs, names);
  for (const auto& kv : node) {
    const std::string key = "scene." + kv.first.Scalar();
    if (kv.first.Scalar() == "tread_materials") {
      if (!kv.second.IsSequence()) throw InputError(key + ": expected a list of matte|dark|glossy" + lineOf(kv.second));
      sc.stairs.tread_materials.clear();
      for (size_t i = 0; i < kv.second.size(); ++i) {
        SurfaceMaterial m;
        if (!kv.second[i].IsScalar() || !parseSurfaceMaterial(kv.second[i].Scalar(), m))
          throw InputError(key + "[" + std::to_string(i) + "]: expected matte, dark or glossy" + lineOf(kv.second[i]));
        sc.stairs.tread_materials.push_back(m);
      }
      continue;
    }
    setLeaf(reg, key, kv.second);
  }
  parseSurfaceMaterial(names.tread, sc.stairs.tread_material);
  parseSurfaceMaterial(names.riser, sc.stairs.riser_material);
  parseSurfaceMaterial(names.floor, sc.stairs.floor_material);
  try {
    reg.checkRules();
  } catch (const InputError& e) {
    throw InputError(std::string("scene: ") + e.what());
  }
}

void parseStart(const YAML::Node& node, Scenario& sc) {
  if (!node.IsMap()) throw InputError("start: expected a map {x, y, yaw_deg}" + lineOf(node));
  double yaw_deg = sc.start_yaw / (M_PI / 180.0);
  ParamRegistry reg;
  const auto s = reg.root().scope("start");
  s.add("x", &sc.start_x, -1000.0, 1000.0, "robot base start x in the world, m");
  s.add("y", &sc.start_y, -1000.0, 1000.0, "robot base start y in the world, m");
  s.add("yaw_deg", &yaw_deg, -360.0, 360.0, "robot heading at the start, deg");
  for (const auto& kv : node) setLeaf(reg, "start." + kv.first.Scalar(), kv.second);
  sc.start_yaw = wrapAngle(yaw_deg * M_PI / 180.0);
}

std::string resolve(const std::string& name_or_path, const std::string& dir) {
  const bool looks_like_path = name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".yaml") ||
                               name_or_path.ends_with(".yml");
  if (looks_like_path) return name_or_path;
  const std::string p = (fs::path(dir) / (name_or_path + ".yaml")).string();
  if (!fs::exists(p)) {
    std::string avail;
    for (const auto& n : listScenarios(dir)) avail += (avail.empty() ? "" : ", ") + n;
    throw InputError(name_or_path + ": no such scenario in " + dir + " (available: " + (avail.empty() ? "none" : avail) + ")");
  }
  return p;
}

}  // namespace

std::vector<std::string> listScenarios(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file() && e.path().extension() == ".yaml") out.push_back(e.path().stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

Scenario loadScenario(const std::string& name_or_path, const std::string& scenario_dir) {
  if (name_or_path.empty()) throw InputError("scenario: empty name");
  const std::string file = resolve(name_or_path, scenario_dir);
  const YAML::Node root = io::loadYamlFile(file, "scenario file");
  Scenario sc;
  sc.path = file;
  sc.name = fs::path(file).stem().string();
  try {
    if (!root.IsMap()) throw InputError("top level: expected a map with a scene" + lineOf(root));
    if (!root["scene"]) throw InputError("scene: missing (a stair spec or mjcf: <file>)");
    for (const auto& kv : root) {
      const std::string k = kv.first.Scalar();
      if (k != "name" && k != "description" && k != "scene" && k != "start" && k != "seed" && k != "config")
        throw InputError(k + ": unknown key (expected name, description, scene, start, seed, config)" + lineOf(kv.first));
    }
    if (root["name"]) sc.name = scalarString(root["name"], "name");
    if (root["description"]) sc.description = scalarString(root["description"], "description");
    parseScene(root["scene"], file, sc);
    if (sc.mjcf_path.empty()) {
      // Default start: on the floor 0.8 m before the first riser, facing it.
      const double yaw = sc.stairs.yaw_deg * M_PI / 180.0;
      sc.start_x = sc.stairs.x - 0.8 * std::cos(yaw);
      sc.start_y = sc.stairs.y - 0.8 * std::sin(yaw);
      sc.start_yaw = wrapAngle(yaw);
    }
    if (root["start"]) parseStart(root["start"], sc);
    Config probe;
    if (root["config"]) {
      if (!root["config"].IsMap() && !root["config"].IsNull()) throw InputError("config: expected a map of config sections" + lineOf(root["config"]));
      sc.config = root["config"];
      // Validate now (same keys, types and ranges as config/default.yaml), not at first use.
      applyConfigYaml(probe, sc.config, "config");
    }
    sc.seed = probe.sim.seed;
    if (root["seed"]) {
      long long v;
      const YAML::Node& n = root["seed"];
      if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) throw InputError("seed: expected an integer" + lineOf(n));
      if (v < 0 || v > 2147483647) throw InputError("seed: " + std::to_string(v) + " out of range [0, 2147483647]" + lineOf(n));
      sc.seed = static_cast<int>(v);
    }
  } catch (const InputError& e) {
    throw InputError(file + ": " + e.what());
  }
  return sc;
}

Scene buildScene(const Scenario& sc) {
  if (!sc.mjcf_path.empty()) return sceneFromMjcfFile(sc.mjcf_path);
  try {
    Scene s = buildStairScene(sc.stairs);
    s.name = sc.name;
    return s;
  } catch (const InputError& e) {
    throw InputError((sc.path.empty() ? sc.name : sc.path) + ": " + e.what());
  }
}

Config scenarioConfig(const Scenario& sc, const Config& base) {
  Config cfg = base;
  if (sc.config && !sc.config.IsNull()) applyConfigYaml(cfg, sc.config, (sc.path.empty() ? sc.name : sc.path) + ": config");
  cfg.sim.seed = sc.seed;
  return cfg;
}

Config climbConfig(const Scenario& sc, const std::vector<std::string>& files) {
  Config cfg = scenarioConfig(sc, loadConfig({defaultConfigPath()}));
  for (const auto& f : files) applyConfigFile(cfg, f);
  return cfg;
}

}  // namespace polygmap::sim
