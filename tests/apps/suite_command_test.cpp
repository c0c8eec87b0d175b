// End-to-end tests of `polygmap suite --emit / --collect` and of the climb's result files,
// through the built binary (kinematic cases: ~5-10 s each on the 2-core machine). The Slurm array
// job and the comparison with a local suite are tests/slurm/suite_on_slurm_test.sh.
#include <gtest/gtest.h>

#include "../command_runner.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using polygmap::test_util::CommandResult;
using polygmap::test_util::slurp;

namespace {

class SuiteCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    tmp_ = fs::temp_directory_path() / ("polygmap_suitecmd_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(tmp_);
    fs::create_directories(tmp_ / "io");
    suite_ = (tmp_ / "suite").string();
  }
  void TearDown() override { fs::remove_all(tmp_); }

  CommandResult run(const std::string& args) { return polygmap::test_util::runPolygmap(args, tmp_ / "io"); }
  /// Runs case `id` of the suite as the documentation says: `polygmap $(cat cases/NNNN/climb.args)`
  /// from the suite folder; returns its exit code.
  int runCase(const std::string& id) {
    const std::string cmd = "cd '" + suite_ + "' && '" + POLYGMAP_BINARY + "' $(cat cases/" + id + "/climb.args) > cases/" + id +
                            "/log.txt 2>&1";
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  nlohmann::json manifest() { return nlohmann::json::parse(slurp(suite_ + "/manifest.json")); }
  std::string version() {
    const auto r = run("--version");
    std::string v = r.out;
    while (!v.empty() && v.back() == '\n') v.pop_back();
    return v;
  }

  fs::path tmp_;
  std::string suite_;
};

size_t lines(const std::string& s) {
  size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

void write(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << text;
}

TEST_F(SuiteCommand, VersionNamesTheProjectVersionAndCommit) {
  const auto r = run("--version");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("0.1.0", 0), 0u) << r.out;
  EXPECT_EQ(lines(r.out), 1u) << r.out;
}

TEST_F(SuiteCommand, EmitWritesSelfContainedCasesAndAManifest) {
  const std::string user = (tmp_ / "user.yaml").string();
  write(user, "loop:\n  landing_sigma: 0.0013\n");
  const auto r = run("suite --emit '" + suite_ + "' --n 3 --seed 7 --robot kinematic --config '" + user + "'");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("3 cases"), std::string::npos) << r.out;

  const auto m = manifest();
  EXPECT_EQ(m["format"], "polygmap-suite");
  EXPECT_EQ(m["polygmap_version"], version());
  EXPECT_EQ(m["n"], 3);
  EXPECT_EQ(m["seed"], 7);
  EXPECT_EQ(m["robot"], "kinematic");
  EXPECT_FALSE(m["local"].get<bool>());
  ASSERT_EQ(m["cases"].size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const auto& c = m["cases"][i];
    const std::string id = "000" + std::to_string(i), dir = suite_ + "/cases/" + id;
    EXPECT_EQ(c["id"], id);
    EXPECT_EQ(c["dir"], "cases/" + id);
    const std::string gait = c["gait"];
    EXPECT_TRUE(gait == "DS" || gait == "SS") << gait;
    // climb.args: the ordinary climb, relative to the suite folder, the result in cases/NNNN/run.
    EXPECT_EQ(slurp(dir + "/climb.args"), "climb --scenario cases/" + id + "/scenario.yaml --config cases/" + id +
                                              "/config.yaml --gait " + gait + " --robot kinematic --out cases/" + id +
                                              "/run --quiet --no-report\n");
    EXPECT_NE(slurp(dir + "/scenario.yaml").find("name: suite_" + std::to_string(i)), std::string::npos);
    // config.yaml: every key (the suite's --config and the gait in it), and it loads.
    const std::string cfg = slurp(dir + "/config.yaml");
    EXPECT_NE(cfg.find("loop.landing_sigma: 0.0013"), std::string::npos);
    EXPECT_NE(cfg.find("planning.gait: \"" + gait + "\""), std::string::npos);
    EXPECT_NE(cfg.find("sim.camera.rate_hz: 30"), std::string::npos);
    const auto shown = run("config --config '" + dir + "/config.yaml'");
    EXPECT_EQ(shown.code, 0) << shown.err;
    EXPECT_NE(shown.out.find("loop.landing_sigma: 0.0013"), std::string::npos);
    EXPECT_FALSE(fs::exists(dir + "/run"));
  }
  // Cases are a function of the seed: another seed, other staircases.
  const auto other = run("suite --emit '" + (tmp_ / "other").string() + "' --n 1 --seed 8 --robot kinematic");
  ASSERT_EQ(other.code, 0) << other.err;
  EXPECT_NE(slurp((tmp_ / "other/cases/0000/scenario.yaml").string()), slurp(suite_ + "/cases/0000/scenario.yaml"));

  // A folder that holds a suite is never emitted over.
  const auto again = run("suite --emit '" + suite_ + "' --n 2 --seed 9");
  EXPECT_EQ(again.code, 2);
  EXPECT_EQ(lines(again.err), 1u) << again.err;
  EXPECT_NE(again.err.find(suite_ + "/manifest.json: a suite is already emitted here"), std::string::npos) << again.err;
  EXPECT_EQ(manifest()["seed"], 7);
  // A bad config file is refused before anything is written.
  write((tmp_ / "bad.yaml").string(), "loop: {landing_sigma: -1}\n");
  const auto bad = run("suite --emit '" + (tmp_ / "fresh").string() + "' --n 2 --config '" + (tmp_ / "bad.yaml").string() + "'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("bad.yaml"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(tmp_ / "fresh/manifest.json"));
  EXPECT_FALSE(fs::exists(tmp_ / "fresh/cases"));
}

TEST_F(SuiteCommand, CollectNamesMissingAndBrokenCasesAndNeverCountsThemAsSuccesses) {
  ASSERT_EQ(run("suite --emit '" + suite_ + "' --n 5 --seed 7 --robot kinematic").code, 0);
  const int rc0 = runCase("0000");
  ASSERT_TRUE(rc0 == 0 || rc0 == 1) << slurp(suite_ + "/cases/0000/log.txt");
  const std::string good = slurp(suite_ + "/cases/0000/run/run.json");
  const auto j0 = nlohmann::json::parse(good);
  EXPECT_EQ(j0["polygmap_version"], version());
  const bool ok0 = j0["success"].get<bool>();
  // The climb's files are complete under their names: no temporary file is left behind.
  for (const auto& e : fs::directory_iterator(suite_ + "/cases/0000/run")) {
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
  }

  // Half finished: exactly the four cases without a result are named, exit 3.
  auto r = run("suite --collect '" + suite_ + "'");
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  for (int i = 1; i < 5; ++i) EXPECT_NE(r.out.find("MISSING case " + std::to_string(i) + " seed"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("MISSING case 0 "), std::string::npos) << r.out;  // finished
  EXPECT_NE(r.out.find("unfinished: 4 of 5 cases have no result: 1,2,3,4\n"), std::string::npos) << r.out;

  // A climb that ran out of steps or time is classed "no progress".
  for (const char* why : {"no progress: 80 steps without reaching the goal", "time limit reached"}) {
    auto failed = j0;
    failed["success"] = false;
    failed["reason"] = why;
    write(suite_ + "/cases/0000/run/run.json", failed.dump());
    run("suite --collect '" + suite_ + "'");
    const auto sj = nlohmann::json::parse(slurp(suite_ + "/suite.json"));
    EXPECT_EQ(sj["cases"][0]["failure_class"], "no progress") << why;
  }
  write(suite_ + "/cases/0000/run/run.json", good);
  EXPECT_NE(r.out.find("suite: " + std::string(ok0 ? "1" : "0") + "/5 succeeded"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cases/0001/run/run.json: no result (not run: no log.txt)"), std::string::npos) << r.out;
  EXPECT_EQ(run("suite --collect '" + suite_ + "' --unfinished").out, "1,2,3,4\n");
  auto s = nlohmann::json::parse(slurp(suite_ + "/suite.json"));
  EXPECT_EQ(s["unfinished"], nlohmann::json({1, 2, 3, 4}));
  EXPECT_EQ(s["cases"][1]["state"], "missing");
  EXPECT_FALSE(s["cases"][1]["success"].get<bool>());

  // Broken results: a truncated run.json, one without its fields, another version's, another
  // case's. Each is named, none counts as a success.
  write(suite_ + "/cases/0001/run/run.json", good.substr(0, good.size() / 2));
  auto other = j0;
  other.erase("success");
  write(suite_ + "/cases/0002/run/run.json", other.dump());
  other = j0;
  other["polygmap_version"] = "0.0.9+0123456789ab";
  write(suite_ + "/cases/0003/run/run.json", other.dump());
  write(suite_ + "/cases/0004/run/run.json", good);  // case 0's result in case 4's folder
  r = run("suite --collect '" + suite_ + "'");
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("BROKEN case 1 seed 700022 ["), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cases/0001/run/run.json: truncated or corrupt, not valid JSON"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cases/0002/run/run.json: truncated or corrupt, lacks success"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cases/0003/run/run.json: written by polygmap 0.0.9+0123456789ab"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cases/0004/run/run.json: the result of another run (scenario suite_0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("failures by class:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("broken result 4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("suite: " + std::string(ok0 ? "1" : "0") + "/5 succeeded"), std::string::npos) << r.out;
  EXPECT_EQ(run("suite --collect '" + suite_ + "' --unfinished").out, "1,2,3,4\n");
  s = nlohmann::json::parse(slurp(suite_ + "/suite.json"));
  EXPECT_EQ(s["succeeded"], ok0 ? 1 : 0);
  for (int i = 1; i < 5; ++i) {
    EXPECT_EQ(s["cases"][i]["state"], "broken") << i;
    EXPECT_EQ(s["cases"][i]["failure_class"], "broken result") << i;
  }

  // A climb killed midway leaves no result, not even the earlier one its folder held.
  const std::string rj = suite_ + "/cases/0001/run/run.json";
  write(rj, good);
  const std::string kill = "cd '" + suite_ + "' && ('" + POLYGMAP_BINARY +
                           "' $(cat cases/0001/climb.args) > cases/0001/log.txt 2>&1 & pid=$!; sleep 2; kill -9 $pid; wait $pid 2> /dev/null)";
  (void)std::system(kill.c_str());
  EXPECT_FALSE(fs::exists(rj)) << "the killed climb left a run.json";
  r = run("suite --collect '" + suite_ + "'");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.out.find("MISSING case 1 seed 700022"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cases/0001/run/run.json: no result (log.txt is empty: killed, or still running)"), std::string::npos) << r.out;

  // The case run again completes it.
  const int rc1 = runCase("0001");
  EXPECT_TRUE(rc1 == 0 || rc1 == 1) << slurp(suite_ + "/cases/0001/log.txt");
  EXPECT_EQ(run("suite --collect '" + suite_ + "' --unfinished").out, "2,3,4\n");
}

TEST_F(SuiteCommand, BadInputIsOneLineNamingTheFileAndExitTwo) {
  ASSERT_EQ(run("suite --emit '" + suite_ + "' --n 2 --seed 7 --robot kinematic").code, 0);
  const std::string mf = suite_ + "/manifest.json", original = slurp(mf);
  auto expectBad = [&](const std::string& args, const std::string& what) {
    const auto r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << "expected '" << what << "' in: " << r.err;
    EXPECT_FALSE(fs::exists(suite_ + "/suite.json")) << args;
  };
  const std::string collect = "suite --collect '" + suite_ + "'";

  // A manifest from another version of polygmap.
  auto m = nlohmann::json::parse(original);
  m["polygmap_version"] = "0.0.9+0123456789ab";
  write(mf, m.dump(1));
  expectBad(collect, mf + ": emitted by polygmap 0.0.9+0123456789ab, this is polygmap ");
  // A manifest cut short, one whose case differs from what its seed makes, another file format.
  write(mf, original.substr(0, original.size() / 3));
  expectBad(collect, mf + ": not valid JSON");
  m = nlohmann::json::parse(original);
  m["cases"][1]["desc"] = "a gentler staircase";
  write(mf, m.dump(1));
  expectBad(collect, mf + ": case 1 is not the case seed 7 makes");
  write(mf, "{\"format\": \"something else\"}");
  expectBad(collect, mf + ": not a polygmap suite manifest");
  write(mf, original);
  // A case folder edited by hand; a missing scenario.
  const std::string cfg = suite_ + "/cases/0001/config.yaml", cfg_text = slurp(cfg);
  write(cfg, cfg_text + "loop.landing_sigma: 0.002\n");
  expectBad(collect, cfg + ": changed since it was emitted");
  write(cfg, cfg_text);
  const std::string sc = suite_ + "/cases/0000/scenario.yaml", sc_text = slurp(sc);
  fs::remove(sc);
  expectBad(collect, sc + ": missing");
  const auto climb = run("climb --scenario '" + sc + "' --robot kinematic --quiet --no-report");
  EXPECT_EQ(climb.code, 2);
  EXPECT_NE(climb.err.find(sc), std::string::npos) << climb.err;
  write(sc, sc_text);
  EXPECT_EQ(run(collect).code, 3);  // intact again: both cases merely missing
  fs::remove(suite_ + "/suite.json");

  // Not a suite folder; options that contradict the manifest or each other.
  expectBad("suite --collect '" + (tmp_ / "nothing").string() + "'", (tmp_ / "nothing/manifest.json").string() + ": cannot read");
  expectBad(collect + " --n 5", "--n");
  expectBad("suite --unfinished --n 2", "--unfinished");
  expectBad("suite --emit '" + (tmp_ / "x").string() + "' --jobs 2", "--jobs");
  // A local suite never replaces a folder emitted for a cluster (it may hold the cluster's results).
  expectBad("suite --n 1 --robot kinematic --out '" + suite_ + "'", mf + ": a suite emitted with --emit is there");
  EXPECT_EQ(slurp(mf), original);
  // Emitting over a cases/ folder of unknown origin is refused too.
  fs::create_directories(tmp_ / "stale/cases/0000/run");
  expectBad("suite --emit '" + (tmp_ / "stale").string() + "' --n 1", (tmp_ / "stale/cases").string() + ": exists");
}

TEST_F(SuiteCommand, LocalSuiteReplacesItsOwnEarlierFolder) {
  const std::string out = (tmp_ / "local").string();
  auto r = run("suite --n 1 --seed 7 --robot kinematic --jobs 1 --out '" + out + "'");
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.out << r.err;
  EXPECT_NE(r.out.find("suite: "), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/cases/0000/run/run.json"));
  const auto m = nlohmann::json::parse(slurp(out + "/manifest.json"));
  EXPECT_TRUE(m["local"].get<bool>());
  // The same folder, another seed: the earlier cases are gone, the new one ran; collecting the
  // folder again gives the same summary.
  fs::create_directories(out + "/cases/0005");
  r = run("suite --n 1 --seed 8 --robot kinematic --jobs 1 --out '" + out + "'");
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.out << r.err;
  EXPECT_FALSE(fs::exists(out + "/cases/0005"));
  EXPECT_EQ(nlohmann::json::parse(slurp(out + "/manifest.json"))["seed"], 8);
  const auto again = run("suite --collect '" + out + "'");
  EXPECT_EQ(again.code, r.code);
  EXPECT_EQ(again.out, r.out);
}

}  // namespace
