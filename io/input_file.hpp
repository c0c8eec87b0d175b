#pragma once
/// @file Reading input files safely: every file a command reads goes through these helpers, so a
/// directory, a FIFO (which would block a reader forever), a device or a missing file is refused
/// with one line naming it, every YAML file follows the same rules (no duplicate keys, a bounded
/// nesting depth) before its content is interpreted, and every JSON file fails the same way.

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <yaml-cpp/yaml.h>

namespace polygmap::io {

/// Deepest nesting of maps and sequences a YAML input may have (the configuration needs 4).
constexpr int kMaxYamlDepth = 32;

/// Throws InputError unless `path` names a regular file (symlinks followed):
/// "<path>: cannot open <what> (no such file)", "<path>: is a directory, not a <what>",
/// "<path>: is not a regular file (a FIFO, socket or device), not a <what>".
/// `what` names what was expected, e.g. "config file".
void requireRegularFile(const std::string& path, const std::string& what);

/// For an optional file: false when nothing is at `path`; true when it is a regular file;
/// InputError (as requireRegularFile) when something else is there.
bool optionalRegularFile(const std::string& path, const std::string& what);

/// The whole content of a regular file (requireRegularFile first); InputError naming the file
/// when it cannot be opened or read.
std::string readTextFile(const std::string& path, const std::string& what);

/// Refuses an output that would overwrite an input: InputError("<flag> <output>: is the input
/// <input> ...") when `output` names the same file as one of `inputs` (after resolving links and
/// "..") or lies inside an input that is a folder.
void refuseOutputOverInput(const std::string& flag, const std::string& output, const std::vector<std::string>& inputs);

/// Parses one YAML document. Refuses, with InputError("<source>: <what> (line N)") as the
/// configuration's messages, a key given twice in one map, nesting deeper than kMaxYamlDepth and
/// malformed YAML ("invalid YAML: ...").
YAML::Node parseYaml(const std::string& text, const std::string& source);

/// readTextFile + parseYaml.
YAML::Node loadYamlFile(const std::string& path, const std::string& what);

/// Parses one JSON document. Malformed JSON is InputError("<source>:<line>: invalid JSON (parse
/// error ...)"); a value the parser cannot hold (a number beyond a double's range) is
/// InputError("<source>: invalid JSON (number overflow ...)"). One line each, never an uncaught
/// nlohmann exception.
nlohmann::json parseJson(const std::string& text, const std::string& source);

}  // namespace polygmap::io
