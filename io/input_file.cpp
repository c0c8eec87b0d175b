// Input files: regular-file checks, whole-file reads, strict YAML and JSON parsing (input_file.hpp).
#include "io/input_file.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "polygmap/core/error.hpp"

namespace polygmap::io {

void requireRegularFile(const std::string& path, const std::string& what) {
  struct stat st {};
  if (path.empty()) throw InputError("empty file name given for " + what);
  if (::stat(path.c_str(), &st) != 0) throw InputError(path + ": cannot open " + what + " (no such file)");
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, not a " + what);
  if (!S_ISREG(st.st_mode)) throw InputError(path + ": is not a regular file (a FIFO, socket or device), not a " + what);
}

bool optionalRegularFile(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    struct stat lst {};
    if (::lstat(path.c_str(), &lst) == 0) throw InputError(path + ": is a dangling symbolic link, not a " + what);
    return false;
  }
  requireRegularFile(path, what);
  return true;
}

std::string readTextFile(const std::string& path, const std::string& what) {
  requireRegularFile(path, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open " + what + " (permission denied?)");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read error in " + what);
  return s.str();
}

void refuseOutputOverInput(const std::string& flag, const std::string& output, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path out = fs::weakly_canonical(fs::absolute(output, ec), ec);
  if (ec) return;  // an unusable path is refused when it is written
  for (const auto& in : inputs) {
    if (in.empty()) continue;
    std::error_code ec2;
    const fs::path p = fs::weakly_canonical(fs::absolute(in, ec2), ec2);
    if (ec2) continue;
    if (out == p) throw InputError(flag + " " + output + ": is the input " + in + " (refusing to overwrite an input)");
    if (fs::is_directory(p, ec2)) {
      const auto rel = out.lexically_relative(p);
      if (!rel.empty() && *rel.begin() != "..") {
        throw InputError(flag + " " + output + ": is inside the input folder " + in + " (refusing to write into an input)");
      }
    }
  }
}

namespace {

/// Streams the YAML events once to check what yaml-cpp's loader accepts silently: a key given
/// twice in one map (the loader keeps one of them) and runaway nesting.
class StrictYamlCheck : public YAML::EventHandler {
 public:
  explicit StrictYamlCheck(std::string source) : source_(std::move(source)) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { node(m, "~"); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { node(m, ""); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string& value) override {
    node(m, value);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(m, "");
    open(m, false);
  }
  void OnSequenceEnd() override { stack_.pop_back(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(m, "");
    open(m, true);
  }
  void OnMapEnd() override { stack_.pop_back(); }

 private:
  struct Level {
    bool is_map = false;
    bool expect_key = true;     ///< maps alternate key, value
    std::set<std::string> keys; ///< scalar keys seen so far
  };

  /// A node starts in the current container: in a map at a key position, its scalar is a key.
  void node(const YAML::Mark& m, const std::string& scalar) {
    if (stack_.empty() || !stack_.back().is_map) return;
    Level& l = stack_.back();
    if (l.expect_key && !scalar.empty() && !l.keys.insert(scalar).second) {
      throw InputError(source_ + ": duplicate key '" + scalar + "' (line " + std::to_string(m.line + 1) + ")");
    }
    l.expect_key = !l.expect_key;
  }
  void open(const YAML::Mark& m, bool is_map) {
    if (static_cast<int>(stack_.size()) >= kMaxYamlDepth) {
      throw InputError(source_ + ": nested deeper than " + std::to_string(kMaxYamlDepth) + " levels (line " +
                       std::to_string(m.line + 1) + ")");
    }
    stack_.push_back({is_map, true, {}});
  }

  std::string source_;
  std::vector<Level> stack_;
};

}  // namespace

YAML::Node parseYaml(const std::string& text, const std::string& source) {
  // yaml-cpp reads a NUL as the end of a token and reports what follows it as an "unknown escape
  // character": a NUL is no part of a YAML text, so say that.
  if (const size_t nul = text.find('\0'); nul != std::string::npos) {
    const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(nul), '\n');
    throw InputError(source + ": a NUL byte (line " + std::to_string(line) + "): not a YAML text file");
  }
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    StrictYamlCheck check(source);
    // The first document only, as YAML::Load reads: calling HandleNextDocument again after a stray
    // token can return true without consuming anything (found by tests/io/fuzz).
    parser.HandleNextDocument(check);
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": invalid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
}

YAML::Node loadYamlFile(const std::string& path, const std::string& what) {
  return parseYaml(readTextFile(path, what), path);
}

nlohmann::json parseJson(const std::string& text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const size_t at = std::min<size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
    const std::string what = e.what();
    const auto p = what.find("parse error");
    throw InputError(source + ":" + std::to_string(line) + ": invalid JSON (" + (p == std::string::npos ? what : what.substr(p)) + ")");
  } catch (const nlohmann::json::exception& e) {  // a number beyond a double's range (out_of_range 406)
    const std::string what = e.what();
    const auto p = what.find("] ");
    throw InputError(source + ": invalid JSON (" + (p == std::string::npos ? what : what.substr(p + 2)).substr(0, 120) + ")");
  }
}

}  // namespace polygmap::io
