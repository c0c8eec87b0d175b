#include "io/config.hpp"
#include "io/input_file.hpp"

#include <charconv>
#include <fstream>
#include <sstream>

#include "polygmap/core/error.hpp"

#ifndef POLYGMAP_SOURCE_DIR
#define POLYGMAP_SOURCE_DIR "."
#endif

namespace polygmap {

void registerConfig(ParamRegistry& reg, Config& cfg) {
  const auto root = reg.root();
  registerParams(root.scope("robot"), cfg.robot);
  sim::registerParams(root.scope("sim"), cfg.sim);
  perception::registerParams(root.scope("perception"), cfg.perception);
  estimation::registerParams(root.scope("estimation"), cfg.estimation);
  mapping::registerParams(root.scope("mapping"), cfg.mapping);
  foothold::registerParams(root.scope("foothold"), cfg.foothold);
  planning::registerParams(root.scope("planning"), cfg.planning);
  sim::registerParams(root.scope("loop"), cfg.loop);
  sim::registerParams(root.scope("physics"), cfg.physics);
}

namespace {

std::string mark(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? " (line " + std::to_string(m.line + 1) + ")" : std::string();
}

void applyLeaf(ParamRegistry& reg, const std::string& key, const YAML::Node& n) {
  const ParamRegistry::Entry* e = reg.find(key);
  if (!e) {
    if (reg.isSection(key)) throw InputError(key + ": is a section; expected a map of its keys" + mark(n));
    throw InputError(key + ": unknown key" + mark(n));
  }
  using T = ParamRegistry::Type;
  const std::string where = mark(n);
  try {
    switch (e->type) {
      case T::Double: {
        if (!n.IsScalar()) throw InputError(key + ": expected a number" + where);
        double v;
        if (!YAML::convert<double>::decode(n, v)) throw InputError(key + ": expected a number, got '" + n.Scalar() + "'" + where);
        reg.setDouble(key, v);
        break;
      }
      case T::Int: {
        long long v;
        if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) {
          throw InputError(key + ": expected an integer, got '" + (n.IsScalar() ? n.Scalar() : std::string("a non-scalar")) + "'" + where);
        }
        reg.setInt(key, v);
        break;
      }
      case T::Bool: {
        bool v;
        if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) throw InputError(key + ": expected true or false" + where);
        reg.setBool(key, v);
        break;
      }
      case T::String: {
        if (!n.IsScalar()) throw InputError(key + ": expected a string" + where);
        reg.setString(key, n.Scalar());
        break;
      }
      case T::Vector3: {
        if (!n.IsSequence() || n.size() != 3) throw InputError(key + ": expected a list of 3 numbers" + where);
        Eigen::Vector3d v;
        for (int i = 0; i < 3; ++i) {
          if (!YAML::convert<double>::decode(n[i], v[i])) throw InputError(key + ": expected a list of 3 numbers" + where);
        }
        reg.setVector3(key, v);
        break;
      }
    }
  } catch (const InputError& err) {
    const std::string msg = err.what();
    // Setter messages lack the line: add it once.
    throw InputError(msg.find("(line ") == std::string::npos ? msg + where : msg);
  }
}

void applyNode(ParamRegistry& reg, const std::string& prefix, const YAML::Node& n) {
  if (n.IsMap() && (prefix.empty() || !reg.find(prefix))) {
    if (!prefix.empty() && !reg.isSection(prefix)) throw InputError(prefix + ": unknown key" + mark(n));
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      applyNode(reg, prefix.empty() ? k : prefix + "." + k, kv.second);
    }
    return;
  }
  if (prefix.empty()) {
    if (n.IsNull()) return;  // an empty file overrides nothing
    throw InputError("top level: expected a map of sections" + mark(n));
  }
  applyLeaf(reg, prefix, n);
}

}  // namespace

void applyConfigYaml(Config& cfg, const YAML::Node& root, const std::string& source) {
  ParamRegistry reg;
  registerConfig(reg, cfg);
  try {
    applyNode(reg, "", root);
    reg.checkRules();
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
}

void applyConfigFile(Config& cfg, const std::string& f) {
  applyConfigYaml(cfg, io::loadYamlFile(f, "config file"), f);
}

Config loadConfig(const std::vector<std::string>& files) {
  Config cfg;
  for (const auto& f : files) applyConfigFile(cfg, f);
  return cfg;
}

std::string defaultConfigPath() { return std::string(POLYGMAP_SOURCE_DIR) + "/config/default.yaml"; }

std::string dumpConfig(const Config& c) {
  Config copy = c;
  ParamRegistry reg;
  registerConfig(reg, copy);
  std::ostringstream os;
  for (const auto& e : reg.entries()) os << e.key << ": " << e.valueText() << "\n";
  return os.str();
}

std::string exactConfigYaml(const Config& c) {
  Config copy = c;
  ParamRegistry reg;
  registerConfig(reg, copy);
  auto exact = [](double v) {
    char b[64];
    return std::string(b, std::to_chars(b, b + sizeof b, v).ptr);  // shortest round-trip form
  };
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const auto& e : reg.entries()) {
    out << YAML::Key << e.key << YAML::Value;
    using T = ParamRegistry::Type;
    switch (e.type) {
      case T::Double: out << exact(*std::get<double*>(e.field)); break;
      case T::Int: out << *std::get<int*>(e.field); break;
      case T::Bool: out << *std::get<bool*>(e.field); break;
      case T::String: out << YAML::DoubleQuoted << *std::get<std::string*>(e.field); break;
      case T::Vector3: {
        const auto& v = *std::get<Eigen::Vector3d*>(e.field);
        out << YAML::Flow << YAML::BeginSeq << exact(v.x()) << exact(v.y()) << exact(v.z()) << YAML::EndSeq;
        break;
      }
    }
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string documentedConfigYaml(const Config& c) {
  Config copy = c;
  ParamRegistry reg;
  registerConfig(reg, copy);
  std::ostringstream os;
  os << "# polygmap configuration: every parameter of the system, grouped by stage.\n"
        "# Generated by `polygmap config --defaults`; a user file overrides only the keys it names.\n"
        "# Each key: its meaning and unit, then its allowed range in brackets.\n";
  std::vector<std::string> open;  // the current section path
  for (const auto& e : reg.entries()) {
    std::vector<std::string> parts;
    std::stringstream ks(e.key);
    for (std::string part; std::getline(ks, part, '.');) parts.push_back(part);
    size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) ++common;
    open.resize(common);
    for (size_t i = common; i + 1 < parts.size(); ++i) {
      if (i == 0) os << "\n";
      os << std::string(2 * i, ' ') << parts[i] << ":\n";
      open.push_back(parts[i]);
    }
    const std::string indent(2 * (parts.size() - 1), ' ');
    os << indent << "# " << e.doc << " " << e.rangeText() << "\n";
    os << indent << parts.back() << ": " << e.valueText() << "\n";
  }
  return os.str();
}

namespace {
void flattenInto(const YAML::Node& n, const std::string& prefix, std::vector<std::string>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) flattenInto(kv.second, prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar(), out);
  } else if (!prefix.empty()) {
    out.push_back(prefix);
  }
}
}  // namespace

std::vector<std::string> flattenYamlKeys(const YAML::Node& root) {
  std::vector<std::string> out;
  flattenInto(root, "", out);
  return out;
}

}  // namespace polygmap
