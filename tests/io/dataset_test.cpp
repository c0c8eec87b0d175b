// Datasets: write -> read identical, real TUM frames, atomic writing, and every bad-input message.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include <opencv2/imgcodecs.hpp>

#include "io/dataset.hpp"
#include "polygmap/core/error.hpp"

using namespace polygmap;
using namespace polygmap::io;
namespace fs = std::filesystem;

namespace {

/// A fresh temporary folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("polygmap_ds_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string operator/(const std::string& s) const { return (path_ / s).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

std::string errorOf(const std::string& dir) {
  try {
    readDataset(dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

Pose randomPose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Pose(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized(), Eigen::Vector3d(n(rng), n(rng), n(rng)));
}

/// A small dataset with every stream, depth values at whole millimetres (what the PNG stores).
Dataset makeDataset(bool imu_orientation = false) {
  std::mt19937 rng(7);
  Dataset ds;
  ds.camera.intrinsics = CameraIntrinsics{64, 48, 46.0, 46.5, 31.5, 23.5};
  ds.camera.depth_scale = 1000.0;
  ds.camera.min_range = 0.25;
  ds.camera.max_range = 4.0;
  ds.camera.T_base_camera = Pose::fromXYZRPY(0.1, 0.0, 0.42, -2.0, 0.1, -1.5);
  ds.camera.T_base_lidar = Pose::fromXYZRPY(0.05, 0.0, 0.55, 0.0, 0.0, 0.0);
  std::uniform_int_distribution<int> mm(0, 6000);
  std::uniform_int_distribution<int> id(0, 7);
  for (int k = 0; k < 3; ++k) {
    cv::Mat raw(48, 64, CV_16UC1);
    for (int v = 0; v < 48; ++v)
      for (int u = 0; u < 64; ++u) raw.at<uint16_t>(v, u) = static_cast<uint16_t>(mm(rng) < 500 ? 0 : mm(rng));
    DepthFrame f;
    f.t = 1.0 + k / 30.0;
    f.depth = DepthImage::fromRaw16(raw, 0.001, f.t);
    f.labels.create(48, 64);
    for (int v = 0; v < 48; ++v)
      for (int u = 0; u < 64; ++u) f.labels(v, u) = id(rng);
    ds.frames.push_back(f);
    ds.camera_groundtruth.push_back({f.t, randomPose(rng)});
  }
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const double t = 1.0 + k / 500.0;
    ds.base_groundtruth.push_back({t, randomPose(rng)});
    ImuSample imu;
    imu.t = t;
    imu.accel = Eigen::Vector3d(n(rng), n(rng), 9.81 + n(rng));
    imu.gyro = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.1;
    imu.has_orientation = imu_orientation;
    if (imu_orientation) imu.orientation = randomPose(rng).rotation;
    ds.imu.push_back(imu);
    JointSample j;
    j.t = t;
    j.q = LegJointVector::Random();
    j.dq = LegJointVector::Random() * 3.0;
    ds.joints.push_back(j);
    ds.contacts.push_back({t, {k % 3 != 0, k % 4 != 1}});
  }
  for (int k = 0; k < 5; ++k) ds.lio.push_back({1.0 + k * 0.05, 1.0 + k * 0.05 + 0.05, randomPose(rng)});
  for (int s = 1; s <= 2; ++s) {
    Surface surf;
    surf.id = s;
    surf.name = s == 1 ? "floor" : "tread_1";
    surf.height = 0.13 * (s - 1);
    surf.material = s == 1 ? SurfaceMaterial::Matte : SurfaceMaterial::Dark;
    surf.polygon.vertices = {{0.3, -0.5, surf.height}, {0.58, -0.5, surf.height}, {0.58, 0.5, surf.height}, {0.3, 0.5, surf.height}};
    surf.polygon.normal = Eigen::Vector3d::UnitZ();
    surf.polygon.offset = surf.height;
    surf.polygon.area = 0.28;
    surf.polygon.id = s;
    ds.surfaces.push_back(surf);
  }
  return ds;
}

void expectPoseNear(const Pose& a, const Pose& b, double tol) {
  EXPECT_LT((a.translation - b.translation).norm(), tol);
  EXPECT_LT(std::min((a.rotation.coeffs() - b.rotation.coeffs()).norm(), (a.rotation.coeffs() + b.rotation.coeffs()).norm()), tol);
}

void expectSameDataset(const Dataset& a, const Dataset& b) {
  const auto& Ka = a.camera.intrinsics;
  const auto& Kb = b.camera.intrinsics;
  EXPECT_EQ(Ka.width, Kb.width);
  EXPECT_EQ(Ka.height, Kb.height);
  EXPECT_EQ(Ka.fx, Kb.fx);
  EXPECT_EQ(Ka.fy, Kb.fy);
  EXPECT_EQ(Ka.cx, Kb.cx);
  EXPECT_EQ(Ka.cy, Kb.cy);
  EXPECT_EQ(a.camera.depth_scale, b.camera.depth_scale);
  EXPECT_EQ(a.camera.min_range, b.camera.min_range);
  EXPECT_EQ(a.camera.max_range, b.camera.max_range);
  ASSERT_EQ(a.camera.T_base_camera.has_value(), b.camera.T_base_camera.has_value());
  if (a.camera.T_base_camera) expectPoseNear(*a.camera.T_base_camera, *b.camera.T_base_camera, 1e-12);
  ASSERT_EQ(a.camera.T_base_lidar.has_value(), b.camera.T_base_lidar.has_value());
  if (a.camera.T_base_lidar) expectPoseNear(*a.camera.T_base_lidar, *b.camera.T_base_lidar, 1e-12);

  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_NEAR(a.frames[i].t, b.frames[i].t, 1e-9);
    const DepthImage da = a.depth(i), db = b.depth(i);
    // Bit-exact at the stored resolution: same raw PNG values, same floats.
    EXPECT_EQ(cv::countNonZero(da.toRaw16(0.001) != db.toRaw16(0.001)), 0) << "frame " << i;
    EXPECT_EQ(cv::countNonZero(da.depth != db.depth), 0) << "frame " << i;
    ASSERT_EQ(a.hasLabels(i), b.hasLabels(i));
    if (a.hasLabels(i)) {
      EXPECT_EQ(cv::countNonZero(a.labels(i) != b.labels(i)), 0) << "frame " << i;
    }
  }
  auto samePoses = [](const std::vector<StampedPose>& x, const std::vector<StampedPose>& y) {
    ASSERT_EQ(x.size(), y.size());
    for (size_t i = 0; i < x.size(); ++i) {
      EXPECT_NEAR(x[i].t, y[i].t, 1e-9);
      expectPoseNear(x[i].pose, y[i].pose, 1e-9);
    }
  };
  samePoses(a.camera_groundtruth, b.camera_groundtruth);
  samePoses(a.base_groundtruth, b.base_groundtruth);
  ASSERT_EQ(a.imu.size(), b.imu.size());
  for (size_t i = 0; i < a.imu.size(); ++i) {
    EXPECT_NEAR(a.imu[i].t, b.imu[i].t, 1e-9);
    EXPECT_EQ(a.imu[i].accel, b.imu[i].accel);
    EXPECT_EQ(a.imu[i].gyro, b.imu[i].gyro);
    ASSERT_EQ(a.imu[i].has_orientation, b.imu[i].has_orientation);
    if (a.imu[i].has_orientation) {
      EXPECT_LT(a.imu[i].orientation.angularDistance(b.imu[i].orientation), 1e-9);
    }
  }
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (size_t i = 0; i < a.joints.size(); ++i) {
    EXPECT_NEAR(a.joints[i].t, b.joints[i].t, 1e-9);
    EXPECT_EQ(a.joints[i].q, b.joints[i].q);
    EXPECT_EQ(a.joints[i].dq, b.joints[i].dq);
  }
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (size_t i = 0; i < a.contacts.size(); ++i) {
    EXPECT_NEAR(a.contacts[i].t, b.contacts[i].t, 1e-9);
    EXPECT_EQ(a.contacts[i].in_contact, b.contacts[i].in_contact);
  }
  ASSERT_EQ(a.lio.size(), b.lio.size());
  for (size_t i = 0; i < a.lio.size(); ++i) {
    EXPECT_NEAR(a.lio[i].t, b.lio[i].t, 1e-9);
    EXPECT_NEAR(a.lio[i].t_arrival, b.lio[i].t_arrival, 1e-9);
    expectPoseNear(a.lio[i].T_world_lidar, b.lio[i].T_world_lidar, 1e-9);
  }
  ASSERT_EQ(a.surfaces.size(), b.surfaces.size());
  for (size_t i = 0; i < a.surfaces.size(); ++i) {
    const auto& x = a.surfaces[i];
    const auto& y = b.surfaces[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.height, y.height);
    EXPECT_EQ(x.material, y.material);
    EXPECT_EQ(x.polygon.vertices, y.polygon.vertices);
    EXPECT_EQ(x.polygon.normal, y.polygon.normal);
    EXPECT_EQ(x.polygon.offset, y.polygon.offset);
    EXPECT_EQ(x.polygon.area, y.polygon.area);
    EXPECT_EQ(y.polygon.id, y.id);
  }
}

}  // namespace

TEST(Dataset, WriteReadIdentical) {
  TempDir tmp;
  const Dataset ds = makeDataset();
  writeDataset(ds, tmp / "rec");
  EXPECT_FALSE(fs::exists(tmp / "rec.partial"));
  const Dataset back = readDataset(tmp / "rec");
  EXPECT_EQ(back.frames[1].label_file, "labels/" + fs::path(back.frames[1].depth_file).filename().string());
  expectSameDataset(ds, back);
  // Written again from the lazily read copy: still identical (the PNGs are re-encoded losslessly).
  writeDataset(back, tmp / "rec2");
  expectSameDataset(ds, readDataset(tmp / "rec2", {.load_frames = true}));
}

TEST(Dataset, ImuOrientationRoundTrip) {
  TempDir tmp;
  const Dataset ds = makeDataset(true);
  writeDataset(ds, tmp / "rec");
  expectSameDataset(ds, readDataset(tmp / "rec"));
}

TEST(Dataset, LoadFramesDecodesEverything) {
  TempDir tmp;
  writeDataset(makeDataset(), tmp / "rec");
  const Dataset ds = readDataset(tmp / "rec", {.load_frames = true});
  for (const auto& f : ds.frames) {
    EXPECT_EQ(f.depth.width(), 64);
    EXPECT_EQ(f.depth.stamp, f.t);
    EXPECT_EQ(f.labels.rows, 48);
  }
}

// TUM RGB-D frames (freiburg2 desk, value / 5000 = metres) with a TUM depth.txt and our camera.yaml.
TEST(Dataset, ReadsRealTumFrames) {
  TempDir tmp;
  const std::string src = std::string(POLYGMAP_SOURCE_DIR) + "/tests/data/real/tum_fr2_desk/";
  fs::create_directories(tmp / "depth");
  fs::copy_file(src + "1_depth.png", tmp / "depth/1311868164.363181.png");
  fs::copy_file(src + "2_depth.png", tmp / "depth/1311868164.399454.png");
  writeText(tmp / "depth.txt",
            "# depth maps\n# file: 'rgbd_dataset_freiburg2_desk.bag'\n# timestamp filename\n"
            "1311868164.363181 depth/1311868164.363181.png\n1311868164.399454 depth/1311868164.399454.png\n");
  writeText(tmp / "camera.yaml", "width: 640\nheight: 480\nfx: 520.9\nfy: 521.0\ncx: 325.1\ncy: 249.7\ndepth_scale: 5000\n");
  writeText(tmp / "groundtruth.txt",
            "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
            "1311868164.3630 -0.1380 -1.3869 1.4680 0.8520 0.2300 -0.1338 -0.4516\n"
            "1311868164.3730 -0.1381 -1.3868 1.4679 0.8521 0.2301 -0.1337 -0.4515\n");
  const Dataset ds = readDataset(tmp.path().string());
  ASSERT_EQ(ds.frames.size(), 2u);
  EXPECT_DOUBLE_EQ(ds.frames[0].t, 1311868164.363181);
  EXPECT_EQ(ds.camera.depth_scale, 5000.0);
  EXPECT_FALSE(ds.camera.T_base_camera.has_value());
  EXPECT_EQ(ds.camera_groundtruth.size(), 2u);
  EXPECT_TRUE(ds.imu.empty() && ds.joints.empty() && ds.contacts.empty() && ds.lio.empty() && ds.surfaces.empty());
  EXPECT_FALSE(ds.hasLabels(0));
  for (size_t i = 0; i < 2; ++i) {
    const DepthImage d = ds.depth(i);
    const cv::Mat raw = cv::imread(src + std::to_string(i + 1) + "_depth.png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(d.width(), 640);
    // Metres = raw / 5000 for every pixel, 0 stays 0.
    double max_err = 0;
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) max_err = std::max(max_err, std::abs(d.depth(v, u) - raw.at<uint16_t>(v, u) / 5000.0));
    EXPECT_LT(max_err, 1e-6);
    // The README's description: about a third of the pixels have no data; the desk is 0.5-5 m away.
    const double valid = d.countValid(0.3f, 10.0f) / (640.0 * 480.0);
    EXPECT_GT(valid, 0.5);
    EXPECT_LT(valid, 0.8);
    cv::Mat1f sorted = d.depth.reshape(1, 1).clone();
    std::vector<float> vals;
    for (float z : sorted) if (z > 0) vals.push_back(z);
    std::nth_element(vals.begin(), vals.begin() + vals.size() / 2, vals.end());
    EXPECT_GT(vals[vals.size() / 2], 0.5);
    EXPECT_LT(vals[vals.size() / 2], 5.0);
  }
}

TEST(Dataset, InterruptedWriterLeavesOnlyPartial) {
  TempDir tmp;
  const Dataset ds = makeDataset();
  {
    DatasetWriter w(tmp / "rec", ds.camera);
    w.addFrame(ds.frames[0].depth, &ds.frames[0].labels);
    w.addImu(ds.imu[0]);
    EXPECT_EQ(w.partialDir(), tmp / "rec.partial");
  }  // destroyed without finish(): what SIGINT leads to
  EXPECT_FALSE(fs::exists(tmp / "rec"));
  EXPECT_TRUE(fs::exists(tmp / "rec.partial/depth.txt"));
  EXPECT_NE(errorOf(tmp / "rec").find("no such directory"), std::string::npos);
  // A new recording replaces the stale .partial and completes.
  DatasetWriter w(tmp / "rec", ds.camera);
  w.addFrame(ds.frames[0].depth);
  w.finish();
  EXPECT_FALSE(fs::exists(tmp / "rec.partial"));
  EXPECT_EQ(readDataset(tmp / "rec").frames.size(), 1u);
}

TEST(Dataset, ExistingFolderNeedsForceAndMustBeADataset) {
  TempDir tmp;
  const Dataset ds = makeDataset();
  writeDataset(ds, tmp / "rec");
  try {
    writeDataset(ds, tmp / "rec");
    FAIL() << "an existing dataset was overwritten without --force";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("already exists (use --force to replace it)"), std::string::npos) << e.what();
  }
  Dataset one = ds;
  one.frames.resize(1);
  writeDataset(one, tmp / "rec", true);
  EXPECT_EQ(readDataset(tmp / "rec").frames.size(), 1u);
  // A folder that is not a dataset is never deleted, even with force.
  fs::create_directories(tmp / "precious");
  writeText(tmp / "precious/thesis.tex", "x");
  try {
    writeDataset(ds, tmp / "precious", true);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a dataset folder"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(tmp / "precious/thesis.tex"));
  EXPECT_FALSE(fs::exists(tmp / "precious.partial"));
}

TEST(Dataset, WriterRejectsNonMonotonicAndWrongSize) {
  TempDir tmp;
  const Dataset ds = makeDataset();
  DatasetWriter w(tmp / "rec", ds.camera);
  w.addImu(ds.imu[1]);
  EXPECT_THROW(w.addImu(ds.imu[0]), InputError);
  DepthImage small;
  small.depth = cv::Mat1f(10, 10, 1.0f);
  EXPECT_THROW(w.addFrame(small), InputError);
  StampedPose bad{2.0, Pose()};
  bad.pose.translation.x() = std::nan("");
  EXPECT_THROW(w.addBasePose(bad), InputError);
}

// ---------------------------------------------------------------------------------------------
// Bad input: every malformed file gives one line "<file>:<line>: <what>".

class DatasetBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tmp_ / "rec";
    writeDataset(makeDataset(), dir_);
    frames_ = readDataset(dir_).frames;
  }
  std::string file(const std::string& f) const { return dir_ + "/" + f; }
  /// Expects reading to fail with a single-line message containing `where` and `what`.
  void expectError(const std::string& where, const std::string& what) {
    const std::string e = errorOf(dir_);
    EXPECT_NE(e.find(where), std::string::npos) << "message: " << e;
    EXPECT_NE(e.find(what), std::string::npos) << "message: " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << "message: " << e;
  }
  std::string depthTxt(int n) const {
    std::string s = "# timestamp filename\n";
    for (int i = 0; i < n; ++i) {
      char b[32];
      std::snprintf(b, sizeof b, "%.6f", frames_[i].t);
      s += std::string(b) + " " + frames_[i].depth_file + "\n";
    }
    return s;
  }
  TempDir tmp_;
  std::string dir_;
  std::vector<DepthFrame> frames_;
};

TEST_F(DatasetBadInput, MalformedDepthTxtLine) {
  writeText(file("depth.txt"), depthTxt(2) + "1.5\n");
  expectError("depth.txt:4: ", "expected 2 fields (t depth/<t>.png), got 1");
  writeText(file("depth.txt"), "abc depth/x.png\n");
  expectError("depth.txt:1: ", "t: 'abc' is not a number");
}

TEST_F(DatasetBadInput, NonMonotonicTimestamps) {
  writeText(file("depth.txt"), "# x\n" + std::to_string(frames_[1].t) + " " + frames_[1].depth_file + "\n" +
                                   std::to_string(frames_[0].t) + " " + frames_[0].depth_file + "\n");
  expectError("depth.txt:3: ", "is not after the previous one");
  writeText(file("base_groundtruth.txt"), "1.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n");
  writeText(file("depth.txt"), depthTxt(3));
  expectError("base_groundtruth.txt:2: ", "timestamp 1.000000000 is not after the previous one");
}

TEST_F(DatasetBadInput, MissingPng) {
  fs::remove(file(frames_[1].depth_file));
  expectError("depth.txt:4: ", frames_[1].depth_file + ": no such file");
}

TEST_F(DatasetBadInput, EightBitPng) {
  cv::imwrite(file(frames_[0].depth_file), cv::Mat(48, 64, CV_8UC1, cv::Scalar(7)));
  expectError("depth.txt:3: ", frames_[0].depth_file + ": 8-bit grayscale PNG, expected 16-bit single-channel");
  cv::imwrite(file(frames_[0].depth_file), cv::Mat(48, 64, CV_16UC3, cv::Scalar(7, 7, 7)));
  expectError("depth.txt:3: ", "16-bit RGB PNG, expected 16-bit single-channel");
  writeText(file(frames_[0].depth_file), "not an image");
  expectError("depth.txt:3: ", "not a PNG file");
}

TEST_F(DatasetBadInput, SizeNotMatchingCameraYaml) {
  cv::imwrite(file(frames_[2].depth_file), cv::Mat(24, 32, CV_16UC1, cv::Scalar(1000)));
  expectError("depth.txt:5: ", "size 32x24 does not match camera.yaml 64x48");
}

TEST_F(DatasetBadInput, LabelPngChecked) {
  cv::imwrite(file(frames_[0].label_file), cv::Mat(48, 64, CV_8UC1, cv::Scalar(1)));
  expectError("depth.txt:3: ", frames_[0].label_file + ": 8-bit grayscale PNG");
}

TEST_F(DatasetBadInput, NaNInGroundTruth) {
  writeText(file("groundtruth.txt"), "# t tx ty tz qx qy qz qw\n1.0 0 nan 0 0 0 0 1\n");
  expectError("groundtruth.txt:2: ", "ty: nan is not a finite number");
  writeText(file("groundtruth.txt"), "1.0 0 0 0 0 0 0 1 5\n");
  expectError("groundtruth.txt:1: ", "expected 8 fields (t tx ty tz qx qy qz qw), got 9");
  writeText(file("groundtruth.txt"), "1.0 0 0 0 0 0 0 2\n");
  expectError("groundtruth.txt:1: ", "quaternion norm 2.000000 is not 1");
}

TEST_F(DatasetBadInput, CsvMissingColumnsAndBadRows) {
  writeText(file("imu.csv"), "t,ax,ay,az,gx,gy\n1.0,0,0,9.8,0,0\n");
  expectError("imu.csv:1: ", "missing column 'gz'");
  writeText(file("imu.csv"), "t,ax,ay,az,gx,gy,gz\n1.0,0,0,9.8,0,0,0\n1.1,0,0,9.8,0,0\n");
  expectError("imu.csv:3: ", "expected 7 columns, got 6");
  writeText(file("imu.csv"), "t,ax,ay,az,gx,gy,gz\n1.0,0,0,9.8,0,NaN,0\n");
  expectError("imu.csv:2: ", "gy: NaN is not a finite number");
  writeText(file("imu.csv"), "t,ax,ay,az,gx,gy,gz,qw\n1.0,0,0,9.8,0,0,0,1\n");
  expectError("imu.csv:1: ", "missing column 'qx'");
  fs::remove(file("imu.csv"));
  writeText(file("joints.csv"), "t,q_l_hip_yaw\n1.0,0\n");
  expectError("joints.csv:1: ", "missing column 'q_l_hip_roll'");
  fs::remove(file("joints.csv"));
  writeText(file("contacts.csv"), "t,left,right\n1.0,1,yes\n");
  expectError("contacts.csv:2: ", "right: 'yes' is not 0 or 1");
  fs::remove(file("contacts.csv"));
  writeText(file("lio.csv"), "t,t_arrival,tx,ty,tz,qx,qy,qz,qw\n1.0,0.9,0,0,0,0,0,0,1\n");
  expectError("lio.csv:2: ", "t_arrival is before t");
}

TEST_F(DatasetBadInput, CameraYaml) {
  fs::remove(file("camera.yaml"));
  expectError("camera.yaml", "cannot open (a dataset needs camera.yaml)");
  writeText(file("camera.yaml"), "width: 64\nheight: 48\nfx: 46\nfy: 46\ncx: 31.5\ncy: 23.5\n");
  expectError("camera.yaml:1: ", "missing required key 'depth_scale'");
  writeText(file("camera.yaml"), "width: 64\nheight: 48\nfx: 46\nfy: 46\ncx: 31.5\ncy: 23.5\ndepth_scale: 1000\nfocal: 3\n");
  expectError("camera.yaml:8: ", "focal: unknown key");
  writeText(file("camera.yaml"), "width: 64\nheight: 48\nfx: abc\nfy: 46\ncx: 31.5\ncy: 23.5\ndepth_scale: 1000\n");
  expectError("camera.yaml:3: ", "fx: 'abc' is not a number");
  writeText(file("camera.yaml"), "width: 64\nheight: 48\nfx: 46\nfy: 46\ncx: 31.5\ncy: 23.5\ndepth_scale: 1000\n"
                                 "camera_in_base: {translation: [0, 0], quaternion: [0, 0, 0, 1]}\n");
  expectError("camera.yaml:8: ", "camera_in_base.translation: expected a list of 3 numbers");
  writeText(file("camera.yaml"), "width: [64\n");
  expectError("camera.yaml:", "invalid YAML");
}

TEST_F(DatasetBadInput, MissingDepthTxt) {
  fs::remove(file("depth.txt"));
  expectError("depth.txt", "cannot open (a dataset needs depth.txt)");
}

TEST_F(DatasetBadInput, TreadsJson) {
  writeText(file("treads.json"), "{\"surfaces\": [\n  {\"id\": 1,\n   \"name\": }\n]}\n");
  expectError("treads.json:3: ", "invalid JSON");
  writeText(file("treads.json"), R"({"surfaces": [{"id": 1, "name": "floor", "material": "matte", "polygon": [[0,0,0],[1,0,0],[1,1,0]]}]})");
  expectError("treads.json: surfaces[0]: ", "missing 'height'");
  writeText(file("treads.json"), R"({"surfaces": [{"id": 1, "name": "floor", "height": 0, "material": "shiny", "polygon": [[0,0,0],[1,0,0],[1,1,0]]}]})");
  expectError("treads.json: surfaces[0].material: ", "expected one of matte, dark, glossy");
  writeText(file("treads.json"), R"({"surfaces": [{"id": 1, "name": "floor", "height": 0, "material": "matte", "polygon": [[0,0,0],[1,1,0],[1,0,0]]}]})");
  expectError("treads.json: surfaces[0].polygon: ", "counter-clockwise");
}
