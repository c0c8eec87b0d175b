// `polygmap estimate`: a synthetic recording (slipping feet, noisy late LIO) written as a
// dataset, replayed by the command; the table and the CSV.
#include <gtest/gtest.h>

#include "../command_runner.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../estimation/synthetic_robot.hpp"
#include "io/dataset.hpp"

using namespace polygmap;
namespace fs = std::filesystem;

namespace {

using polygmap::test_util::slurp;

using Result = test_util::CommandResult;
Result runCli(const std::string& args, const fs::path& dir) { return test_util::runPolygmap(args, dir); }

}  // namespace

TEST(EstimateCommand, TableAndCsvForASyntheticRecording) {
  const fs::path tmp = fs::temp_directory_path() / ("polygmap_estimate_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const estimation::testing::SyntheticRobot robot;  // feet slip 1 cm/s: odom_base drifts
  const Pose T_bl = estimation::testing::lidarExtrinsic(estimation::FusionParams());
  const auto s = estimation::testing::makeStreams(robot, 8.0, estimation::testing::LioOptions(), T_bl);
  io::Dataset ds;
  ds.camera.intrinsics.width = 64;
  ds.camera.intrinsics.height = 48;
  ds.camera.intrinsics.fx = ds.camera.intrinsics.fy = 50;
  ds.camera.intrinsics.cx = 31.5;
  ds.camera.intrinsics.cy = 23.5;
  ds.camera.T_base_lidar = T_bl;
  ds.imu = s.imu;
  ds.joints = s.joints;
  ds.lio = s.lio;
  for (const auto& j : s.joints) ds.contacts.push_back({j.t, {true, true}});
  for (const auto& i : s.imu) ds.base_groundtruth.push_back({i.t, robot.base(i.t)});
  const std::string dir = (tmp / "rec").string();
  io::writeDataset(ds, dir);

  const std::string csv = (tmp / "metrics.csv").string(), traj = (tmp / "traj.csv").string();
  const Result r = runCli("estimate --dataset '" + dir + "' --csv '" + csv + "' --trajectory '" + traj + "'", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("odom_base"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("odom_fused"), std::string::npos) << r.out;
  // CSV: header + 3 rows; odom_base drifted ~8 cm, fused stays near the truth.
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "odometry,samples,rate_hz,rmse_m,jitter_2hz_m,final_drift_m,max_error_m,max_z_error_m");
  std::map<std::string, std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string name, v;
    std::getline(ls, name, ',');
    while (std::getline(ls, v, ',')) rows[name].push_back(std::stod(v));
  }
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_NEAR(rows["odom_base"][4], 0.08, 0.01);   // final drift
  EXPECT_LT(rows["odom_fused"][2], 0.012);          // rmse
  EXPECT_LT(rows["odom_fused"][2], rows["odom_lidar"][2]);
  EXPECT_LT(rows["odom_fused"][3], rows["odom_lidar"][3] / 5.0);  // jitter
  EXPECT_NEAR(rows["odom_lidar"][1], 20.0, 0.1);    // LIO evaluated at its own rate
  EXPECT_GT(slurp(traj).size(), 4000u * 50);
  // The trajectory: positions, then the fused and true roll and pitch (the synthetic base stays
  // level; the fused attitude within 0.5 deg of it throughout).
  {
    std::ifstream t(traj);
    std::getline(t, line);
    EXPECT_EQ(line, "t,base_x,base_y,base_z,lidar_x,lidar_y,lidar_z,fused_x,fused_y,fused_z,gt_x,gt_y,gt_z,"
                    "fused_roll,fused_pitch,gt_roll,gt_pitch");
    int n = 0;
    double worst = 0.0;
    while (std::getline(t, line)) {
      std::vector<double> v;
      std::stringstream ls(line);
      std::string f;
      while (std::getline(ls, f, ',')) v.push_back(std::stod(f));
      ASSERT_EQ(v.size(), 17u) << line;
      EXPECT_NEAR(v[15], 0.0, 1e-9);
      EXPECT_NEAR(v[16], 0.0, 1e-9);
      worst = std::max({worst, std::abs(v[13] - v[15]), std::abs(v[14] - v[16])});
      ++n;
    }
    EXPECT_GT(n, 4000);
    EXPECT_LT(worst, 0.5 * M_PI / 180.0);
    EXPECT_GT(worst, 0.0);  // the estimate is not the truth copied
  }

  // Without --csv the table is only printed: nothing is written, here or in the working folder.
  const fs::path cwd_csv = fs::current_path() / "estimate_metrics.csv";
  const bool had_cwd_csv = fs::exists(cwd_csv);
  const Result plain = runCli("estimate --dataset '" + dir + "'", tmp);
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_NE(plain.out.find("odom_fused"), std::string::npos) << plain.out;
  EXPECT_EQ(plain.out.find("written"), std::string::npos) << plain.out;
  EXPECT_EQ(fs::exists(cwd_csv), had_cwd_csv);
  EXPECT_FALSE(fs::exists(fs::path(dir) / "estimate_metrics.csv"));
  // --gt-treads needs treads.json: this recording has none.
  const Result treads = runCli("estimate --dataset '" + dir + "' --gt-treads", tmp);
  EXPECT_EQ(treads.code, 2);
  EXPECT_NE(treads.err.find("--gt-treads: " + dir + " has no treads.json"), std::string::npos) << treads.err;

  // Bad input: a missing folder exits 2 with one line.
  const Result bad = runCli("estimate --dataset '" + (tmp / "nope").string() + "'", tmp);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("polygmap: error:"), std::string::npos) << bad.err;
  fs::remove_all(tmp);
}

TEST(EstimateCommand, PrintsTheShippedUrdf) {
  const fs::path tmp = fs::temp_directory_path() / ("polygmap_estimate_urdf_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const Result r = runCli("estimate --print-urdf", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, slurp(std::string(POLYGMAP_SOURCE_DIR) + "/urdf/humanoid.urdf"));
  fs::remove_all(tmp);
}
