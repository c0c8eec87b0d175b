// The run report (issue 9) end to end: `polygmap climb --report` on stairs_4 DS writes one
// self-contained report.html; headless Chromium (playwright-core, Debian's /usr/bin/chromium)
// loads it offline without a JavaScript error, its 3D canvas is not blank (pixel variance of a
// screenshot) and changes with the time slider, and every number on the page equals run.json.
// The suite report is checked on a committed suite.json (made by `polygmap suite`, see
// fixture_suite/README.md). Screenshots are kept in <build>/tests/report/artifacts/.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

const fs::path kBuild = fs::path(POLYGMAP_BINARY).parent_path();
const fs::path kNodeModules = kBuild / "report" / "npm" / "node_modules";
const fs::path kTemplate = kBuild / "report" / "report_template.html";
const fs::path kArtifacts = kBuild / "tests" / "report" / "artifacts";

int sh(const std::string& cmd, std::string* out = nullptr) {
  const std::string log = ::testing::TempDir() + "/report_test_log_" + std::to_string(::getpid()) + ".txt";
  const int st = std::system((cmd + " > " + log + " 2>" + log + ".err").c_str());
  if (out) {
    std::ifstream in(log), err(log + ".err");
    *out = std::string(std::istreambuf_iterator<char>(in), {}) + std::string(std::istreambuf_iterator<char>(err), {});
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Why the browser check cannot run here ("" when it can).
std::string browserMissing() {
  if (sh("command -v node") != 0) return "node not found";
  if (!fs::exists("/usr/bin/chromium") && !std::getenv("POLYGMAP_CHROMIUM")) return "/usr/bin/chromium not found (scripts/install-deps.sh)";
  if (!fs::exists(kNodeModules / "playwright-core")) return "playwright-core not installed (report_bundle target)";
  return "";
}

/// Runs check_report.cjs; returns its JSON report.
nlohmann::json checkInBrowser(const fs::path& html, const fs::path& truth, const fs::path& shot) {
  std::string out;
  const std::string cmd = "node " + std::string(POLYGMAP_SOURCE_DIR) + "/tests/report/check_report.cjs '" + html.string() + "' '" +
                          truth.string() + "' '" + shot.string() + "' '" + kNodeModules.string() + "'";
  const int rc = sh(cmd, &out);
  EXPECT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out.substr(0, out.find('\n')), nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << out;
  return j.is_discarded() ? nlohmann::json::object() : j;
}

void expectCleanPage(const nlohmann::json& r) {
  EXPECT_EQ(r.value("ready", std::string()), "1") << r.dump();
  EXPECT_TRUE(r["errors"].empty()) << "JavaScript errors: " << r["errors"].dump();
  EXPECT_TRUE(r["requests"].empty()) << "the page asked the network for: " << r["requests"].dump();
  EXPECT_TRUE(r["mismatches"].empty()) << r["mismatches"].dump(1);
}

bool hasKey(const nlohmann::json& r, const std::string& k) {
  for (const auto& x : r["keys"]) if (x == k) return true;
  return false;
}

TEST(ReportCommand, RefusesFolderWithoutRunJson) {
  const fs::path dir = fs::path(::testing::TempDir()) / "report_empty_dir";
  fs::create_directories(dir);
  std::string out;
  // With an existing template (any file) the folder is what is refused.
  const fs::path fake = fs::path(::testing::TempDir()) / "fake_template.html";
  std::ofstream(fake) << "x";
  EXPECT_EQ(sh("POLYGMAP_REPORT_TEMPLATE=" + fake.string() + " " + POLYGMAP_BINARY + " report " + dir.string(), &out), 2) << out;
  EXPECT_NE(out.find("no run.json"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << "one line: " << out;
  EXPECT_EQ(sh(std::string(POLYGMAP_BINARY) + " report /no/such/dir", &out), 2) << out;
}

TEST(ReportCommand, RefusesMissingTemplate) {
  const fs::path dir = fs::path(::testing::TempDir()) / "report_run_dir";
  fs::create_directories(dir);
  std::ofstream(dir / "run.json") << "{}";
  std::string out;
  EXPECT_EQ(sh("POLYGMAP_REPORT_TEMPLATE=/no/such/template.html " + std::string(POLYGMAP_BINARY) + " report " + dir.string(), &out), 2) << out;
  EXPECT_NE(out.find("template"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << "one line: " << out;
  // climb --report refuses before the (expensive) climb.
  EXPECT_EQ(sh("POLYGMAP_REPORT_TEMPLATE=/no/such/template.html " + std::string(POLYGMAP_BINARY) +
                   " climb --scenario stairs_4 --quiet --report --out " + (dir / "c").string(), &out), 2) << out;
  EXPECT_EQ(sh(std::string(POLYGMAP_BINARY) + " climb --scenario stairs_4 --quiet --report", &out), 2) << out;
  EXPECT_NE(out.find("--out"), std::string::npos) << out;
}

TEST(ReportPage, ClimbReportInHeadlessChromium) {
  ASSERT_TRUE(fs::exists(kTemplate)) << kTemplate << " missing: build the report_bundle target";
  const fs::path dir = fs::path(::testing::TempDir()) / "report_climb_stairs4";
  fs::remove_all(dir);
  std::string out;
  // 0 = climbed, 1 = the climb failed: a failed climb gets its report too (this test is about the page).
  const int rc = sh(std::string(POLYGMAP_BINARY) + " climb --scenario stairs_4 --gait DS --quiet --report --out " + dir.string(), &out);
  ASSERT_TRUE(rc == 0 || rc == 1) << "exit " << rc << ": " << out;
  EXPECT_NE(out.find("report: "), std::string::npos) << out;
  const fs::path html = dir / "report.html";
  ASSERT_TRUE(fs::exists(html)) << out;
  for (const char* f : {"scene.json", "footholds.json"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  // Self-contained: no script or style is fetched from anywhere.
  const std::string page = readFile(html);
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  const auto footholds = nlohmann::json::parse(readFile(dir / "footholds.json"));
  const auto run = nlohmann::json::parse(readFile(dir / "run.json"));
  EXPECT_EQ(footholds["steps"].size(), run["metrics"]["steps"].get<size_t>());

  if (const std::string why = browserMissing(); !why.empty()) GTEST_SKIP() << why;
  fs::create_directories(kArtifacts);
  const auto r = checkInBrowser(html, dir / "run.json", kArtifacts / "report_climb_stairs4.png");
  expectCleanPage(r);
  for (const char* k : {"table1.T_s", "table1.steps", "table1.perception_fps", "table1.e_m_mm", "metrics.e_m_mm", "success", "scenario"}) {
    EXPECT_TRUE(hasKey(r, k)) << k << " not on the page";
  }
  EXPECT_GE(r.value("checked", 0), 20);
  // Fig. 4 (x, y, z), Fig. 8 (x, z, error), per-step error, per-frame perception time.
  EXPECT_GE(r.value("plots", 0), 8);
  // The physical robot (climb's default): its ZMP / CoP / CoM, sole forces and joint torques.
  ASSERT_EQ(run["robot"], "physics");
  EXPECT_TRUE(hasKey(r, "physics.max_torque_ratio"));
  EXPECT_GE(r.value("physicsPlots", 0), 3);
  // The perception plot draws frames.csv: one series per stage column (*_ms), labelled by stage:
  // perception's stages and total, and the map update; then the whole cycle stacked by stage.
  ASSERT_TRUE(fs::exists(dir / "frames.csv"));
  ASSERT_TRUE(r.contains("perception") && r["perception"].size() == 2) << r.dump();
  const auto& perc = r["perception"][0];
  EXPECT_EQ(perc["series"].get<int>(), 8) << perc.dump();
  for (const char* stage : {"validity", "diffusion", "normals", "contours", "planes", "world", "total", "map"}) {
    EXPECT_NE(std::find(perc["legend"].begin(), perc["legend"].end(), stage), perc["legend"].end()) << stage << ": " << perc.dump();
  }
  const auto& cycle = r["perception"][1];
  EXPECT_EQ(cycle["series"].get<int>(), 6) << cycle.dump();
  for (const char* stage : {"estimation", "+ self-filter", "+ perception", "+ map", "+ footholds", "+ planning"}) {
    EXPECT_NE(std::find(cycle["legend"].begin(), cycle["legend"].end(), stage), cycle["legend"].end()) << stage << ": " << cycle.dump();
  }
  ASSERT_TRUE(r.contains("canvas")) << r.dump();
  EXPECT_GT(r["canvas"]["w"].get<int>(), 300);
  EXPECT_GT(r["canvas"]["std"].get<double>(), 8.0) << "3D view looks blank: " << r["canvas"].dump();
  EXPECT_GT(r["canvas"]["colours"].get<int>(), 50) << r["canvas"].dump();
  EXPECT_TRUE(r.value("sliderChanged", false)) << "the time slider did not change the 3D view";
  EXPECT_TRUE(fs::exists(kArtifacts / "report_climb_stairs4.png"));
}

TEST(ReportPage, SuiteReportInHeadlessChromium) {
  ASSERT_TRUE(fs::exists(kTemplate)) << kTemplate << " missing: build the report_bundle target";
  const fs::path dir = fs::path(::testing::TempDir()) / "report_suite";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The committed suite.json (fixture_suite/README.md), with markup in a failure reason: the
  // embedded data must not close its <script> element.
  auto suite = nlohmann::json::parse(readFile(fs::path(POLYGMAP_SOURCE_DIR) / "tests/report/fixture_suite/suite.json"));
  ASSERT_FALSE(suite["cases"].empty());
  suite["cases"][0]["success"] = false;
  suite["cases"][0]["reason"] = suite["cases"][0]["reason"].get<std::string>() + " </script><!-- <b>not markup</b>";
  std::ofstream(dir / "suite.json") << suite.dump(1);
  std::string out;
  ASSERT_EQ(sh(std::string(POLYGMAP_BINARY) + " report " + dir.string(), &out), 0) << out;
  if (const std::string why = browserMissing(); !why.empty()) GTEST_SKIP() << why;
  fs::create_directories(kArtifacts);
  const auto r = checkInBrowser(dir / "report.html", dir / "suite.json", kArtifacts / "report_suite.png");
  expectCleanPage(r);
  for (const char* k : {"n", "succeeded", "success_rate_pct", "e_m_mm.p50", "e_m_mm.p90", "e_m_mm.p99", "e_m_mm.max"}) {
    EXPECT_TRUE(hasKey(r, k)) << k << " not on the page";
  }
  // Every failure is listed with its seed.
  for (size_t i = 0; i < suite["cases"].size(); ++i) {
    if (suite["cases"][i]["success"].get<bool>()) continue;
    EXPECT_TRUE(hasKey(r, "cases." + std::to_string(i) + ".seed")) << "failure " << i;
    EXPECT_TRUE(hasKey(r, "cases." + std::to_string(i) + ".reason")) << "failure " << i;
  }
  EXPECT_GE(r.value("plots", 0), 1);
}

}  // namespace
