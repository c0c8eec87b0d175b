#include "polygmap/core/param_registry.hpp"

#include <cmath>
#include <sstream>

#include "polygmap/core/error.hpp"

namespace polygmap {
namespace {

const char* typeName(ParamRegistry::Type t) {
  switch (t) {
    case ParamRegistry::Type::Double: return "a number";
    case ParamRegistry::Type::Int: return "an integer";
    case ParamRegistry::Type::Bool: return "true or false";
    case ParamRegistry::Type::String: return "a string";
    case ParamRegistry::Type::Vector3: return "a list of 3 numbers";
  }
  return "?";
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

}  // namespace

std::string ParamRegistry::Entry::rangeText() const {
  switch (type) {
    case Type::Double:
    case Type::Int:
    case Type::Vector3: return "[" + num(min) + ", " + num(max) + "]";
    case Type::Bool: return "true|false";
    case Type::String: {
      if (allowed.empty()) return "any string";
      std::string s = "{";
      for (size_t i = 0; i < allowed.size(); ++i) s += (i ? ", " : "") + allowed[i];
      return s + "}";
    }
  }
  return {};
}

std::string ParamRegistry::Entry::valueText() const {
  switch (type) {
    case Type::Double: return num(*std::get<double*>(field));
    case Type::Int: return std::to_string(*std::get<int*>(field));
    case Type::Bool: return *std::get<bool*>(field) ? "true" : "false";
    case Type::String: return *std::get<std::string*>(field);
    case Type::Vector3: {
      const auto& v = *std::get<Eigen::Vector3d*>(field);
      return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]";
    }
  }
  return {};
}

void ParamRegistry::addEntry(Entry e) {
  if (find(e.key)) throw std::logic_error("parameter registered twice: " + e.key);
  entries_.push_back(std::move(e));
}

void ParamRegistry::Scope::add(const std::string& n, double* f, double min, double max, std::string doc) const {
  reg_.addEntry({join(n), Type::Double, f, min, max, {}, std::move(doc)});
}
void ParamRegistry::Scope::add(const std::string& n, int* f, int min, int max, std::string doc) const {
  reg_.addEntry({join(n), Type::Int, f, double(min), double(max), {}, std::move(doc)});
}
void ParamRegistry::Scope::add(const std::string& n, bool* f, std::string doc) const {
  reg_.addEntry({join(n), Type::Bool, f, 0, 1, {}, std::move(doc)});
}
void ParamRegistry::Scope::add(const std::string& n, std::string* f, std::vector<std::string> allowed,
                               std::string doc) const {
  reg_.addEntry({join(n), Type::String, f, 0, 0, std::move(allowed), std::move(doc)});
}
void ParamRegistry::Scope::add(const std::string& n, Eigen::Vector3d* f, double min, double max,
                               std::string doc) const {
  reg_.addEntry({join(n), Type::Vector3, f, min, max, {}, std::move(doc)});
}
void ParamRegistry::Scope::check(std::function<std::string()> rule) const { reg_.rules_.push_back(std::move(rule)); }

const ParamRegistry::Entry* ParamRegistry::find(const std::string& key) const {
  for (const auto& e : entries_) {
    if (e.key == key) return &e;
  }
  return nullptr;
}

bool ParamRegistry::isSection(const std::string& key) const {
  const std::string p = key + ".";
  for (const auto& e : entries_) {
    if (e.key.compare(0, p.size(), p) == 0) return true;
  }
  return false;
}

ParamRegistry::Entry& ParamRegistry::mustFind(const std::string& key, Type expected) {
  for (auto& e : entries_) {
    if (e.key == key) {
      if (e.type != expected && !(e.type == Type::Double && expected == Type::Int)) {
        throw InputError(key + ": expected " + typeName(e.type) + ", got " + typeName(expected));
      }
      return e;
    }
  }
  if (isSection(key)) throw InputError(key + ": is a section, not a value");
  throw InputError(key + ": unknown key");
}

void ParamRegistry::setDouble(const std::string& key, double v) {
  Entry& e = mustFind(key, Type::Double);
  if (!std::isfinite(v) || v < e.min || v > e.max) {
    throw InputError(key + ": value " + num(v) + " out of range " + e.rangeText());
  }
  *std::get<double*>(e.field) = v;
}

void ParamRegistry::setInt(const std::string& key, long long v) {
  Entry& e = mustFind(key, Type::Int);
  if (e.type == Type::Double) return setDouble(key, static_cast<double>(v));
  if (static_cast<double>(v) < e.min || static_cast<double>(v) > e.max) {
    throw InputError(key + ": value " + std::to_string(v) + " out of range " + e.rangeText());
  }
  *std::get<int*>(e.field) = static_cast<int>(v);
}

void ParamRegistry::setBool(const std::string& key, bool v) { *std::get<bool*>(mustFind(key, Type::Bool).field) = v; }

void ParamRegistry::setString(const std::string& key, const std::string& v) {
  Entry& e = mustFind(key, Type::String);
  if (!e.allowed.empty()) {
    bool ok = false;
    for (const auto& a : e.allowed) ok = ok || a == v;
    if (!ok) throw InputError(key + ": value '" + v + "' not one of " + e.rangeText());
  }
  *std::get<std::string*>(e.field) = v;
}

void ParamRegistry::setVector3(const std::string& key, const Eigen::Vector3d& v) {
  Entry& e = mustFind(key, Type::Vector3);
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i]) || v[i] < e.min || v[i] > e.max) {
      throw InputError(key + ": component " + std::to_string(i) + " value " + num(v[i]) + " out of range " +
                       e.rangeText());
    }
  }
  *std::get<Eigen::Vector3d*>(e.field) = v;
}

void ParamRegistry::checkRules() const {
  for (const auto& r : rules_) {
    const std::string why = r();
    if (!why.empty()) throw InputError(why);
  }
}

}  // namespace polygmap
