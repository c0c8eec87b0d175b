#pragma once
/// @file A registry of named, typed, range-checked parameters.
///
/// Each stage exposes `registerParams(ParamRegistry::Scope, XParams&)`, binding its `XParams`
/// fields to dotted keys ("perception.diffusion.kappa") with their allowed range and a doc line.
/// The YAML loader (io/config.hpp) sets values through the registry, so an unknown key, a wrong
/// type or an out-of-range value is refused with the key and the allowed range named. The core
/// has no file system access: the registry only knows keys and values.

#include <functional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

namespace polygmap {

/// Every configuration parameter: its dotted key, type, allowed range, documentation (with its
/// unit) and the Params field it sets. Stages register into it (`registerParams`); the YAML
/// loader sets values through it and `polygmap config --defaults` writes config/default.yaml
/// from it.
class ParamRegistry {
 public:
  /// A parameter's value type (Vector3: three doubles, e.g. a position in m).
  enum class Type { Double, Int, Bool, String, Vector3 };

  /// One parameter.
  struct Entry {
    std::string key;
    Type type;
    std::variant<double*, int*, bool*, std::string*, Eigen::Vector3d*> field;
    double min = 0.0;  ///< inclusive range for Double, Int and each Vector3 component
    double max = 0.0;
    std::vector<std::string> allowed;  ///< String: the allowed values (empty = any)
    std::string doc;

    /// "[0, 0.25]", "{exp, rational}", "true|false"...
    std::string rangeText() const;
    /// The current value as YAML text.
    std::string valueText() const;
  };

  /// Adds parameters under a dotted prefix.
  class Scope {
   public:
    /// The keys of `r` under `prefix` (dotted; "" = the root).
    Scope(ParamRegistry& r, std::string prefix) : reg_(r), prefix_(std::move(prefix)) {}
    /// The nested scope "<prefix>.<name>".
    Scope scope(const std::string& name) const { return Scope(reg_, join(name)); }
    /// Registers "<prefix>.<name>" bound to the field `f` (which must outlive the registry), with
    /// its inclusive range [min, max] (Vector3: per component) or its allowed strings (empty: any)
    /// and a one-line doc ending in its unit. Throws std::logic_error for a key registered twice.
    void add(const std::string& name, double* f, double min, double max, std::string doc) const;
    void add(const std::string& name, int* f, int min, int max, std::string doc) const;
    void add(const std::string& name, bool* f, std::string doc) const;
    void add(const std::string& name, std::string* f, std::vector<std::string> allowed, std::string doc) const;
    void add(const std::string& name, Eigen::Vector3d* f, double min, double max, std::string doc) const;
    /// A cross-parameter rule: returns an empty string when satisfied, else the reason.
    void check(std::function<std::string()> rule) const;

   private:
    std::string join(const std::string& name) const { return prefix_.empty() ? name : prefix_ + "." + name; }
    ParamRegistry& reg_;
    std::string prefix_;
  };

  /// The root scope (keys without a prefix).
  Scope root() { return Scope(*this, ""); }

  /// Every parameter, in registration order.
  const std::vector<Entry>& entries() const { return entries_; }
  /// The parameter named `key`, or nullptr.
  const Entry* find(const std::string& key) const;
  /// True when `key` names a section (a prefix of registered keys).
  bool isSection(const std::string& key) const;

  // Setters: throw InputError("<key>: <reason>") for a wrong type or a value out of range.
  void setDouble(const std::string& key, double v);
  void setInt(const std::string& key, long long v);
  void setBool(const std::string& key, bool v);
  void setString(const std::string& key, const std::string& v);
  void setVector3(const std::string& key, const Eigen::Vector3d& v);

  /// Runs every cross-parameter rule; throws InputError with the first failing reason.
  void checkRules() const;

 private:
  Entry& mustFind(const std::string& key, Type expected);
  void addEntry(Entry e);
  std::vector<Entry> entries_;
  std::vector<std::function<std::string()>> rules_;
};

}  // namespace polygmap
