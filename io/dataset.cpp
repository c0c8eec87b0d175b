// Dataset reader: TUM-RGB-D-style folders (see dataset.hpp for the layout).
#include "io/dataset.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "io/dataset_format.hpp"
#include "io/input_file.hpp"
#include "io/png16.hpp"
#include "polygmap/core/error.hpp"

namespace fs = std::filesystem;

namespace polygmap::io {
namespace {

[[noreturn]] void fail(const std::string& file, int line, const std::string& what) {
  throw InputError(file + ":" + std::to_string(line) + ": " + what);
}

/// A text file's meaningful lines (not blank, not "# comment") with their 1-based numbers.
struct TextLines {
  std::string path;
  std::vector<std::pair<int, std::string>> lines;
};

std::optional<TextLines> readLines(const std::string& path) {
  if (!optionalRegularFile(path, "dataset text file")) return std::nullopt;
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open (permission denied?)");
  TextLines t{path, {}};
  std::string s;
  int n = 0;
  while (std::getline(in, s)) {
    ++n;
    if (!s.empty() && s.back() == '\r') s.pop_back();
    const auto first = s.find_first_not_of(" \t");
    if (first == std::string::npos || s[first] == '#') continue;
    t.lines.emplace_back(n, s);
  }
  return t;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> splitWhitespace(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  std::string tok;
  while (in >> tok) out.push_back(tok);
  return out;
}

std::vector<std::string> splitComma(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const auto c = s.find(',', start);
    out.push_back(trim(s.substr(start, c == std::string::npos ? std::string::npos : c - start)));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  return out;
}

/// A finite number, or an error naming the file, line and column.
double number(const std::string& tok, const std::string& file, int line, const std::string& column) {
  const char* s = tok.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (tok.empty() || end == s || *end != '\0') fail(file, line, column + ": '" + tok + "' is not a number");
  if (!std::isfinite(v) || errno == ERANGE) fail(file, line, column + ": " + tok + " is not a finite number");
  return v;
}

/// A number for a message: 6 significant digits.
std::string shortNumber(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

/// `v` when |v| <= limit, else an error naming the file, line and column.
double within(double v, double limit, const std::string& file, int line, const std::string& column) {
  if (!(std::abs(v) <= limit)) fail(file, line, column + ": " + shortNumber(v) + " is outside [-" + shortNumber(limit) + ", " + shortNumber(limit) + "]");
  return v;
}

/// Checks a stream's timestamps strictly increase.
void checkIncreasing(Timestamp t, Timestamp& last, const std::string& file, int line) {
  if (t < 0.0) fail(file, line, "negative timestamp " + std::to_string(t));
  if (t > format::kMaxTimestamp) fail(file, line, "timestamp " + shortNumber(t) + " is beyond " + shortNumber(format::kMaxTimestamp) + " s");
  if (t <= last) {
    std::ostringstream m;
    m.precision(9);
    m << std::fixed << "timestamp " << t << " is not after the previous one (" << last << ")";
    fail(file, line, m.str());
  }
  last = t;
}

/// Pose from "tx ty tz qx qy qz qw" tokens starting at `first`.
Pose poseFrom(const std::vector<std::string>& tok, size_t first, const std::string& file, int line,
              const std::array<const char*, 7>& names) {
  double v[7];
  for (int k = 0; k < 7; ++k) v[k] = number(tok[first + k], file, line, names[k]);
  for (int k = 0; k < 3; ++k) within(v[k], format::kMaxCoordinate, file, line, names[k]);
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (std::abs(q.norm() - 1.0) > format::kQuaternionNormTolerance) {
    fail(file, line, "quaternion norm " + std::to_string(q.norm()) + " is not 1");
  }
  return Pose(q, Eigen::Vector3d(v[0], v[1], v[2]));
}

constexpr std::array<const char*, 7> kPoseNames{"tx", "ty", "tz", "qx", "qy", "qz", "qw"};

/// TUM trajectory: "t tx ty tz qx qy qz qw".
std::vector<StampedPose> readTumPoses(const std::string& path) {
  std::vector<StampedPose> out;
  const auto text = readLines(path);
  if (!text) return out;
  Timestamp last = -1.0;
  for (const auto& [line, s] : text->lines) {
    const auto tok = splitWhitespace(s);
    if (tok.size() != 8) {
      fail(path, line, "expected 8 fields (t tx ty tz qx qy qz qw), got " + std::to_string(tok.size()));
    }
    StampedPose p;
    p.t = number(tok[0], path, line, "t");
    checkIncreasing(p.t, last, path, line);
    p.pose = poseFrom(tok, 1, path, line, kPoseNames);
    out.push_back(p);
  }
  return out;
}

/// A CSV file with a header line naming its columns.
struct Csv {
  std::string path;
  int header_line = 0;
  std::vector<std::string> header;
  std::vector<std::pair<int, std::vector<std::string>>> rows;

  bool has(const std::string& name) const { return std::find(header.begin(), header.end(), name) != header.end(); }
  size_t col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) fail(path, header_line, "missing column '" + name + "'");
    return static_cast<size_t>(it - header.begin());
  }
  double num(const std::vector<std::string>& row, int line, size_t c) const { return number(row[c], path, line, header[c]); }
};

std::optional<Csv> readCsv(const std::string& path) {
  auto text = readLines(path);
  if (!text) return std::nullopt;
  Csv csv;
  csv.path = path;
  if (text->lines.empty()) fail(path, 1, "empty file (no header line)");
  csv.header_line = text->lines.front().first;
  csv.header = splitComma(text->lines.front().second);
  std::set<std::string> seen;
  for (const auto& h : csv.header) {
    if (h.empty()) fail(path, csv.header_line, "empty column name in the header");
    if (!seen.insert(h).second) fail(path, csv.header_line, "duplicate column '" + h + "'");
  }
  for (size_t i = 1; i < text->lines.size(); ++i) {
    const auto& [line, s] = text->lines[i];
    auto fields = splitComma(s);
    if (fields.size() != csv.header.size()) {
      fail(path, line, "expected " + std::to_string(csv.header.size()) + " columns, got " + std::to_string(fields.size()));
    }
    csv.rows.emplace_back(line, std::move(fields));
  }
  return csv;
}

std::vector<size_t> columns(const Csv& csv, const std::vector<std::string>& names) {
  std::vector<size_t> c;
  for (const auto& n : names) c.push_back(csv.col(n));
  return c;
}

std::vector<ImuSample> readImu(const std::string& path) {
  std::vector<ImuSample> out;
  const auto csv = readCsv(path);
  if (!csv) return out;
  const auto c = columns(*csv, format::imuColumns());
  bool with_q = false;
  for (const auto& n : format::imuOrientationColumns()) with_q |= csv->has(n);
  const auto cq = with_q ? columns(*csv, format::imuOrientationColumns()) : std::vector<size_t>{};
  Timestamp last = -1.0;
  for (const auto& [line, row] : csv->rows) {
    ImuSample s;
    s.t = csv->num(row, line, c[0]);
    checkIncreasing(s.t, last, path, line);
    for (int k = 0; k < 3; ++k) {
      s.accel[k] = within(csv->num(row, line, c[1 + k]), format::kMaxAccel, path, line, csv->header[c[1 + k]]);
      s.gyro[k] = within(csv->num(row, line, c[4 + k]), format::kMaxGyro, path, line, csv->header[c[4 + k]]);
    }
    if (with_q) {
      const Eigen::Quaterniond q(csv->num(row, line, cq[3]), csv->num(row, line, cq[0]), csv->num(row, line, cq[1]),
                                 csv->num(row, line, cq[2]));
      if (std::abs(q.norm() - 1.0) > format::kQuaternionNormTolerance) {
        fail(path, line, "quaternion norm " + std::to_string(q.norm()) + " is not 1");
      }
      s.has_orientation = true;
      s.orientation = q.normalized();
    }
    out.push_back(s);
  }
  return out;
}

std::vector<JointSample> readJoints(const std::string& path) {
  std::vector<JointSample> out;
  const auto csv = readCsv(path);
  if (!csv) return out;
  const auto c = columns(*csv, format::jointColumns());
  Timestamp last = -1.0;
  for (const auto& [line, row] : csv->rows) {
    JointSample s;
    s.t = csv->num(row, line, c[0]);
    checkIncreasing(s.t, last, path, line);
    for (int j = 0; j < kNumLegJoints; ++j) {
      s.q[j] = within(csv->num(row, line, c[1 + j]), format::kMaxJointAngle, path, line, csv->header[c[1 + j]]);
      s.dq[j] = within(csv->num(row, line, c[1 + kNumLegJoints + j]), format::kMaxJointRate, path, line,
                       csv->header[c[1 + kNumLegJoints + j]]);
    }
    out.push_back(s);
  }
  return out;
}

std::vector<ContactSample> readContacts(const std::string& path) {
  std::vector<ContactSample> out;
  const auto csv = readCsv(path);
  if (!csv) return out;
  const auto c = columns(*csv, format::contactColumns());
  Timestamp last = -1.0;
  for (const auto& [line, row] : csv->rows) {
    ContactSample s;
    s.t = csv->num(row, line, c[0]);
    checkIncreasing(s.t, last, path, line);
    for (int k = 0; k < 2; ++k) {
      const std::string& v = row[c[1 + k]];
      if (v != "0" && v != "1") fail(path, line, csv->header[c[1 + k]] + ": '" + v + "' is not 0 or 1");
      s.in_contact[k] = v == "1";
    }
    out.push_back(s);
  }
  return out;
}

std::vector<LioSample> readLio(const std::string& path) {
  std::vector<LioSample> out;
  const auto csv = readCsv(path);
  if (!csv) return out;
  const auto c = columns(*csv, format::lioColumns());
  Timestamp last = -1.0;
  for (const auto& [line, row] : csv->rows) {
    LioSample s;
    s.t = csv->num(row, line, c[0]);
    checkIncreasing(s.t, last, path, line);
    s.t_arrival = csv->num(row, line, c[1]);
    if (s.t_arrival > format::kMaxTimestamp) fail(path, line, "t_arrival " + shortNumber(s.t_arrival) + " is beyond " + shortNumber(format::kMaxTimestamp) + " s");
    if (s.t_arrival < s.t) fail(path, line, "t_arrival is before t (a LIO pose cannot arrive before it is measured)");
    std::vector<std::string> tok;
    for (int k = 0; k < 7; ++k) tok.push_back(row[c[2 + k]]);
    s.T_world_lidar = poseFrom(tok, 0, path, line, kPoseNames);
    out.push_back(s);
  }
  return out;
}

// --- camera.yaml ------------------------------------------------------------------------------

int yamlLine(const YAML::Node& n) { return n.Mark().line + 1; }

double yamlNumber(const YAML::Node& n, const std::string& path, const std::string& key) {
  if (!n.IsScalar()) fail(path, yamlLine(n), key + ": expected a number");
  return number(n.Scalar(), path, yamlLine(n), key);
}

Eigen::VectorXd yamlVector(const YAML::Node& n, size_t size, const std::string& path, const std::string& key) {
  if (!n.IsSequence() || n.size() != size) {
    fail(path, yamlLine(n), key + ": expected a list of " + std::to_string(size) + " numbers");
  }
  Eigen::VectorXd v(size);
  for (size_t i = 0; i < size; ++i) v[i] = yamlNumber(n[i], path, key);
  return v;
}

Pose yamlPose(const YAML::Node& n, const std::string& path, const std::string& key) {
  if (!n.IsMap()) fail(path, yamlLine(n), key + ": expected {translation: [x, y, z], quaternion: [qx, qy, qz, qw]}");
  for (const auto& kv : n) {
    const std::string k = kv.first.Scalar();
    if (k != "translation" && k != "quaternion") {
      fail(path, yamlLine(kv.first), key + "." + k + ": unknown key (allowed: translation, quaternion)");
    }
  }
  if (!n["translation"]) fail(path, yamlLine(n), key + ": missing 'translation'");
  if (!n["quaternion"]) fail(path, yamlLine(n), key + ": missing 'quaternion'");
  const Eigen::VectorXd t = yamlVector(n["translation"], 3, path, key + ".translation");
  const Eigen::VectorXd q = yamlVector(n["quaternion"], 4, path, key + ".quaternion");
  const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
  if (std::abs(quat.norm() - 1.0) > format::kQuaternionNormTolerance) {
    fail(path, yamlLine(n["quaternion"]), key + ".quaternion: norm " + std::to_string(quat.norm()) + " is not 1");
  }
  return Pose(quat, Eigen::Vector3d(t));
}

// --- PNG header check (cheap: no decoding) ------------------------------------------------------

struct PngHeader {
  int width = 0, height = 0, bit_depth = 0, color_type = -1;
};

/// Reads the IHDR chunk; returns a reason when the file is missing or is not a PNG.
std::string readPngHeader(const std::string& path, PngHeader& h) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "no such file";
  if (S_ISDIR(st.st_mode)) return "is a directory, not a PNG file";
  if (!S_ISREG(st.st_mode)) return "is not a regular file (a FIFO, socket or device), not a PNG file";
  std::ifstream in(path, std::ios::binary);
  if (!in) return "cannot open (permission denied?)";
  unsigned char b[26];
  in.read(reinterpret_cast<char*>(b), sizeof b);
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (in.gcount() != static_cast<std::streamsize>(sizeof b) || !std::equal(sig, sig + 8, b) ||
      std::string(reinterpret_cast<char*>(b + 12), 4) != "IHDR") {
    return "not a PNG file";
  }
  auto be32 = [](const unsigned char* p) { return int((p[0] << 24) | (p[1] << 16) | (p[2] << 8) | p[3]); };
  h.width = be32(b + 16);
  h.height = be32(b + 20);
  h.bit_depth = b[24];
  h.color_type = b[25];
  return {};
}

}  // namespace

std::string checkPng(const std::string& path, const CameraIntrinsics& K) {
  PngHeader h;
  std::string why = readPngHeader(path, h);
  if (!why.empty()) return why;
  if (h.color_type != 0 || h.bit_depth != 16) {
    const char* kind = h.color_type == 0 ? "grayscale" : h.color_type == 2 ? "RGB" : h.color_type == 3 ? "palette" : h.color_type == 4 ? "grayscale+alpha" : "RGBA";
    return std::to_string(h.bit_depth) + "-bit " + kind + " PNG, expected 16-bit single-channel";
  }
  if (h.width != K.width || h.height != K.height) {
    return "size " + std::to_string(h.width) + "x" + std::to_string(h.height) + " does not match camera.yaml " +
           std::to_string(K.width) + "x" + std::to_string(K.height);
  }
  return {};
}

namespace {

// --- treads.json --------------------------------------------------------------------------------

std::vector<Surface> readSurfaces(const std::string& path) {
  std::vector<Surface> out;
  if (!optionalRegularFile(path, "treads.json file")) return out;
  const std::string text = readTextFile(path, "treads.json file");
  const nlohmann::json j = parseJson(text, path);
  // JSON values have no line numbers once parsed: errors name the element's path instead.
  auto bad = [&](const std::string& where, const std::string& what) { throw InputError(path + ": " + where + ": " + what); };
  if (!j.is_object() || !j.contains("surfaces") || !j["surfaces"].is_array()) bad("top level", "expected {\"surfaces\": [...]}");
  std::set<int> ids;
  for (size_t i = 0; i < j["surfaces"].size(); ++i) {
    const auto& e = j["surfaces"][i];
    const std::string w = "surfaces[" + std::to_string(i) + "]";
    if (!e.is_object()) bad(w, "expected an object");
    for (const char* k : {"id", "name", "height", "material", "polygon"}) {
      if (!e.contains(k)) bad(w, std::string("missing '") + k + "'");
    }
    Surface s;
    if (!e["id"].is_number_integer() || e["id"].get<long long>() <= 0 || e["id"].get<long long>() > 65535) {
      bad(w + ".id", "expected an integer in [1, 65535]");
    }
    s.id = e["id"].get<int>();
    if (!ids.insert(s.id).second) bad(w + ".id", "duplicate id " + std::to_string(s.id));
    if (!e["name"].is_string()) bad(w + ".name", "expected a string");
    s.name = e["name"].get<std::string>();
    if (!e["height"].is_number()) bad(w + ".height", "expected a number");
    s.height = e["height"].get<double>();
    if (!(std::abs(s.height) <= format::kMaxCoordinate)) bad(w + ".height", shortNumber(s.height) + " is outside [-1e4, 1e4] m");
    if (!e["material"].is_string() || !parseSurfaceMaterial(e["material"].get<std::string>(), s.material)) {
      bad(w + ".material", "expected one of matte, dark, glossy");
    }
    if (!e["polygon"].is_array() || e["polygon"].size() < 3) bad(w + ".polygon", "expected a list of >= 3 [x, y, z] vertices");
    for (const auto& v : e["polygon"]) {
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
        bad(w + ".polygon", "each vertex must be [x, y, z] numbers");
      }
      s.polygon.vertices.emplace_back(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
      if (!(s.polygon.vertices.back().cwiseAbs().maxCoeff() <= format::kMaxCoordinate)) {
        bad(w + ".polygon", "vertex coordinate outside [-1e4, 1e4] m");
      }
    }
    auto& P = s.polygon;
    P.id = s.id;
    P.area = std::abs(signedAreaXY(P.vertices));
    if (e.contains("normal")) {
      const auto& n = e["normal"];
      if (!n.is_array() || n.size() != 3 || !n[0].is_number() || !n[1].is_number() || !n[2].is_number()) {
        bad(w + ".normal", "expected [nx, ny, nz]");
      }
      P.normal = Eigen::Vector3d(n[0].get<double>(), n[1].get<double>(), n[2].get<double>());
      if (std::abs(P.normal.norm() - 1.0) > 1e-6) bad(w + ".normal", "not a unit vector");
    } else {
      // Newell's normal of the vertex loop: up for a CCW (from above) polygon.
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      for (size_t k = 0; k < P.vertices.size(); ++k) n += P.vertices[k].cross(P.vertices[(k + 1) % P.vertices.size()]);
      if (n.norm() > 0) P.normal = n.normalized();
    }
    if (e.contains("offset")) {
      if (!e["offset"].is_number()) bad(w + ".offset", "expected a number");
      P.offset = e["offset"].get<double>();
    } else {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto& v : P.vertices) c += v;
      P.offset = P.normal.dot(c / static_cast<double>(P.vertices.size()));
    }
    if (e.contains("area")) {
      if (!e["area"].is_number()) bad(w + ".area", "expected a number");
      P.area = e["area"].get<double>();
    }
    const std::string why = P.validate();
    if (!why.empty()) bad(w + ".polygon", why);
    if (signedAreaXY(P.vertices) < 0) bad(w + ".polygon", "vertices must be counter-clockwise seen from above");
    out.push_back(std::move(s));
  }
  return out;
}

std::string join(const std::string& dir, const std::string& file) { return (fs::path(dir) / file).string(); }

}  // namespace

DatasetCamera readCameraYaml(const std::string& path) {
  if (!optionalRegularFile(path, "camera file")) throw InputError(path + ": cannot open (a dataset needs camera.yaml)");
  const YAML::Node root = loadYamlFile(path, "camera file");
  if (!root.IsMap()) fail(path, 1, "expected a map of camera parameters");
  static const std::set<std::string> allowed{"width", "height", "fx", "fy", "cx", "cy", "depth_scale",
                                             "min_range", "max_range", "camera_in_base", "lidar_in_base"};
  for (const auto& kv : root) {
    const std::string k = kv.first.Scalar();
    if (!allowed.count(k)) {
      fail(path, yamlLine(kv.first), k + ": unknown key (allowed: width, height, fx, fy, cx, cy, depth_scale, min_range, "
                                         "max_range, camera_in_base, lidar_in_base)");
    }
  }
  auto required = [&](const char* k) {
    if (!root[k]) fail(path, 1, std::string("missing required key '") + k + "'");
    return root[k];
  };
  DatasetCamera cam;
  auto integer = [&](const char* k) {
    const double v = yamlNumber(required(k), path, k);
    if (v != std::floor(v) || v < format::kMinImageSide || v > 65535) {
      fail(path, yamlLine(root[k]), std::string(k) + ": expected an integer in [" + std::to_string(format::kMinImageSide) + ", 65535] px");
    }
    return static_cast<int>(v);
  };
  cam.intrinsics.width = integer("width");
  cam.intrinsics.height = integer("height");
  cam.intrinsics.fx = yamlNumber(required("fx"), path, "fx");
  cam.intrinsics.fy = yamlNumber(required("fy"), path, "fy");
  cam.intrinsics.cx = yamlNumber(required("cx"), path, "cx");
  cam.intrinsics.cy = yamlNumber(required("cy"), path, "cy");
  for (const char* k : {"fx", "fy"}) {
    const double f = yamlNumber(root[k], path, k);
    if (!(f >= format::kMinFocal && f <= format::kMaxFocal)) {
      fail(path, yamlLine(root[k]), std::string(k) + ": " + shortNumber(f) + " is outside [" + shortNumber(format::kMinFocal) + ", " +
                                        shortNumber(format::kMaxFocal) + "] px");
    }
  }
  const std::string why = cam.intrinsics.validate();
  if (!why.empty()) fail(path, 1, why);
  cam.depth_scale = yamlNumber(required("depth_scale"), path, "depth_scale");
  if (!(cam.depth_scale >= format::kMinDepthScale && cam.depth_scale <= format::kMaxDepthScale)) {
    fail(path, yamlLine(root["depth_scale"]), "depth_scale: " + shortNumber(cam.depth_scale) +
                                                  " is outside [1, 1e6] (raw units per metre: 1000 = mm, TUM: 5000)");
  }
  if (root["min_range"]) cam.min_range = yamlNumber(root["min_range"], path, "min_range");
  if (root["max_range"]) cam.max_range = yamlNumber(root["max_range"], path, "max_range");
  if (cam.min_range < 0 || cam.max_range < 0 || cam.max_range > format::kMaxRange ||
      (cam.max_range > 0 && cam.min_range >= cam.max_range)) {
    fail(path, 1, "min_range/max_range: need 0 <= min_range < max_range <= 1000 m (0 = not given)");
  }
  if (root["camera_in_base"]) cam.T_base_camera = yamlPose(root["camera_in_base"], path, "camera_in_base");
  if (root["lidar_in_base"]) cam.T_base_lidar = yamlPose(root["lidar_in_base"], path, "lidar_in_base");
  return cam;
}

Dataset readDataset(const std::string& dir, const ReadOptions& options) {
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a dataset folder (no such directory)");
  Dataset ds;
  ds.dir = dir;
  ds.camera = readCameraYaml(join(dir, format::kCameraYaml));

  const std::string depth_txt = join(dir, format::kDepthTxt);
  const auto listing = readLines(depth_txt);
  if (!listing) throw InputError(depth_txt + ": cannot open (a dataset needs depth.txt)");
  Timestamp last = -1.0;
  for (const auto& [line, s] : listing->lines) {
    const auto tok = splitWhitespace(s);
    if (tok.size() != 2) fail(depth_txt, line, "expected 2 fields (t depth/<t>.png), got " + std::to_string(tok.size()));
    DepthFrame f;
    f.t = number(tok[0], depth_txt, line, "t");
    checkIncreasing(f.t, last, depth_txt, line);
    f.depth_file = tok[1];
    const std::string why = checkPng(join(dir, f.depth_file), ds.camera.intrinsics);
    if (!why.empty()) fail(depth_txt, line, f.depth_file + ": " + why);
    const std::string label = (fs::path(format::kLabelDir) / fs::path(f.depth_file).filename()).string();
    if (fs::exists(join(dir, label))) {
      const std::string lwhy = checkPng(join(dir, label), ds.camera.intrinsics);
      if (!lwhy.empty()) fail(depth_txt, line, label + ": " + lwhy);
      f.label_file = label;
    }
    ds.frames.push_back(std::move(f));
  }

  ds.camera_groundtruth = readTumPoses(join(dir, format::kGroundtruth));
  ds.base_groundtruth = readTumPoses(join(dir, format::kBaseGroundtruth));
  ds.surfaces = readSurfaces(join(dir, format::kTreadsJson));
  ds.imu = readImu(join(dir, format::kImuCsv));
  ds.joints = readJoints(join(dir, format::kJointsCsv));
  ds.contacts = readContacts(join(dir, format::kContactsCsv));
  ds.lio = readLio(join(dir, format::kLioCsv));

  if (options.load_frames) {
    for (size_t i = 0; i < ds.frames.size(); ++i) {
      ds.frames[i].depth = ds.depth(i);
      if (!ds.frames[i].label_file.empty()) ds.frames[i].labels = ds.labels(i);
    }
  }
  return ds;
}

namespace {
cv::Mat readPng16(const std::string& path, const CameraIntrinsics& K) {
  // The header first: a PNG declaring a huge size would make the decoder allocate it.
  const std::string why = checkPng(path, K);
  if (!why.empty()) throw InputError(path + ": " + why);
  return decodePng16(path, K.width, K.height);
}
}  // namespace

DepthImage Dataset::depth(size_t i) const {
  const DepthFrame& f = frames.at(i);
  if (!f.depth.empty()) return f.depth;
  if (dir.empty()) throw InputError("dataset frame " + std::to_string(i) + " has no depth image in memory and no folder");
  return DepthImage::fromRaw16(readPng16(join(dir, f.depth_file), camera.intrinsics), 1.0 / camera.depth_scale, f.t);
}

cv::Mat1i Dataset::labels(size_t i) const {
  const DepthFrame& f = frames.at(i);
  if (!f.labels.empty()) return f.labels;
  if (f.label_file.empty() || dir.empty()) return {};
  cv::Mat1i out;
  readPng16(join(dir, f.label_file), camera.intrinsics).convertTo(out, CV_32S);
  return out;
}

bool Dataset::hasLabels(size_t i) const {
  const DepthFrame& f = frames.at(i);
  return !f.labels.empty() || (!f.label_file.empty() && !dir.empty());
}

}  // namespace polygmap::io
