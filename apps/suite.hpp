#pragma once
/// @file The randomised scenario suite as a folder of self-contained cases (issue 33), so that it
/// runs the same on this machine (`polygmap suite`) and on a cluster (`--emit`, an array job,
/// `--collect`):
///
///     DIR/manifest.json              the suite: format, polygmap version, n, seed, robot, cases
///     DIR/cases/NNNN/scenario.yaml   the case's staircase, start, seed and sensor noise
///     DIR/cases/NNNN/config.yaml     the whole config the case runs with (exactConfigYaml)
///     DIR/cases/NNNN/climb.args      the `polygmap climb` arguments, one line, relative to DIR
///     DIR/cases/NNNN/log.txt         what the climb printed (written by whoever runs it)
///     DIR/cases/NNNN/run/            the climb's --out folder; run/run.json is the result
///
/// A case is run from DIR as `polygmap $(cat cases/NNNN/climb.args)`, i.e. `polygmap climb
/// --scenario cases/NNNN/scenario.yaml --config cases/NNNN/config.yaml --gait G --robot R --out
/// cases/NNNN/run --quiet --no-report`. NNNN is the case index, zero-padded to 4 digits (wider
/// beyond 9999: printf's %04d), the same as a Slurm array task id padded by `%4a`.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace polygmap::apps {

/// One randomised staircase of the suite.
struct SuiteCase {
  int index = 0;
  int seed = 0;           ///< the case's own seed (derived from the suite's seed and index)
  std::string gait;       ///< DS or SS
  std::string yaml;       ///< scenario.yaml
  std::string desc;       ///< one line: rise, run, width, nosing, spiral, ..., gait
};

/// Case `i` of the suite of seed `base_seed`: a deterministic function of the two.
SuiteCase makeCase(int base_seed, int i);

/// The class of a failed run from its run.json: fall, refused plan, missed or short step, edge
/// contact, estimator divergence (a tread planned off its true height), or other.
std::string failureClass(const nlohmann::json& run);

/// "0003": the case folder's name (printf %04d).
std::string caseId(int index);

/// What a suite is made from.
struct SuiteParams {
  int n = 0;
  int seed = 1;
  std::string robot;                      ///< physics or kinematic
  std::vector<std::string> config_files;  ///< applied after each case's scenario
  bool local = false;  ///< made by a local `polygmap suite` run (which may replace the folder)
};

/// One case as the manifest lists it.
struct ManifestCase {
  int index = 0, seed = 0;
  std::string id, gait, desc;
  std::vector<std::string> climb_args;  ///< climb.args, split on spaces
};

/// DIR/manifest.json.
struct SuiteManifest {
  SuiteParams params;
  std::string version;  ///< the polygmap version that emitted it
  std::vector<ManifestCase> cases;
};

/// Writes every case folder and, last, DIR/manifest.json (see the file comment). Refuses
/// (InputError, one line naming the file) a folder that already holds a manifest or a cases/
/// folder, and config files that do not load.
SuiteManifest emitSuite(const std::string& dir, const SuiteParams& params);

/// Reads DIR/manifest.json and checks that this binary emitted it (same version and format), that
/// its cases are the ones its seed makes, and that every case folder holds the files it lists,
/// unchanged since they were written. Throws InputError naming the file otherwise.
SuiteManifest readSuite(const std::string& dir);

/// Whether DIR/manifest.json is there and says a local `polygmap suite` run made it (a local run
/// may replace such a folder; one emitted for a cluster holds results it must not delete).
/// Throws InputError naming the manifest when it is there but unreadable.
bool isLocalSuite(const std::string& dir);

/// What a case folder holds.
struct CaseOutcome {
  enum class State { finished, missing, broken } state = State::missing;
  nlohmann::json run;   ///< finished: its run.json
  std::string problem;  ///< missing / broken: why, naming the file ("cases/0003/run/run.json: ...")
};

/// The result of case `c`: finished when run/run.json is complete JSON with the fields the
/// summary needs, written by this suite's polygmap version for this case; missing when there is
/// no run.json; broken otherwise (truncated, corrupt, another version's or another case's).
CaseOutcome readCaseOutcome(const std::string& dir, const SuiteManifest& m, const ManifestCase& c);

}  // namespace polygmap::apps
