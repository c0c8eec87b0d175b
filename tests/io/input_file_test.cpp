// Input files: regular files only (a directory, a FIFO, a dangling link are refused with one line
// naming them, without blocking), whole-file reads, and strict YAML (duplicate keys, nesting).
#include "io/input_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "polygmap/core/error.hpp"

namespace polygmap::io {
namespace {

namespace fs = std::filesystem;

struct Tmp {
  fs::path dir = fs::temp_directory_path() / ("polygmap_inputfile_" + std::to_string(::getpid()));
  Tmp() {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Tmp() { fs::remove_all(dir); }
  std::string operator/(const std::string& s) const { return (dir / s).string(); }
};

template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(InputFile, RefusesWhatIsNotARegularFile) {
  Tmp tmp;
  std::ofstream(tmp / "ok.txt") << "hello\n";
  fs::create_directories(tmp / "dir");
  ASSERT_EQ(::mkfifo((tmp / "fifo").c_str(), 0600), 0);
  fs::create_symlink(tmp / "gone", tmp / "dangling");

  EXPECT_EQ(readTextFile(tmp / "ok.txt", "test file"), "hello\n");
  EXPECT_EQ(errorOf([&] { readTextFile(tmp / "dir", "config file"); }), (tmp / "dir") + ": is a directory, not a config file");
  // A FIFO would block the reader until a writer comes: refused without opening it.
  EXPECT_EQ(errorOf([&] { readTextFile(tmp / "fifo", "map file"); }),
            (tmp / "fifo") + ": is not a regular file (a FIFO, socket or device), not a map file");
  EXPECT_EQ(errorOf([&] { readTextFile(tmp / "missing", "map file"); }), (tmp / "missing") + ": cannot open map file (no such file)");

  EXPECT_FALSE(optionalRegularFile(tmp / "missing", "imu file"));
  EXPECT_TRUE(optionalRegularFile(tmp / "ok.txt", "imu file"));
  EXPECT_NE(errorOf([&] { optionalRegularFile(tmp / "dir", "imu file"); }).find("is a directory"), std::string::npos);
  EXPECT_NE(errorOf([&] { optionalRegularFile(tmp / "dangling", "imu file"); }).find("dangling symbolic link"), std::string::npos);
}

TEST(InputFile, YamlDuplicateKeysAreRefusedAtEveryLevel) {
  EXPECT_EQ(errorOf([] { parseYaml("a: 1\nb: 2\na: 3\n", "f.yaml"); }), "f.yaml: duplicate key 'a' (line 3)");
  EXPECT_EQ(errorOf([] { parseYaml("s:\n  x: 1\n  x: 1\n", "f.yaml"); }), "f.yaml: duplicate key 'x' (line 3)");
  EXPECT_EQ(errorOf([] { parseYaml("s: {x: 1, y: [1, {z: 1, z: 2}]}\n", "f.yaml"); }), "f.yaml: duplicate key 'z' (line 1)");
  // The same key in different maps, and values equal to a key, are fine.
  const YAML::Node n = parseYaml("a: {x: a}\nb: {x: b}\nc: [a, a]\n", "f.yaml");
  EXPECT_EQ(n["b"]["x"].as<std::string>(), "b");
  EXPECT_EQ(n["c"].size(), 2u);
  EXPECT_TRUE(parseYaml("", "empty.yaml").IsNull());
}

TEST(InputFile, YamlNestingAndSyntaxErrorsAreOneLine) {
  std::string deep;
  for (int i = 0; i < 5000; ++i) deep += "[";
  const std::string e = errorOf([&] { parseYaml(deep, "deep.yaml"); });
  EXPECT_EQ(e, "deep.yaml: nested deeper than " + std::to_string(kMaxYamlDepth) + " levels (line 1)");
  std::string ok;
  for (int i = 0; i < kMaxYamlDepth; ++i) ok += "[";
  for (int i = 0; i < kMaxYamlDepth; ++i) ok += "]";
  EXPECT_NO_THROW(parseYaml(ok, "ok.yaml"));
  const std::string s = errorOf([] { parseYaml("a: [1, 2\n", "bad.yaml"); });
  EXPECT_EQ(s.rfind("bad.yaml: ", 0), 0u) << s;
  EXPECT_NE(s.find("invalid YAML"), std::string::npos) << s;
  EXPECT_EQ(s.find('\n'), std::string::npos) << s;
}

TEST(InputFile, LoadYamlFileNamesTheFile) {
  Tmp tmp;
  std::ofstream(tmp / "dup.yaml") << "width: 640\nwidth: 320\n";
  EXPECT_EQ(errorOf([&] { loadYamlFile(tmp / "dup.yaml", "camera file"); }), (tmp / "dup.yaml") + ": duplicate key 'width' (line 2)");
  fs::create_directories(tmp / "d.yaml");
  EXPECT_EQ(errorOf([&] { loadYamlFile(tmp / "d.yaml", "scenario file"); }), (tmp / "d.yaml") + ": is a directory, not a scenario file");
}

}  // namespace

TEST(InputFile, YamlMessagesAreOneLineWhateverBytesTheFileHolds) {
  // A NUL (found by tests/io/fuzz: yaml-cpp reported the newline after it as an "unknown escape
  // character", quoting the newline into the message) is named with its line.
  EXPECT_EQ(errorOf([] { parseYaml(std::string("scene:\n  steps: 4\0\n  rise: 0.13\n", 32), "s.yaml"); }),
            "s.yaml: a NUL byte (line 2): not a YAML text file");
  // Every InputError: a control character it quotes (a key with a newline, found by the fuzzer
  // in a scenario's "unknown key") is written as \xNN.
  EXPECT_EQ(std::string(InputError("s.yaml: na\nme: unknown key\t\x7f").what()), "s.yaml: na\\x0ame: unknown key\\x09\\x7f");
  // A control character yaml-cpp quotes is written as \xNN.
  const std::string e = errorOf([] { parseYaml("a: \"x\\\x01y\"\n", "f.yaml"); });
  EXPECT_EQ(e.find('\x01'), std::string::npos) << e;
  EXPECT_NE(e.find("f.yaml: invalid YAML: "), std::string::npos) << e;
  EXPECT_NE(e.find("\\x01"), std::string::npos) << e;
}

}  // namespace polygmap::io
