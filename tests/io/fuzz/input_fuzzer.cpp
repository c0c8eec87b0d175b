// libFuzzer target over the input readers: arbitrary bytes become one input file — a YAML
// document (the strict parser every YAML input goes through), camera.yaml, one text/CSV/JSON file
// of a dataset (depth.txt, groundtruth.txt, base_groundtruth.txt, treads.json, imu.csv,
// joints.csv, contacts.csv, lio.csv), a map JSON as `plan` reads it, a scenario YAML or the MJCF
// scene it names (loaded and built into the scene as `climb` does), or one JSON file of a run
// or suite folder as `report` reads it (run.json, suite.json, map.json, scene.json,
// footholds.json). The first byte picks the reader, the second the file. A reader must either
// return or throw InputError with a one-line message; anything else (another exception, a crash,
// a sanitizer report, a multi-line message) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/report.hpp"
#include "io/dataset.hpp"
#include "io/input_file.hpp"
#include "io/plan_json.hpp"
#include "polygmap/core/error.hpp"
#include "sim/scenario.hpp"

using namespace polygmap;
namespace fs = std::filesystem;

namespace {

const fs::path& scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("polygmap_input_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(d / "ds");
    return d;
  }();
  return dir;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary | std::ios::trunc) << text; }

const char* const kDatasetFiles[] = {"depth.txt", "groundtruth.txt", "base_groundtruth.txt", "treads.json",
                                     "imu.csv",   "joints.csv",      "contacts.csv",         "lio.csv"};

const char* const kRunFiles[] = {"run.json", "suite.json", "map.json", "scene.json", "footholds.json"};

// A run folder as `climb` leaves it (run.json, a map and the CSVs), one of its JSON files replaced.
void runFolder(const fs::path& dir, int file, const std::string& text) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  write(dir / "run.json", R"({"scenario": "stairs_4", "success": true, "metrics": {"steps": 8}})");
  write(dir / "map.json", R"({"polygons": [{"id": 1, "vertices": [[0,0,0],[1,0,0],[1,1,0]]}]})");
  write(dir / "steps.csv", "index,plan,side\n0,0,left\n");
  if (file == 1) fs::remove(dir / "run.json");  // a suite folder: suite.json alone
  write(dir / kRunFiles[file], text);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  // POLYGMAP_FUZZ_TARGET=k fuzzes reader k alone (a longer run of one of them).
  static const int only = std::getenv("POLYGMAP_FUZZ_TARGET") ? std::atoi(std::getenv("POLYGMAP_FUZZ_TARGET")) % 6 : -1;
  const int target = only >= 0 ? only : data[0] % 6, file = data[1] % 8;
  const std::string text(reinterpret_cast<const char*>(data + 2), size - 2);
  try {
    switch (target) {
      case 0:
        io::parseYaml(text, "fuzz.yaml");
        break;
      case 1:
        write(scratch() / "camera.yaml", text);
        io::readCameraYaml((scratch() / "camera.yaml").string());
        break;
      case 2: {
        const fs::path ds = scratch() / "ds";
        for (const char* f : kDatasetFiles) fs::remove(ds / f);
        write(ds / "camera.yaml", "width: 64\nheight: 48\nfx: 50\nfy: 50\ncx: 31.5\ncy: 23.5\ndepth_scale: 1000\n");
        write(ds / "depth.txt", "# no frames\n");
        write(ds / kDatasetFiles[file], text);
        io::readDataset(ds.string());
        break;
      }
      case 3: {
        const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
        if (!j.is_discarded()) polygonsFromJson(j, "map.json");
        break;
      }
      case 4: {
        // Even: the scenario file itself; odd: the MJCF scene a fixed scenario names.
        const fs::path dir = scratch() / "scenario";
        fs::create_directories(dir);
        if (file % 2 == 0) {
          write(dir / "s.yaml", text);
        } else {
          write(dir / "s.yaml", "scene:\n  mjcf: scene.xml\n");
          write(dir / "scene.xml", text);
        }
        const sim::Scenario sc = sim::loadScenario((dir / "s.yaml").string(), (dir / "none").string());
        sim::buildScene(sc);
        break;
      }
      default:
        runFolder(scratch() / "run", file % 5, text);
        apps::reportData((scratch() / "run").string());
        break;
    }
  } catch (const InputError& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) {  // a message must be one line
      std::fprintf(stderr, "a message of more than one line: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
