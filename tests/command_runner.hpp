// Shared by the end-to-end command tests: runs the built `polygmap` binary (POLYGMAP_BINARY)
// with shell-quoted arguments and captures its exit code, stdout and stderr through files in a
// scratch folder, so a test can check what a user would see.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace polygmap::test_util {

/// A whole text file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A fresh scratch folder for one test, `<tmp>/polygmap_<prefix>_<pid>_<test name>`, removed with
/// everything in it when the test ends; `tmp / "name"` is a path inside it.
struct ScratchDir {
  std::filesystem::path dir;
  explicit ScratchDir(const std::string& prefix) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = std::filesystem::temp_directory_path() /
          ("polygmap_" + prefix + "_" + std::to_string(::getpid()) + "_" + (info ? info->name() : "global"));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~ScratchDir() { std::filesystem::remove_all(dir); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string operator/(const std::string& s) const { return (dir / s).string(); }
};

/// What one command run gave: the exit code (128 + signal when killed), stdout and stderr.
struct CommandResult {
  int code = -1;
  std::string out, err;
};

/// Runs `polygmap <args>` (args already shell-quoted); stdout/stderr go through files in `dir`.
inline CommandResult runPolygmap(const std::string& args, const std::filesystem::path& dir) {
  const std::string out = (dir / "stdout.txt").string(), err = (dir / "stderr.txt").string();
  const std::string cmd = std::string("'") + POLYGMAP_BINARY + "' " + args + " > '" + out + "' 2> '" + err + "'";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(out), slurp(err)};
}

/// As runPolygmap, killed after `seconds` (a hang is then exit code 124, not a stuck test).
inline CommandResult runPolygmapFor(int seconds, const std::string& args, const std::filesystem::path& dir) {
  const std::string out = (dir / "stdout.txt").string(), err = (dir / "stderr.txt").string();
  const std::string cmd = "timeout -k 5 " + std::to_string(seconds) + " '" + POLYGMAP_BINARY + "' " + args + " > '" + out +
                          "' 2> '" + err + "' < /dev/null";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(out), slurp(err)};
}

}  // namespace polygmap::test_util
