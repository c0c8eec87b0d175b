#pragma once
/// @file Datasets: TUM-RGB-D-style folders holding depth frames, ground truth and the robot's
/// sensor streams, written by `polygmap sim record` and read by everything that replays data.
///
/// Folder layout (every text file may start with "# comment" lines; blank lines are ignored):
///
/// | file | content |
/// |---|---|
/// | `camera.yaml` | **required**. `width`, `height`, `fx`, `fy`, `cx`, `cy` (px), `depth_scale` (raw PNG units per metre: 1000 = mm, TUM: 5000), optional `min_range`/`max_range` (m), optional `camera_in_base` and `lidar_in_base`: `{translation: [x, y, z], quaternion: [qx, qy, qz, qw]}` |
/// | `depth.txt` | **required**. TUM: "t depth/<t>.png" per frame, strictly increasing t |
/// | `depth/*.png` | uint16 single-channel, raw / depth_scale = metres along the optical axis, 0 = no data |
/// | `labels/*.png` | sim only: uint16 walkable-surface id per pixel (0 = none), same file name as the depth frame |
/// | `groundtruth.txt` | TUM "t tx ty tz qx qy qz qw": the camera OPTICAL frame's pose in the world |
/// | `base_groundtruth.txt` | same format: base_link's pose in the world |
/// | `treads.json` | ground-truth walkable surfaces: `{"surfaces": [{"id", "name", "height", "material", "polygon": [[x, y, z], ...]}]}` |
/// | `imu.csv` | `t,ax,ay,az,gx,gy,gz` (+ `qx,qy,qz,qw` when the IMU reports orientation) |
/// | `joints.csv` | `t,q_<joint>...,dq_<joint>...` for every joint of `kLegJointNames` |
/// | `contacts.csv` | `t,left,right` (1 = the foot carries load) |
/// | `lio.csv` | `t,t_arrival,tx,ty,tz,qx,qy,qz,qw`: the LiDAR's pose in the LIO world frame |
///
/// Every file but `camera.yaml` and `depth.txt` is optional (a real recording may have only
/// depth). CSV columns are found by their header names, so their order is free and extra columns
/// are ignored. Malformed input throws `InputError("<file>:<line>: <what>")` (one line).
/// Every value is range-checked as it is read (the limits are in dataset_format.hpp: timestamps,
/// positions, IMU, joints, camera.yaml), and every file must be a regular file (a directory or a
/// FIFO in its place is refused).
///
/// Depth frames are read lazily: `readDataset` reads every text stream fully and checks each
/// listed PNG's header (exists, 16-bit single channel, size = camera.yaml) without decoding it;
/// `Dataset::depth(i)` decodes frame i on demand. Frames created in memory (or loaded with
/// `ReadOptions::load_frames`) hold their image in `DepthFrame::depth`.

#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "polygmap/core/camera.hpp"
#include "polygmap/core/depth_image.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/core/sensor_data.hpp"
#include "polygmap/core/surface.hpp"

namespace polygmap::io {

/// The depth camera of a dataset (`camera.yaml`): intrinsics, how the PNG values map to metres,
/// and where the camera's optical frame (and the LiDAR) sit on the robot's base_link.
struct DatasetCamera {
  CameraIntrinsics intrinsics;
  double depth_scale = 1000.0;  ///< raw PNG units per metre (1000: mm; TUM RGB-D: 5000)
  double min_range = 0.0;       ///< nearest trustworthy depth, m (0: not given)
  double max_range = 0.0;       ///< farthest trustworthy depth, m (0: not given)
  std::optional<Pose> T_base_camera;  ///< optical frame in base_link (absent for hand-held recordings)
  std::optional<Pose> T_base_lidar;   ///< LiDAR frame in base_link (absent when there is no LIO)
};

/// One depth frame: its timestamp, its files (relative to the dataset folder) and, when loaded or
/// created in memory, its images.
struct DepthFrame {
  Timestamp t = 0.0;
  std::string depth_file;  ///< as listed in depth.txt, e.g. "depth/1.033333.png"
  std::string label_file;  ///< "labels/<same name>.png" when the folder has it, else ""
  DepthImage depth;        ///< metres; empty until loaded
  cv::Mat1i labels;        ///< surface id per pixel; empty when not loaded or none
};

/// A recording: depth frames plus every other stream, in the core's sample types.
struct Dataset {
  std::string dir;  ///< folder it was read from ("" for a dataset built in memory)
  DatasetCamera camera;
  std::vector<DepthFrame> frames;                ///< strictly increasing t
  std::vector<StampedPose> camera_groundtruth;   ///< groundtruth.txt: ᵂT_camera_optical
  std::vector<StampedPose> base_groundtruth;     ///< base_groundtruth.txt: ᵂT_base
  std::vector<Surface> surfaces;                 ///< treads.json
  std::vector<ImuSample> imu;
  std::vector<JointSample> joints;
  std::vector<ContactSample> contacts;
  std::vector<LioSample> lio;

  /// Depth of frame i in metres (decoded from its PNG unless already in memory).
  DepthImage depth(size_t i) const;
  /// Label image of frame i (empty when the dataset has none).
  cv::Mat1i labels(size_t i) const;
  /// True when frame i has a label image (in memory or on disk).
  bool hasLabels(size_t i) const;
};

/// Options of `readDataset`.
struct ReadOptions {
  bool load_frames = false;  ///< decode every depth (and label) PNG into memory now
};

/// Reads a dataset folder. Throws InputError("<file>:<line>: <what>") for malformed content.
Dataset readDataset(const std::string& dir, const ReadOptions& options = {});

/// Why the PNG at `path` cannot be a depth (or label) frame of camera `K`, from its header alone
/// (no decoding, so a file declaring a huge size allocates nothing): "" when it can; else e.g.
/// "no such file", "is a directory, not a PNG file", "not a PNG file", "8-bit RGB PNG, expected
/// 16-bit single-channel", "size WxH does not match camera.yaml wxh".
std::string checkPng(const std::string& path, const CameraIntrinsics& K);

/// Reads `camera.yaml` alone (throws InputError naming the file, line and key).
DatasetCamera readCameraYaml(const std::string& path);

/// Writes `dataset` to `dir` atomically (via `<dir>.partial`, see DatasetWriter).
/// Refuses an existing `dir` unless `force` (and then only replaces a dataset folder).
void writeDataset(const Dataset& dataset, const std::string& dir, bool force = false);

/// Writes a dataset incrementally, as its samples are produced (so a long recording is never held
/// in memory). Everything goes into `<dir>.partial/`; `finish()` closes the files and renames the
/// folder to `<dir>`, so an interrupted recording never leaves a folder that looks complete.
/// An existing `<dir>` is refused unless `force`; with `force` it is replaced only when it is a
/// dataset folder (holds depth.txt) or empty — never an unrelated directory. A stale
/// `<dir>.partial` (from an interrupted run) is replaced.
/// Every stream's timestamps must strictly increase (InputError otherwise).
class DatasetWriter {
 public:
  DatasetWriter(const std::string& dir, const DatasetCamera& camera, bool force = false);
  /// The constructor's checks of `dir` alone, without creating anything (so a command can refuse
  /// a bad --out before its expensive set-up). Throws InputError.
  static void checkTarget(const std::string& dir, bool force);
  ~DatasetWriter();  ///< without finish(): closes the files and leaves `<dir>.partial`
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  void setSurfaces(const std::vector<Surface>& surfaces);
  /// Appends a depth frame at `depth.stamp` (stored at 1/depth_scale resolution) and, if given,
  /// its label image (ids in [0, 65535]).
  void addFrame(const DepthImage& depth, const cv::Mat1i* labels = nullptr);
  void addCameraPose(const StampedPose& T_world_camera);
  void addBasePose(const StampedPose& T_world_base);
  void addImu(const ImuSample& s);
  void addJoints(const JointSample& s);
  void addContacts(const ContactSample& s);
  void addLio(const LioSample& s);

  /// Closes every file and renames `<dir>.partial` to `<dir>`. Throws InputError if `<dir>`
  /// appeared meanwhile (and `force` is off) or the rename fails.
  void finish();

  size_t frameCount() const { return frame_count_; }
  const std::string& dir() const { return dir_; }
  const std::string& partialDir() const { return partial_; }

 private:
  struct Stream;
  Stream& stream(const std::string& file, const std::string& header);

  std::string dir_, partial_;
  DatasetCamera camera_;
  bool force_ = false;
  bool finished_ = false;
  size_t frame_count_ = 0;
  Timestamp last_frame_t_ = -1.0;
  std::vector<std::unique_ptr<Stream>> streams_;
  std::optional<bool> imu_orientation_;  ///< whether imu.csv has the orientation columns
};

}  // namespace polygmap::io
