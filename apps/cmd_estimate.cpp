// `polygmap estimate --dataset DIR`: replays a recording's IMU, joint, contact and LIO streams
// through the state estimator and compares odom_base, odom_lidar and odom_fused with the base
// ground truth (the paper's Fig. 4): RMSE, 2 Hz high-pass jitter, final drift, height error.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "apps/commands.hpp"
#include "io/dataset.hpp"
#include "io/input_file.hpp"
#include "polygmap/core/error.hpp"
#include "polygmap/estimation/replay.hpp"
#include "polygmap/estimation/urdf_leg_kinematics.hpp"

#ifndef POLYGMAP_SOURCE_DIR
#define POLYGMAP_SOURCE_DIR "."
#endif

namespace polygmap::apps {
namespace {

struct EstimateOptions {
  ConfigOptions config;
  std::string dataset;
  std::string csv;  ///< "" : the table is only printed
  std::string trajectory;
  bool gt_treads = false;
  bool print_urdf = false;
};

std::string readText(const std::string& path) { return io::readTextFile(path, "URDF file"); }

std::shared_ptr<const estimation::LegKinematics> makeKinematics(const Config& cfg) {
  const auto& k = cfg.estimation.kinematics;
  if (k.source == "analytic") return std::make_shared<estimation::AnalyticLegKinematics>(cfg.robot);
  const std::string path = !k.urdf.empty() && k.urdf[0] == '/' ? k.urdf : std::string(POLYGMAP_SOURCE_DIR) + "/" + k.urdf;
  try {
    return std::make_shared<estimation::UrdfLegKinematics>(readText(path), k.base_frame, estimation::splitNames(k.contact_frames),
                                                           estimation::splitNames(k.joint_names));
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.rfind(path, 0) == 0) throw;  // names the file already
    throw InputError(path + ": " + what);
  }
}

bool insideXY(const std::vector<Eigen::Vector3d>& poly, const Eigen::Vector3d& p) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto &a = poly[i], &b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) in = !in;
  }
  return in;
}

void run(const EstimateOptions& o) {
  const Config cfg = o.config.load();
  if (o.print_urdf) {
    std::fputs(estimation::humanoidUrdf(cfg.robot).c_str(), stdout);
    return;
  }
  if (o.dataset.empty()) throw InputError("estimate: --dataset DIR is required");
  const auto kinematics = makeKinematics(cfg);  // a bad URDF is refused before the dataset is read
  io::refuseOutputOverInput("--csv", o.csv, {o.dataset});
  io::refuseOutputOverInput("--trajectory", o.trajectory, {o.dataset});
  if (!o.csv.empty() && !o.trajectory.empty()) io::refuseOutputOverInput("--csv", o.csv, {o.trajectory});
  const io::Dataset ds = io::readDataset(o.dataset);
  if (ds.imu.empty()) throw InputError(o.dataset + ": no IMU samples (imu.csv)");
  if (ds.joints.empty()) throw InputError(o.dataset + ": no joint samples (joints.csv)");

  estimation::StateEstimator est(cfg.estimation, kinematics);
  if (ds.camera.T_base_lidar) est.setLidarInBase(*ds.camera.T_base_lidar);
  // Odometry starts where the ground truth starts (drift is measured from a common origin).
  if (!ds.base_groundtruth.empty()) est.setInitialPose(estimation::interpolatePose(ds.base_groundtruth, ds.imu.front().t));
  if (o.gt_treads && ds.surfaces.empty()) throw InputError("--gt-treads: " + o.dataset + " has no treads.json (or it lists no surface)");
  if (o.gt_treads) {
    const std::vector<Surface> surfaces = ds.surfaces;
    est.setTreadHeightProvider([surfaces](const Eigen::Vector3d& c) -> std::optional<double> {
      std::optional<double> best;
      for (const auto& s : surfaces) {
        if (s.polygon.vertices.size() >= 3 && insideXY(s.polygon.vertices, c) &&
            (!best || std::abs(s.height - c.z()) < std::abs(*best - c.z()))) {
          best = s.height;
        }
      }
      return best;
    });
  }
  const estimation::SensorLog log{ds.imu, ds.joints, ds.contacts, ds.lio};
  const std::vector<estimation::Odometry> out = estimation::replay(est, log);
  const auto& st = est.stats();
  std::printf("estimate: %s: %zu outputs; accepted imu %ld joints %ld contacts %ld lio %ld; rejected %ld "
              "(non-finite %ld, backward %ld); lio gated %ld, followed jump %ld, too old %ld, clipped %ld\n",
              o.dataset.c_str(), out.size(), st.imu, st.joints, st.contacts, st.lio, st.rejected(), st.rejected_non_finite,
              st.rejected_backward, st.lio_gated, st.lio_followed_jump, st.lio_too_old, st.lio_limited);

  if (!o.trajectory.empty()) {
    std::ofstream tr(o.trajectory);
    if (!tr) throw InputError(o.trajectory + ": cannot write");
    // Roll and pitch (Z-Y-X Euler, rad) of the fused base and the truth: a camera attitude error
    // is a height error growing with range in the map.
    auto rollPitch = [](const Pose& P) {
      const Eigen::Matrix3d R = P.R();
      return Eigen::Vector2d(std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)));
    };
    tr << "t,base_x,base_y,base_z,lidar_x,lidar_y,lidar_z,fused_x,fused_y,fused_z,gt_x,gt_y,gt_z,"
          "fused_roll,fused_pitch,gt_roll,gt_pitch\n";
    for (const auto& x : out) {
      const std::optional<Pose> G =
          ds.base_groundtruth.empty() ? std::nullopt : std::optional<Pose>(estimation::interpolatePose(ds.base_groundtruth, x.t));
      const Eigen::Vector3d g = G ? G->translation : Eigen::Vector3d::Constant(NAN);
      const Eigen::Vector2d gr = G ? rollPitch(*G) : Eigen::Vector2d::Constant(NAN), fr = rollPitch(x.odom_fused);
      const Eigen::Vector3d l = x.has_lidar ? x.odom_lidar.translation : Eigen::Vector3d::Constant(NAN);
      char line[640];
      std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.7f,%.7f,%.7f,%.7f\n", x.t,
                    x.odom_base.translation.x(), x.odom_base.translation.y(), x.odom_base.translation.z(), l.x(), l.y(), l.z(),
                    x.odom_fused.translation.x(), x.odom_fused.translation.y(), x.odom_fused.translation.z(), g.x(), g.y(), g.z(),
                    fr.x(), fr.y(), gr.x(), gr.y());
      tr << line;
    }
  }
  if (ds.base_groundtruth.empty()) {
    std::printf("estimate: %s has no base_groundtruth.txt: no accuracy table\n", o.dataset.c_str());
    return;
  }
  const estimation::OdometryEvaluation ev = estimation::evaluate(out, ds.lio, est.lidarInBase(), ds.base_groundtruth);
  struct Row {
    const char* name;
    const estimation::OdometryMetrics* m;
    double rate;
  };
  const Row rows[3] = {{"odom_base", &ev.base, ev.output_rate_hz}, {"odom_lidar", &ev.lidar, ev.lidar_rate_hz},
                       {"odom_fused", &ev.fused, ev.output_rate_hz}};
  std::printf("%-11s %8s %9s %11s %12s %12s %10s %9s\n", "odometry", "samples", "rate_hz", "rmse_m", "jitter_2hz_m",
              "final_drift_m", "max_err_m", "max_dz_m");
  for (const auto& r : rows) {
    const double v[] = {r.rate, r.m->rmse, r.m->jitter, r.m->final_drift, r.m->max_error, r.m->max_z_error};
    for (double x : v) {
      if (!std::isfinite(x)) throw InputError(o.dataset + ": " + r.name + ": a non-finite metric (the recording's values overflow)");
    }
  }
  std::ostringstream csv;
  csv << "odometry,samples,rate_hz,rmse_m,jitter_2hz_m,final_drift_m,max_error_m,max_z_error_m\n";
  for (const auto& r : rows) {
    std::printf("%-11s %8d %9.1f %11.5f %12.5f %12.5f %10.5f %9.5f\n", r.name, r.m->samples, r.rate, r.m->rmse, r.m->jitter,
                r.m->final_drift, r.m->max_error, r.m->max_z_error);
    char line[256];
    std::snprintf(line, sizeof line, "%s,%d,%.3f,%.6f,%.6f,%.6f,%.6f,%.6f\n", r.name, r.m->samples, r.rate, r.m->rmse, r.m->jitter,
                  r.m->final_drift, r.m->max_error, r.m->max_z_error);
    csv << line;
  }
  if (o.csv.empty()) return;
  std::ofstream f(o.csv);
  if (!f) throw InputError(o.csv + ": cannot write");
  f << csv.str();
  if (!f.flush()) throw InputError(o.csv + ": write failed");
  std::printf("estimate: metrics written to %s\n", o.csv.c_str());
}

}  // namespace

void addEstimateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("estimate", "Replay a dataset through the state estimator; RMSE/jitter/drift of odom_base, odom_lidar, odom_fused");
  auto* o = new EstimateOptions();  // lives as long as the app (the process)
  o->config.addTo(*cmd);
  cmd->add_option("--dataset", o->dataset, "dataset folder (imu.csv, joints.csv, contacts.csv, lio.csv, base_groundtruth.txt)");
  cmd->add_option("--csv", o->csv, "also write the metrics table as CSV to this file (default: only printed)");
  cmd->add_option("--trajectory", o->trajectory, "also write the three odometries and the ground truth per IMU sample, with the fused and true roll and pitch (CSV)");
  cmd->add_flag("--gt-treads", o->gt_treads, "use treads.json as the tread heights under the feet (stand-in for the polygon map)");
  cmd->add_flag("--print-urdf", o->print_urdf, "print the URDF of the configured humanoid (urdf/humanoid.urdf) and exit");
  cmd->callback([o] { run(*o); });
}

}  // namespace polygmap::apps
