// libFuzzer target over the input readers: arbitrary bytes become one input file — a YAML
// document (the strict parser every YAML input goes through), camera.yaml, one text/CSV/JSON file
// of a dataset (depth.txt, groundtruth.txt, base_groundtruth.txt, treads.json, imu.csv,
// joints.csv, contacts.csv, lio.csv) or a map JSON as `plan` reads it. A reader must either
// return or throw InputError with a one-line message; anything else (another exception, a crash,
// a sanitizer report, a multi-line message) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "io/dataset.hpp"
#include "io/input_file.hpp"
#include "io/plan_json.hpp"
#include "polygmap/core/error.hpp"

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

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const int target = data[0] % 4, file = data[1] % 8;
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
      default: {
        const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
        if (!j.is_discarded()) polygonsFromJson(j, "map.json");
        break;
      }
    }
  } catch (const InputError& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) std::abort();  // a message must be one line
  }
  return 0;
}
