// `polygmap suite`: randomised staircases (apps/suite.hpp). A local run is --emit, the cases run
// in parallel as child `polygmap climb` processes, then --collect; on a cluster the cases are an
// array job (scripts/slurm/) between the two.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "apps/cli_checks.hpp"
#include "apps/commands.hpp"
#include "apps/report.hpp"
#include "apps/suite.hpp"
#include "polygmap/core/error.hpp"
#include "polygmap/core/worker_pool.hpp"

namespace fs = std::filesystem;

namespace polygmap::apps {
namespace {

/// Exit code of --collect (and of a local suite) while some case has no result.
constexpr int kExitUnfinished = 3;

struct SuiteCmd {
  SuiteParams params{200, 1, "physics", {}, true};
  int jobs = 0;
  std::string out, emit, collect;
  bool report = false;      // also write DIR/report.html
  bool unfinished = false;  // --collect: print only the unfinished cases' indices
};

/// Runs every case of `m` from `dir` (its climb.args, output to its log.txt), `jobs` at a time.
void runCases(const std::string& dir, const SuiteManifest& m, int jobs) {
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  // Each run's perception gets its share of the cores (perception.threads 0 in a case's config
  // would give every parallel run all of them). Local runs only: the case folders stay as
  // emitted, and an array task on a cluster runs with the cores its allocation gives it.
  const int per_run = std::max(1, WorkerPool::hardwareThreads() / std::max(1, jobs));
  const std::string threads_yaml = (fs::absolute(dir) / "perception_threads.yaml").string();
  std::ofstream(threads_yaml) << "perception:\n  threads: " << per_run << "\n";
  std::map<pid_t, int> running;
  size_t next = 0, done = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto launch = [&](const ManifestCase& c) {
    std::vector<std::string> args{exe};
    args.insert(args.end(), c.climb_args.begin(), c.climb_args.end());
    args.insert(args.end(), {"--config", threads_yaml});
    const std::string log = "cases/" + c.id + "/log.txt";
    const pid_t pid = ::fork();
    if (pid == 0) {
      if (::chdir(dir.c_str()) != 0) ::_exit(127);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(exe.c_str(), argv.data());
      ::_exit(127);
    }
    if (pid < 0) throw std::runtime_error("suite: fork failed");
    running[pid] = c.index;
  };
  const size_t n = m.cases.size();
  while (done < n) {
    while (running.size() < static_cast<size_t>(jobs) && next < n) launch(m.cases[next++]);
    int status = 0;
    const pid_t pid = ::wait(&status);
    if (pid <= 0) break;
    running.erase(pid);
    ++done;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int w = 30, f = static_cast<int>(w * done / n);
    std::fprintf(stderr, "\r[%s%s] %zu/%zu  %.0f s", std::string(f, '#').c_str(), std::string(w - f, '.').c_str(), done, n, wall);
    std::fflush(stderr);
  }
  std::fprintf(stderr, "\n");
}

/// The summary of whatever cases of DIR have finished: the terminal summary, suite.json and
/// (with `report`) report.html. 0: every case succeeded, 1: some failed, kExitUnfinished: some
/// have no result (missing or broken).
int collectSuite(const std::string& dir, bool report, bool unfinished_only) {
  const SuiteManifest m = readSuite(dir);
  std::vector<SuiteCaseInfo> infos;
  for (const auto& c : m.cases) {
    const CaseOutcome o = readCaseOutcome(dir, m, c);
    static const char* kStates[] = {"finished", "missing", "broken"};
    const std::string cdir = (fs::path(dir) / "cases" / c.id).string();
    infos.push_back({c.index, c.seed, c.gait, c.desc, cdir + "/scenario.yaml", kStates[static_cast<int>(o.state)], o.run, o.problem});
  }
  std::string unfinished;
  for (const auto& i : infos) {
    if (i.state != "finished") unfinished += (unfinished.empty() ? "" : ",") + std::to_string(i.index);
  }
  if (unfinished_only) {
    std::printf("%s\n", unfinished.c_str());
    return 0;
  }
  const nlohmann::json s = writeSuiteJson(dir, m.params.n, m.params.seed, m.params.robot, infos);
  const int n = m.params.n, ok = s["succeeded"].get<int>();
  std::printf("suite: %d/%d succeeded (%.1f%%), %s robot, seed %d, results in %s\n", ok, n, s["success_rate_pct"].get<double>(),
              m.params.robot.c_str(), m.params.seed, dir.c_str());
  std::map<std::string, int> by_class;
  for (const auto& e : s["cases"]) {
    if (!e["success"].get<bool>()) ++by_class[e["failure_class"].get<std::string>()];
  }
  if (!by_class.empty()) {
    std::printf("failures by class:");
    for (const auto& [cls, count] : by_class) std::printf("  %s %d", cls.c_str(), count);
    std::printf("\n");
  }
  const auto& em = s["e_m_mm"];
  const auto& hz = s["perception_hz"];
  std::printf("e_m (mm): p50 %.1f  p90 %.1f  p99 %.1f  max %.1f;  perception (frames per sim s): p50 %.1f  min %.1f\n",
              em["p50"].get<double>(), em["p90"].get<double>(), em["p99"].get<double>(), em["max"].get<double>(),
              hz["p50"].get<double>(), hz["min"].get<double>());
  for (size_t k = 0; k < infos.size(); ++k) {
    const auto& i = infos[k];
    const auto& e = s["cases"][k];
    const std::string who = "case " + std::to_string(i.index) + " seed " + std::to_string(i.seed) + " [" + i.desc + "]";
    if (i.state == "finished" && !e["success"].get<bool>()) {
      const std::string cdir = (fs::path(dir) / "cases" / caseId(i.index)).string();
      std::printf("FAIL %s %s: %s  (rerun: polygmap climb --scenario %s/scenario.yaml --config %s/config.yaml --gait %s --robot %s)\n",
                  who.c_str(), e["failure_class"].get<std::string>().c_str(), e["reason"].get<std::string>().c_str(), cdir.c_str(),
                  cdir.c_str(), i.gait.c_str(), m.params.robot.c_str());
    }
  }
  int missing = 0;
  for (const auto& i : infos) {
    if (i.state == "finished") continue;
    ++missing;
    std::printf("%s case %d seed %d [%s]: %s\n", i.state == "missing" ? "MISSING" : "BROKEN", i.index, i.seed, i.desc.c_str(),
                i.problem.c_str());
  }
  if (missing > 0) std::printf("unfinished: %d of %d cases have no result: %s\n", missing, n, unfinished.c_str());
  if (report) std::printf("report: %s\n", writeReport(dir).c_str());
  if (missing > 0) return kExitUnfinished;
  return ok == n ? 0 : 1;
}

int suite(const SuiteCmd& o) {
  if (o.params.n < 1) throw InputError("--n: must be >= 1");
  if (o.report) checkReportTemplate();
  if (!o.collect.empty()) return collectSuite(o.collect, o.report, o.unfinished);
  if (!o.emit.empty()) {
    SuiteParams p = o.params;
    p.local = false;
    const SuiteManifest m = emitSuite(o.emit, p);
    std::printf("suite: %d cases (%s robot, seed %d) emitted in %s; run each as `polygmap $(cat cases/NNNN/climb.args)` "
                "from there (scripts/slurm/suite.sbatch: --array=0-%d), then --collect\n",
                p.n, p.robot.c_str(), p.seed, o.emit.c_str(), p.n - 1);
    return 0;
  }
  const int jobs = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
  const std::string dir =
      o.out.empty() ? (fs::temp_directory_path() / ("polygmap_suite_" + std::to_string(::getpid()))).string() : o.out;
  // A folder of an earlier local run is replaced; one emitted for a cluster is never touched.
  const fs::path manifest = fs::path(dir) / "manifest.json";
  if (fs::exists(manifest)) {
    if (!isLocalSuite(dir)) {
      throw InputError(manifest.string() + ": a suite emitted with --emit is there (collect it with --collect, or choose another --out)");
    }
    for (const char* f : {"manifest.json", "suite.json", "report.html"}) fs::remove(fs::path(dir) / f);
    fs::remove_all(fs::path(dir) / "cases");
  }
  fs::create_directories(dir);
  const SuiteManifest m = emitSuite(dir, o.params);
  std::fprintf(stderr, "suite: %d cases, %s robot, seed %d, %d jobs, in %s\n", o.params.n, o.params.robot.c_str(), o.params.seed,
               jobs, dir.c_str());
  runCases(dir, m, jobs);
  return collectSuite(dir, o.report, false);
}

}  // namespace

void addSuiteCommand(CLI::App& app) {
  auto* o = new SuiteCmd();
  auto* cmd = app.add_subcommand("suite", "Randomised staircases in parallel: success rate, e_m percentiles, failures");
  auto* robot = cmd->add_option("--robot", o->params.robot, "physics (default) or kinematic, as climb --robot")
                    ->check(CLI::IsMember({"kinematic", "physics"}));
  auto* n = cmd->add_option("--n", o->params.n, "number of runs, in [1, 100000] (default 200)")->check(integerIn(1, 100000));
  // Case i's seed is seed * 100003 + i: 20000 keeps it inside an int.
  auto* seed = cmd->add_option("--seed", o->params.seed, "suite seed, in [0, 20000] (each case's seed derives from it)")
                   ->check(integerIn(0, 20000));
  auto* jobs = cmd->add_option("--jobs", o->jobs, "parallel runs, in [0, 256] (default and 0: all cores)")->check(integerIn(0, 256));
  auto* out = cmd->add_option("--out", o->out, "folder for the cases (default: a temporary folder)");
  auto* config = cmd->add_option("--config", o->params.config_files, "YAML file(s) applied to every run");
  auto* report = cmd->add_flag("--report", o->report, "also write OUT/report.html (success rate, e_m percentiles, failures with seeds)");
  auto* emit = cmd->add_option("--emit", o->emit,
                               "only write the cases into DIR (DIR/cases/NNNN, DIR/manifest.json) to run elsewhere, e.g. as a "
                               "Slurm array job (scripts/slurm/README.md)");
  auto* collect = cmd->add_option("--collect", o->collect,
                                  "summarise the finished cases of an emitted DIR (suite.json; exit 3 while cases have no result)");
  auto* unfinished = cmd->add_flag("--unfinished", o->unfinished,
                                   "with --collect: print only the indices of the cases without a result (\"3,7\"), for a resubmission");
  emit->excludes(jobs)->excludes(out)->excludes(report)->excludes(collect);
  for (auto* opt : {robot, n, seed, jobs, out, config}) collect->excludes(opt);
  unfinished->needs(collect);
  cmd->callback([o] {
    const int rc = suite(*o);
    if (rc != 0) std::exit(rc);
  });
}

}  // namespace polygmap::apps
