#include <gtest/gtest.h>

#include "../command_runner.hpp"

#include <filesystem>
#include <functional>

#include "io/atomic_file.hpp"
#include "polygmap/core/error.hpp"

namespace fs = std::filesystem;
using polygmap::test_util::slurp;

namespace {

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("polygmap_atomic_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

size_t filesIn(const fs::path& d) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  return n;
}

TEST(AtomicFile, WritesAndReplacesLeavingNoTemporaryFile) {
  const fs::path d = freshDir("write");
  const std::string p = (d / "run.json").string();
  polygmap::writeFileAtomic(p, "{\"a\": 1}\n");
  EXPECT_EQ(slurp(p), "{\"a\": 1}\n");
  const std::string big(3 << 20, 'x');  // several write() calls
  polygmap::writeFileAtomic(p, big);
  EXPECT_EQ(slurp(p), big);
  polygmap::writeFileAtomic(p, "");
  EXPECT_TRUE(fs::exists(p));
  EXPECT_EQ(fs::file_size(p), 0u);
  EXPECT_EQ(filesIn(d), 1u);  // no .partial.<pid> left beside it
  fs::remove_all(d);
}

TEST(AtomicFile, FailureNamesThePathAndLeavesTheOldFile) {
  const fs::path d = freshDir("fail");
  try {
    polygmap::writeFileAtomic((d / "no_such_dir" / "run.json").string(), "x");
    FAIL() << "no error";
  } catch (const polygmap::InputError& e) {
    EXPECT_NE(std::string(e.what()).find((d / "no_such_dir" / "run.json").string() + ": cannot write"), std::string::npos)
        << e.what();
  }
  // The target is a folder: the rename fails, the temporary file is removed, the folder stays.
  fs::create_directories(d / "taken");
  fs::create_directories(d / "taken" / "inside");
  EXPECT_THROW(polygmap::writeFileAtomic((d / "taken").string(), "x"), polygmap::InputError);
  EXPECT_TRUE(fs::is_directory(d / "taken"));
  EXPECT_EQ(filesIn(d), 1u);
  fs::remove_all(d);
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const polygmap::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(OutputFolder, CreatesTheFolderAndRefusesWhatCouldNotBeWrittenLater) {
  const fs::path d = freshDir("prepare");
  const std::string out = (d / "a" / "b").string();
  polygmap::prepareOutputFolder(out, {"map.json", "footholds.json"});
  EXPECT_TRUE(fs::is_directory(out));
  EXPECT_EQ(filesIn(out), 0u);  // the write probe is removed
  // An existing regular file is fine (it is replaced at the end); a folder in its place is not.
  polygmap::writeFileAtomic(out + "/map.json", "{}");
  EXPECT_EQ(errorOf([&] { polygmap::prepareOutputFolder(out, {"map.json"}); }), "");
  fs::create_directories(out + "/footholds.json");
  EXPECT_EQ(errorOf([&] { polygmap::prepareOutputFolder(out, {"map.json", "footholds.json"}); }),
            out + "/footholds.json: is a folder, not a file");
  // --out naming a file, or a folder under a file.
  EXPECT_EQ(errorOf([&] { polygmap::prepareOutputFolder(out + "/map.json", {}); }).rfind(out + "/map.json: ", 0), 0u);
  EXPECT_NE(errorOf([&] { polygmap::prepareOutputFolder(out + "/map.json/x", {}); }).find("cannot create the output folder"),
            std::string::npos);
  EXPECT_EQ(slurp(out + "/map.json"), "{}");  // nothing already written is lost
  fs::remove_all(d);
}

}  // namespace
