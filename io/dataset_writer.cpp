// Dataset writer: incremental, atomic (writes <dir>.partial, renames on finish()).
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <system_error>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/dataset.hpp"
#include "io/dataset_format.hpp"
#include "polygmap/core/error.hpp"

namespace fs = std::filesystem;

namespace polygmap::io {

/// One appended text file: opened with its header on first use, timestamps checked.
struct DatasetWriter::Stream {
  std::string name, path;
  FILE* f = nullptr;
  Timestamp last_t = -1.0;

  void check(Timestamp t) {
    if (!isValidTimestamp(t)) throw InputError(name + ": invalid timestamp " + std::to_string(t));
    if (t <= last_t) {
      char m[160];
      std::snprintf(m, sizeof m, "%s: timestamp %.9f is not after the previous one (%.9f)", name.c_str(), t, last_t);
      throw InputError(m);
    }
    last_t = t;
  }
  void close() {
    if (!f) return;
    const bool bad = std::ferror(f) != 0;
    const bool close_failed = std::fclose(f) != 0;
    f = nullptr;
    if (bad || close_failed) throw InputError(path + ": write failed (disk full?)");
  }
};

namespace {

/// A dataset folder we may replace with --force: one holding depth.txt, or an empty one.
bool replaceable(const fs::path& d) {
  std::error_code ec;
  return fs::exists(d / format::kDepthTxt, ec) || fs::is_empty(d, ec);
}

void checkFinite(const Eigen::Ref<const Eigen::VectorXd>& v, const std::string& what) {
  if (!v.allFinite()) throw InputError(what + ": non-finite value");
}

std::string poseFields(const Pose& p, const char* sep) {
  checkFinite(p.translation, "pose translation");
  checkFinite(p.rotation.coeffs(), "pose rotation");
  char b[256];
  const auto& t = p.translation;
  const auto& q = p.rotation;
  std::snprintf(b, sizeof b, "%.17g%s%.17g%s%.17g%s%.17g%s%.17g%s%.17g%s%.17g", t.x(), sep, t.y(), sep, t.z(), sep,
                q.x(), sep, q.y(), sep, q.z(), sep, q.w());
  return b;
}

std::string yamlPose(const Pose& p) {
  char b[320];
  const auto& t = p.translation;
  const auto& q = p.rotation;
  std::snprintf(b, sizeof b, "{translation: [%.17g, %.17g, %.17g], quaternion: [%.17g, %.17g, %.17g, %.17g]}", t.x(),
                t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  return b;
}

std::string csvHeader(const std::vector<std::string>& cols) {
  std::string h;
  for (const auto& c : cols) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

}  // namespace

DatasetWriter::DatasetWriter(const std::string& dir, const DatasetCamera& camera, bool force)
    : dir_(fs::path(dir).lexically_normal().string()), camera_(camera), force_(force) {
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  partial_ = dir_ + ".partial";
  checkTarget(dir_, force_);
  const std::string why = camera.intrinsics.validate();
  if (!why.empty()) throw InputError("dataset camera: " + why);
  if (!(camera.depth_scale > 0) || !std::isfinite(camera.depth_scale)) throw InputError("dataset camera: depth_scale must be > 0");
  std::error_code ec;
  if (fs::exists(partial_)) {
    // A stale folder of an interrupted recording: ours by name, but check it looks like one.
    if (!fs::is_directory(partial_) || !(replaceable(partial_) || fs::exists(fs::path(partial_) / format::kCameraYaml))) {
      throw InputError(partial_ + ": exists and is not an unfinished dataset; remove it first");
    }
    fs::remove_all(partial_, ec);
    if (ec) throw InputError(partial_ + ": cannot remove the stale unfinished dataset: " + ec.message());
  }
  fs::create_directories(fs::path(partial_) / format::kDepthDir, ec);
  if (ec) throw InputError(partial_ + ": cannot create: " + ec.message());

  // camera.yaml now, so even an unfinished folder describes its frames.
  const std::string cam_path = (fs::path(partial_) / format::kCameraYaml).string();
  FILE* f = std::fopen(cam_path.c_str(), "w");
  if (!f) throw InputError(cam_path + ": cannot write: " + std::strerror(errno));
  const auto& K = camera.intrinsics;
  std::fprintf(f, "# polygmap dataset camera: pinhole intrinsics of the depth camera (optical frame), px\n");
  std::fprintf(f, "width: %d\nheight: %d\nfx: %.17g\nfy: %.17g\ncx: %.17g\ncy: %.17g\n", K.width, K.height, K.fx, K.fy, K.cx, K.cy);
  std::fprintf(f, "# raw PNG units per metre (1000 = mm; TUM RGB-D: 5000)\ndepth_scale: %.17g\n", camera.depth_scale);
  if (camera.min_range > 0 || camera.max_range > 0) {
    std::fprintf(f, "# valid depth range, m\nmin_range: %.17g\nmax_range: %.17g\n", camera.min_range, camera.max_range);
  }
  if (camera.T_base_camera) {
    std::fprintf(f, "# optical frame (x right, y down, z forward) in base_link\ncamera_in_base: %s\n", yamlPose(*camera.T_base_camera).c_str());
  }
  if (camera.T_base_lidar) std::fprintf(f, "# LiDAR frame in base_link\nlidar_in_base: %s\n", yamlPose(*camera.T_base_lidar).c_str());
  if (std::fclose(f) != 0) throw InputError(cam_path + ": write failed");
  // depth.txt now too (a dataset with no frames still lists them).
  stream(format::kDepthTxt, "# depth maps (polygmap)\n# timestamp filename\n");
}

void DatasetWriter::checkTarget(const std::string& dir, bool force) {
  if (dir.empty()) throw InputError("dataset folder: empty path");
  if (fs::exists(dir)) {
    if (!force) throw InputError(dir + ": already exists (use --force to replace it)");
    if (!fs::is_directory(dir) || !replaceable(dir)) {
      throw InputError(dir + ": exists and is not a dataset folder (no depth.txt); refusing to replace it even with --force");
    }
  }
}

DatasetWriter::~DatasetWriter() {
  for (auto& s : streams_) {
    if (s->f) std::fclose(s->f);
    s->f = nullptr;
  }
}

DatasetWriter::Stream& DatasetWriter::stream(const std::string& file, const std::string& header) {
  for (auto& s : streams_) {
    if (s->name == file) return *s;
  }
  auto s = std::make_unique<Stream>();
  s->name = file;
  s->path = (fs::path(partial_) / file).string();
  s->f = std::fopen(s->path.c_str(), "w");
  if (!s->f) throw InputError(s->path + ": cannot write: " + std::strerror(errno));
  std::fputs(header.c_str(), s->f);
  streams_.push_back(std::move(s));
  return *streams_.back();
}

void DatasetWriter::setSurfaces(const std::vector<Surface>& surfaces) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& s : surfaces) {
    nlohmann::json poly = nlohmann::json::array();
    for (const auto& v : s.polygon.vertices) {
      checkFinite(v, "surface " + std::to_string(s.id) + " vertex");
      poly.push_back({v.x(), v.y(), v.z()});
    }
    checkFinite(s.polygon.normal, "surface " + std::to_string(s.id) + " normal");
    if (!std::isfinite(s.height) || !std::isfinite(s.polygon.offset) || !std::isfinite(s.polygon.area)) {
      throw InputError("surface " + std::to_string(s.id) + ": non-finite height, offset or area");
    }
    arr.push_back({{"id", s.id},
                   {"name", s.name},
                   {"height", s.height},
                   {"material", toString(s.material)},
                   {"polygon", poly},
                   {"normal", {s.polygon.normal.x(), s.polygon.normal.y(), s.polygon.normal.z()}},
                   {"offset", s.polygon.offset},
                   {"area", s.polygon.area}});
  }
  const nlohmann::json root = {{"surfaces", arr}};
  const std::string path = (fs::path(partial_) / format::kTreadsJson).string();
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw InputError(path + ": cannot write: " + std::strerror(errno));
  // nlohmann prints doubles with max_digits10, so vertices round-trip exactly.
  std::fputs((root.dump(1) + "\n").c_str(), f);
  if (std::fclose(f) != 0) throw InputError(path + ": write failed");
}

void DatasetWriter::addFrame(const DepthImage& depth, const cv::Mat1i* labels) {
  const auto& K = camera_.intrinsics;
  if (depth.width() != K.width || depth.height() != K.height) {
    throw InputError("depth frame " + std::to_string(depth.width()) + "x" + std::to_string(depth.height()) +
                     " does not match the dataset camera " + std::to_string(K.width) + "x" + std::to_string(K.height));
  }
  Stream& s = stream(format::kDepthTxt, "");
  s.check(depth.stamp);
  char name[64];
  std::snprintf(name, sizeof name, "%.6f.png", depth.stamp);
  const std::string rel = std::string(format::kDepthDir) + "/" + name;
  if (fs::exists(fs::path(partial_) / rel)) throw InputError(std::string("depth frame ") + name + ": two frames within 1 us");
  const std::vector<int> png{cv::IMWRITE_PNG_COMPRESSION, 1};  // fast; the data compresses well anyway
  if (!cv::imwrite((fs::path(partial_) / rel).string(), depth.toRaw16(1.0 / camera_.depth_scale), png)) {
    throw InputError(partial_ + "/" + rel + ": cannot write PNG");
  }
  if (labels && !labels->empty()) {
    if (labels->cols != K.width || labels->rows != K.height) throw InputError("label image size does not match the dataset camera");
    double lo, hi;
    cv::minMaxLoc(*labels, &lo, &hi);
    if (lo < 0 || hi > 65535) throw InputError("label image ids must lie in [0, 65535]");
    const fs::path ldir = fs::path(partial_) / format::kLabelDir;
    if (!fs::exists(ldir)) fs::create_directories(ldir);
    cv::Mat raw;
    labels->convertTo(raw, CV_16U);
    if (!cv::imwrite((ldir / name).string(), raw, png)) throw InputError((ldir / name).string() + ": cannot write PNG");
  }
  std::fprintf(s.f, "%.9f %s\n", depth.stamp, rel.c_str());
  last_frame_t_ = depth.stamp;
  ++frame_count_;
}

void DatasetWriter::addCameraPose(const StampedPose& p) {
  Stream& s = stream(format::kGroundtruth, "# ground truth: camera optical frame in world (polygmap)\n# timestamp tx ty tz qx qy qz qw\n");
  s.check(p.t);
  std::fprintf(s.f, "%.9f %s\n", p.t, poseFields(p.pose, " ").c_str());
}

void DatasetWriter::addBasePose(const StampedPose& p) {
  Stream& s = stream(format::kBaseGroundtruth, "# ground truth: base_link in world (polygmap)\n# timestamp tx ty tz qx qy qz qw\n");
  s.check(p.t);
  std::fprintf(s.f, "%.9f %s\n", p.t, poseFields(p.pose, " ").c_str());
}

void DatasetWriter::addImu(const ImuSample& m) {
  if (!imu_orientation_) imu_orientation_ = m.has_orientation;
  if (*imu_orientation_ != m.has_orientation) throw InputError("imu.csv: every sample must have an orientation, or none");
  std::vector<std::string> cols = format::imuColumns();
  if (*imu_orientation_) cols.insert(cols.end(), format::imuOrientationColumns().begin(), format::imuOrientationColumns().end());
  Stream& s = stream(format::kImuCsv, csvHeader(cols));
  s.check(m.t);
  checkFinite(m.accel, "imu.csv accel");
  checkFinite(m.gyro, "imu.csv gyro");
  std::fprintf(s.f, "%.9f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", m.t, m.accel.x(), m.accel.y(), m.accel.z(), m.gyro.x(),
               m.gyro.y(), m.gyro.z());
  if (m.has_orientation) {
    const auto& q = m.orientation;
    checkFinite(q.coeffs(), "imu.csv orientation");
    std::fprintf(s.f, ",%.17g,%.17g,%.17g,%.17g", q.x(), q.y(), q.z(), q.w());
  }
  std::fputc('\n', s.f);
}

void DatasetWriter::addJoints(const JointSample& m) {
  Stream& s = stream(format::kJointsCsv, csvHeader(format::jointColumns()));
  s.check(m.t);
  checkFinite(m.q, "joints.csv q");
  checkFinite(m.dq, "joints.csv dq");
  std::fprintf(s.f, "%.9f", m.t);
  for (int j = 0; j < kNumLegJoints; ++j) std::fprintf(s.f, ",%.17g", m.q[j]);
  for (int j = 0; j < kNumLegJoints; ++j) std::fprintf(s.f, ",%.17g", m.dq[j]);
  std::fputc('\n', s.f);
}

void DatasetWriter::addContacts(const ContactSample& m) {
  Stream& s = stream(format::kContactsCsv, csvHeader(format::contactColumns()));
  s.check(m.t);
  std::fprintf(s.f, "%.9f,%d,%d\n", m.t, m.in_contact[0] ? 1 : 0, m.in_contact[1] ? 1 : 0);
}

void DatasetWriter::addLio(const LioSample& m) {
  Stream& s = stream(format::kLioCsv, csvHeader(format::lioColumns()));
  s.check(m.t);
  if (!(m.t_arrival >= m.t)) throw InputError("lio.csv: t_arrival before t");
  std::fprintf(s.f, "%.9f,%.9f,%s\n", m.t, m.t_arrival, poseFields(m.T_world_lidar, ",").c_str());
}

void DatasetWriter::finish() {
  if (finished_) return;
  for (auto& s : streams_) s->close();
  std::error_code ec;
  if (fs::exists(dir_)) {
    if (!force_) throw InputError(dir_ + ": appeared while recording; the data is left in " + partial_);
    if (!fs::is_directory(dir_) || !replaceable(dir_)) {
      throw InputError(dir_ + ": exists and is not a dataset folder; the data is left in " + partial_);
    }
    fs::remove_all(dir_, ec);
    if (ec) throw InputError(dir_ + ": cannot replace: " + ec.message() + "; the data is left in " + partial_);
  }
  fs::rename(partial_, dir_, ec);
  if (ec) throw InputError(partial_ + ": cannot rename to " + dir_ + ": " + ec.message());
  finished_ = true;
}

void writeDataset(const Dataset& ds, const std::string& dir, bool force) {
  DatasetWriter w(dir, ds.camera, force);
  w.setSurfaces(ds.surfaces);
  for (size_t i = 0; i < ds.frames.size(); ++i) {
    DepthImage d = ds.depth(i);
    d.stamp = ds.frames[i].t;
    const cv::Mat1i labels = ds.labels(i);
    w.addFrame(d, labels.empty() ? nullptr : &labels);
  }
  for (const auto& p : ds.camera_groundtruth) w.addCameraPose(p);
  for (const auto& p : ds.base_groundtruth) w.addBasePose(p);
  for (const auto& s : ds.imu) w.addImu(s);
  for (const auto& s : ds.joints) w.addJoints(s);
  for (const auto& s : ds.contacts) w.addContacts(s);
  for (const auto& s : ds.lio) w.addLio(s);
  w.finish();
}

}  // namespace polygmap::io
