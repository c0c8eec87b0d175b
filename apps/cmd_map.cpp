// `polygmap map`: perception + polygon map over a recorded dataset, foothold candidates along the
// recorded path, and (with ground truth) a per-tread evaluation of the map and the footholds.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "apps/cli_checks.hpp"
#include "apps/commands.hpp"
#include "io/atomic_file.hpp"
#include "io/dataset.hpp"
#include "io/input_file.hpp"
#include "polygmap/core/error.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"
#include "polygmap/estimation/leg_kinematics.hpp"
#include "polygmap/estimation/replay.hpp"
#include "polygmap/foothold/foothold_generator.hpp"
#include "polygmap/mapping/polygon_map.hpp"
#include "polygmap/perception/plane_extractor.hpp"
#include "polygmap/perception/self_filter.hpp"

namespace polygmap::apps {

namespace {

struct MapOptions {
  ConfigOptions config;
  std::string dataset, out, poses = "groundtruth";
  int every = 1, foothold_every = 5;
  double drift = 0.0, drift_after = 0.0;
};


nlohmann::json toJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Signed distance (inside positive) from point p to the boundary of a CCW ring.
double insideDistance(const mapping::Ring2& ring, const Eigen::Vector2d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < ring.size(); ++i) {
    const Eigen::Vector2d a = ring[i], b = ring[(i + 1) % ring.size()];
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(1e-18, ab.squaredNorm()), 0.0, 1.0);
    d = std::min(d, (a + t * ab - p).norm());
  }
  return pointInPolygon(ring, p) ? d : -d;
}

// Margin of the foot rectangle on the true surface under it: the smallest inside distance over
// points along the rectangle's outline (negative = overhangs). Also returns the surface id.
std::pair<int, double> footMargin(const std::vector<Surface>& surfaces, const foothold::FootholdCandidate& c,
                                  const FootGeometry& foot) {
  int best_id = -1;
  double best = -std::numeric_limits<double>::infinity();
  const double ax = 0.5 * foot.length, ay = 0.5 * foot.width, cs = std::cos(c.yaw), sn = std::sin(c.yaw);
  for (const Surface& s : surfaces) {
    if (std::abs(s.polygon.heightAt(c.position.x(), c.position.y()) - c.position.z()) > 0.03) continue;
    mapping::Ring2 ring = mapping::projectXY(s.polygon);
    if (signedArea(ring) < 0) std::reverse(ring.begin(), ring.end());
    if (!pointInPolygon(ring, c.position.head<2>())) continue;
    double m = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 20; ++i) {
      for (int side = 0; side < 4; ++side) {
        const double u = -1.0 + 2.0 * i / 20.0;
        const double lx = side < 2 ? u * ax : (side == 2 ? -ax : ax);
        const double ly = side < 2 ? (side == 0 ? -ay : ay) : u * ay;
        const Eigen::Vector2d p = c.position.head<2>() + Eigen::Vector2d(cs * lx - sn * ly, sn * lx + cs * ly);
        m = std::min(m, insideDistance(ring, p));
      }
    }
    if (m > best) {
      best = m;
      best_id = s.id;
    }
  }
  return {best_id, best};
}

// Where outlines end relative to the true tread edges: every outline is sampled every 5 mm, each
// sample is assigned to its nearest true edge (3 cm clear of the edge's ends, and within 5 cm of
// it, so a view cut by the image border is not counted) and its signed distance along that edge's
// outward normal is taken (+ = past the true edge). Per (polygon, edge) the mean; edges classed by
// their outward normal against the robot heading: "front" faces the robot (a tread's nose as it
// is approached), "back" faces away, "side" otherwise.
struct EdgeBias {
  std::vector<double> cls[3];  // front, back, side
  static constexpr const char* kNames[3] = {"front", "back", "side"};

  void add(const std::vector<Surface>& surfaces, const mapping::Ring2& ring, double z, double heading) {
    if (ring.size() < 3) return;
    const Surface* best = nullptr;
    double best_ov = 0.0;
    for (const Surface& s : surfaces) {
      if (std::abs(s.height - z) > 0.03) continue;
      mapping::Ring2 t = mapping::projectXY(s.polygon);
      if (signedArea(t) < 0) std::reverse(t.begin(), t.end());
      const double ov = mapping::intersectXY(ring, t).area;
      if (ov > best_ov) {
        best_ov = ov;
        best = &s;
      }
    }
    if (!best || best_ov < 0.5 * std::abs(signedArea(ring))) return;
    mapping::Ring2 t = mapping::projectXY(best->polygon);
    if (signedArea(t) < 0) std::reverse(t.begin(), t.end());
    const size_t ne = t.size();
    std::vector<double> sum(ne, 0.0);
    std::vector<int> cnt(ne, 0);
    for (size_t i = 0; i < ring.size(); ++i) {
      const Eigen::Vector2d a = ring[i], b = ring[(i + 1) % ring.size()];
      const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.005)));
      for (int k = 0; k < steps; ++k) {
        const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / steps);
        int e_best = -1;
        double d_best = 1e300, off = 0.0;
        for (size_t e = 0; e < ne; ++e) {
          const Eigen::Vector2d ea = t[e], eb = t[(e + 1) % ne], ab = eb - ea;
          const double len = ab.norm();
          if (len < 0.07) continue;
          const double s = (p - ea).dot(ab) / len;
          const double sc = std::clamp(s, 0.0, len);
          const double d = (ea + ab * (sc / len) - p).norm();
          if (d < d_best) {
            d_best = d;
            e_best = (s >= 0.03 && s <= len - 0.03) ? static_cast<int>(e) : -1;
            const Eigen::Vector2d nrm(ab.y() / len, -ab.x() / len);  // outward for a CCW ring
            off = (p - ea).dot(nrm);
          }
        }
        if (e_best < 0 || std::abs(off) > 0.05) continue;
        sum[e_best] += off;
        ++cnt[e_best];
      }
    }
    const Eigen::Vector2d h(std::cos(heading), std::sin(heading));
    for (size_t e = 0; e < ne; ++e) {
      if (cnt[e] < 3) continue;
      const Eigen::Vector2d ab = t[(e + 1) % ne] - t[e];
      const Eigen::Vector2d nrm = Eigen::Vector2d(ab.y(), -ab.x()).normalized();
      const double c = nrm.dot(h);
      cls[c < -0.7 ? 0 : (c > 0.7 ? 1 : 2)].push_back(sum[e] / cnt[e]);
    }
  }

  void print(const char* what) const {
    std::printf("%s (mm past the true edge, + = bleeds out; per polygon edge):", what);
    for (int k = 0; k < 3; ++k) {
      std::vector<double> v = cls[k];
      if (v.empty()) {
        std::printf("  %s -", kNames[k]);
        continue;
      }
      std::sort(v.begin(), v.end());
      auto q = [&](double f) { return 1000 * v[std::min(v.size() - 1, static_cast<size_t>(f * (v.size() - 1) + 0.5))]; };
      std::printf("  %s n=%zu median %+.1f p10 %+.1f p90 %+.1f max %+.1f", kNames[k], v.size(), q(0.5), q(0.1), q(0.9), 1000 * v.back());
    }
    std::printf("\n");
  }
};

int runMap(const MapOptions& o) {
  const Config cfg = o.config.load();
  io::refuseOutputOverInput("--out", o.out, {o.dataset});
  const io::Dataset ds = io::readDataset(o.dataset);
  if (ds.frames.empty()) throw InputError(o.dataset + "/depth.txt: lists no depth frames (empty or only comments)");
  if (o.poses != "groundtruth" && o.poses != "lio" && o.poses != "fused") {
    throw InputError("--poses " + o.poses + ": expected groundtruth, lio or fused");
  }
  prepareOutputFolder(o.out, {"map.json", "footholds.json"});  // refused before the run, not after it
  if (o.poses == "fused" && (ds.imu.empty() || ds.joints.empty() || !ds.camera.T_base_camera)) {
    throw InputError(o.dataset + ": --poses fused needs imu.csv, joints.csv and camera_in_base in camera.yaml");
  }
  if (o.poses == "groundtruth" && ds.camera_groundtruth.empty()) throw InputError(o.dataset + ": no groundtruth.txt for --poses groundtruth");
  if (o.poses == "lio" && (ds.lio.empty() || !ds.camera.T_base_lidar || !ds.camera.T_base_camera)) {
    throw InputError(o.dataset + ": --poses lio needs lio.csv and camera_in_base/lidar_in_base in camera.yaml");
  }
  std::vector<StampedPose> est_world_base;  // lio or fused base poses
  if (o.poses == "lio") {
    for (const auto& s : ds.lio) est_world_base.push_back({s.t, s.T_world_lidar * ds.camera.T_base_lidar->inverse()});
  } else if (o.poses == "fused") {
    // The state estimator over the recorded IMU, joints, contacts and LIO (as `polygmap estimate`,
    // analytic leg kinematics as in the Pipeline; no initial pose: the first LIO sample aligns it,
    // no ground truth is used). Offline, the map's tread heights cannot feed back into it.
    estimation::StateEstimator est(cfg.estimation, std::make_shared<estimation::AnalyticLegKinematics>(cfg.robot));
    if (ds.camera.T_base_lidar) est.setLidarInBase(*ds.camera.T_base_lidar);
    const estimation::SensorLog log{ds.imu, ds.joints, ds.contacts, ds.lio};
    // Before the first LIO sample the estimator has no world alignment (it starts at the
    // identity): those poses would map the first frames ~0.8 m too low, so they are not used.
    const double aligned = ds.lio.empty() ? -1e300 : ds.lio.front().t_arrival;
    for (const auto& x : estimation::replay(est, log)) {
      if (x.t >= aligned) est_world_base.push_back({x.t, x.odom_fused});
    }
    std::printf("polygmap map: fused poses from the state estimator: %zu outputs (%ld IMU, %ld LIO samples accepted)\n",
                est_world_base.size(), est.stats().imu, est.stats().lio);
  }

  perception::PlaneExtractor extractor(cfg.perception, ds.camera.intrinsics);
  // The robot's own legs cut out of each frame before perception, as the pipeline does (the
  // recorded joint angles at the frame; needs the camera's mount in the base).
  const bool cut_legs = cfg.perception.self_filter.enabled && !ds.joints.empty() && ds.camera.T_base_camera.has_value();
  perception::SelfFilter self_filter(ds.camera.intrinsics, static_cast<float>(cfg.perception.validity.min_range),
                                     static_cast<float>(cfg.perception.validity.max_range));
  mapping::PolygonMap map(cfg.mapping);
  const foothold::FootholdGenerator footholds(cfg.foothold, cfg.robot.foot);
  const HumanoidKinematics kin(cfg.robot);
  nlohmann::json fh = nlohmann::json::array();
  nlohmann::json rejected = nlohmann::json::array();  // every frame polygon the map refused, and why
  int frames = 0, perceived = 0, fh_runs = 0, fh_found = 0, xy_frames = 0;
  // [0]: p*, [1]: p**
  int fh_checked[2] = {0, 0}, fh_unsafe[2] = {0, 0};
  double fh_min_margin[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  size_t joint_i = 0;
  EdgeBias frame_bias, map_bias;
  double last_yaw = 0.0;
  for (size_t i = 0; i < ds.frames.size(); i += static_cast<size_t>(std::max(1, o.every))) {
    const Timestamp t = ds.frames[i].t;
    std::optional<Pose> T_wc, T_wb;
    if (o.poses == "groundtruth") {
      T_wc = poseAtTime(ds.camera_groundtruth, t);
      T_wb = poseAtTime(ds.base_groundtruth, t);
    } else {
      T_wb = poseAtTime(est_world_base, t);
      if (T_wb) T_wc = *T_wb * *ds.camera.T_base_camera;
    }
    if (!T_wc) continue;
    if (o.drift != 0.0 && t >= o.drift_after) {
      T_wc->translation.z() += o.drift;
      if (T_wb) T_wb->translation.z() += o.drift;
    }
    ++frames;
    DepthImage depth = ds.depth(i);
    while (joint_i + 1 < ds.joints.size() && ds.joints[joint_i + 1].t <= t) ++joint_i;
    if (cut_legs) {
      self_filter.apply(depth.depth, perception::legShapeInCamera(kin, ds.joints[joint_i].q, *ds.camera.T_base_camera,
                                                                  cfg.perception.self_filter.margin));
    }
    const auto pr = extractor.extract(depth, *T_wc);
    perceived += static_cast<int>(pr.polygons.size());
    if (!ds.surfaces.empty() && T_wb) {
      for (const auto& p : pr.polygons) {
        const mapping::Ring2 ring = mapping::projectXY(p);
        if (ring.size() < 3) continue;
        mapping::Ring2 r = ring;
        if (signedArea(r) < 0) std::reverse(r.begin(), r.end());
        const Eigen::Vector2d c = mapping::ringCentroid(r);
        frame_bias.add(ds.surfaces, r, p.heightAt(c.x(), c.y()) - o.drift * (t >= o.drift_after), T_wb->yaw());
      }
      last_yaw = T_wb->yaw();
    }
    mapping::MapFrame f;
    f.stamp = t;
    f.polygons = pr.polygons;
    f.T_world_base = T_wb;
    mapping::DepthView view;
    view.T_world_cam = *T_wc;
    view.intrinsics = ds.camera.intrinsics;
    view.depth = &depth;
    view.min_range = static_cast<float>(cfg.perception.validity.min_range);
    view.max_range = static_cast<float>(cfg.perception.validity.max_range);
    view.noise_sigma_a = cfg.perception.ransac.noise_sigma_a;  // the sensor's noise model, as the pipeline passes it
    view.noise_sigma_b = cfg.perception.ransac.noise_sigma_b;
    f.view = view;
    const mapping::MapUpdateStats us = map.addFrame(f);
    xy_frames += us.xy_rank > 0;
    for (const mapping::RejectedPolygon& rp : us.rejections) {
      rejected.push_back({{"frame", i}, {"t", t}, {"polygon", rp.index}, {"reason", mapping::toString(rp.reason)},
                          {"area", rp.area}});
    }
    // Footholds from the map, with z_foot from the recorded joint angles (forward kinematics).
    if (!T_wb || ds.joints.empty() || (frames % std::max(1, o.foothold_every)) != 0) continue;
    const auto& q = ds.joints[joint_i].q;
    // Where a foot commanded in the odometry frame lands in the world: the odometry's error at
    // this time applied to it (identity with ground-truth poses). The true margins below are
    // of the foot as the robot would place it, not of the candidate's odometry coordinates
    // read as world ones (that would count the LIO's drift as a foothold error).
    Pose odom_to_world;
    if (o.poses != "groundtruth") {
      if (const auto T_true = poseAtTime(ds.base_groundtruth, t)) odom_to_world = *T_true * T_wb->inverse();
    }
    // The map's heights are where it first measured them, its outlines a second or two behind
    // the odometry: express the base (and so the soles) in the map's frame too (the odometry's
    // smoothed offset against it, as the pipeline does), and the candidates back in the odometry's.
    const Eigen::Vector3d odom_offset = map.odometryOffset();
    T_wb->translation -= odom_offset;
    const Pose left = *T_wb * kin.soleInBase(Side::Left, q.head<6>());
    const Pose right = *T_wb * kin.soleInBase(Side::Right, q.tail<6>());
    const auto res = footholds.generate(map.polygons(), *T_wb, left, right);
    ++fh_runs;
    nlohmann::json j{{"t", t}, {"found", res.found()}, {"reason", res.reason}, {"z_foot", res.z_foot},
                     {"theta_rel", res.theta_rel}};
    auto cand = [&](const char* name, const std::optional<foothold::FootholdCandidate>& c) {
      const int w = std::string(name) == "primary" ? 0 : 1;
      if (!c) return;
      nlohmann::json cj{{"position", toJson(c->position)}, {"yaw", c->yaw}, {"edge_distance", c->edge_distance},
                        {"foot_margin", c->foot_margin}};
      if (!ds.surfaces.empty()) {
        foothold::FootholdCandidate placed = *c;
        placed.position = odom_to_world * Eigen::Vector3d(c->position + odom_offset);
        placed.yaw = c->yaw + odom_to_world.yaw();
        const auto [id, m] = footMargin(ds.surfaces, placed, cfg.robot.foot);
        cj["true_surface"] = id;
        cj["true_margin"] = m;
        ++fh_checked[w];
        fh_min_margin[w] = std::min(fh_min_margin[w], m);
        if (m < 0.01) ++fh_unsafe[w];
      }
      j[name] = cj;
    };
    cand("primary", res.primary);
    cand("secondary", res.secondary);
    fh_found += res.found();
    fh.push_back(j);
  }

  nlohmann::json mj;
  mj["dataset"] = o.dataset;
  mj["poses"] = o.poses;
  mj["frames"] = frames;
  // The odometry's offset against the map at the end (x, y from the frames' drop-off edges, z
  // from the height drift), m: what a planner with the current odometry adds to the map.
  mj["odometry_offset"] = toJson(map.odometryOffset());
  mj["polygons"] = nlohmann::json::array();
  for (const auto& [id, m] : map.entries()) {
    nlohmann::json pj{{"id", id}, {"normal", toJson(m.polygon.normal)}, {"offset", m.polygon.offset}, {"area", m.polygon.area},
                      {"observations", m.observations}, {"confirmed", m.confirmed}, {"first_seen", m.first_seen},
                      {"last_seen", m.last_seen}};
    pj["vertices"] = nlohmann::json::array();
    for (const auto& v : m.polygon.vertices) pj["vertices"].push_back(toJson(v));
    mj["polygons"].push_back(pj);
  }
  if (const char* dump = std::getenv("POLYGMAP_VOTE_DUMP")) {  // debugging aid: the vote rasters
    std::ofstream vd(dump);
    for (const auto& [id, m] : map.entries()) {
      const auto& R = m.votes;
      vd << "polygon " << id << " x0 " << R.x0 << " y0 " << R.y0 << " w " << R.width << " h " << R.height << "\n";
      for (int j = 0; j < R.height; ++j) {
        for (int i = 0; i < R.width; ++i) vd << R.inside[j * R.width + i] << "/" << R.seen[j * R.width + i] << " ";
        vd << "\n";
      }
    }
  }
  const auto& tot = map.totals();
  mj["totals"] = {{"input", tot.input}, {"rejected", tot.rejected}, {"merged", tot.merged}, {"created", tot.created},
                  {"removed_unconfirmed", tot.removed_unconfirmed}, {"removed_seen_through", tot.removed_seen_through},
                  {"removed_far", tot.removed_far}};
  mj["rejected"] = rejected;
  std::string by_reason;
  nlohmann::json rejected_by = nlohmann::json::object();
  for (int k = 1; k < mapping::kPolygonDefects; ++k) {
    if (tot.rejected_by[k] == 0) continue;
    const char* why = mapping::toString(static_cast<mapping::PolygonDefect>(k));
    by_reason += (by_reason.empty() ? " (" : ", ") + std::to_string(tot.rejected_by[k]) + " " + why;
    rejected_by[why] = tot.rejected_by[k];
  }
  if (!by_reason.empty()) by_reason += ")";
  mj["totals"]["rejected_by"] = rejected_by;
  std::printf("polygmap map: %d frames, %d perceived polygons -> %zu map polygons (%zu confirmed); rejected %d%s, "
              "removed: %d unconfirmed, %d seen through, %d far\n",
              frames, perceived, map.size(), map.polygons().size(), tot.rejected, by_reason.c_str(),
              tot.removed_unconfirmed, tot.removed_seen_through, tot.removed_far);
  const Eigen::Vector3d odom_end = 1e3 * map.odometryOffset();
  std::printf("odometry against the map at the end: %+.1f %+.1f mm in XY (from %d frames' drop-off edges), %+.1f mm in height\n",
              odom_end.x(), odom_end.y(), xy_frames, odom_end.z());

  // Evaluation against the ground-truth surfaces.
  if (!ds.surfaces.empty()) {
    std::vector<int> matched_by(map.entries().size() + 1, 0);
    std::vector<const mapping::MapPolygon*> confirmed;
    for (const auto& [id, m] : map.entries()) {
      if (m.confirmed) confirmed.push_back(&m);
    }
    std::vector<bool> used(confirmed.size(), false);
    nlohmann::json ev = nlohmann::json::array();
    int missed = 0, duplicated = 0;
    double worst_dz = 0.0, worst_iou = 1.0;
    std::printf("%-12s %6s %8s %10s %6s\n", "surface", "height", "matches", "dz_mm", "IoU");
    for (const Surface& s : ds.surfaces) {
      mapping::Ring2 ring = mapping::projectXY(s.polygon);
      if (signedArea(ring) < 0) std::reverse(ring.begin(), ring.end());
      const Eigen::Vector2d c = mapping::ringCentroid(ring);
      int count = 0;
      double best_iou = 0.0, best_dz = 0.0;
      for (size_t k = 0; k < confirmed.size(); ++k) {
        const auto& m = *confirmed[k];
        const double dz = m.polygon.heightAt(c.x(), c.y()) - s.height;
        if (std::abs(dz) > 0.05) continue;
        const auto ov = mapping::intersectXY(m.outline, ring);
        if (ov.area < 0.3 * m.polygon.area && ov.area < 0.3 * std::abs(signedArea(ring))) continue;
        used[k] = true;
        ++count;
        const double iou = mapping::iouXY(m.outline, ring);
        if (iou > best_iou) {
          best_iou = iou;
          best_dz = dz;
        }
      }
      if (count == 0) ++missed;
      if (count > 1) ++duplicated;
      if (count > 0 && s.name != "floor") {
        worst_dz = std::max(worst_dz, std::abs(best_dz));
        worst_iou = std::min(worst_iou, best_iou);
      }
      std::printf("%-12s %6.3f %8d %10.1f %6.3f\n", s.name.c_str(), s.height, count, 1000 * best_dz, best_iou);
      ev.push_back({{"surface", s.id}, {"name", s.name}, {"matches", count}, {"height_error", best_dz}, {"iou", best_iou}});
    }
    for (const auto* m : confirmed) {
      const Eigen::Vector2d c = mapping::ringCentroid(m->outline);
      map_bias.add(ds.surfaces, m->outline, m->polygon.heightAt(c.x(), c.y()), last_yaw);
    }
    frame_bias.print("perception outlines, every frame");
    map_bias.print("map outlines, final");
    int spurious = 0;
    for (size_t k = 0; k < confirmed.size(); ++k) spurious += !used[k];
    std::printf("missed %d, duplicated %d, spurious %d; treads seen: worst |dz| %.1f mm, worst IoU %.3f\n", missed, duplicated,
                spurious, 1000 * worst_dz, worst_iou);
    mj["evaluation"] = {{"surfaces", ev}, {"missed", missed}, {"duplicated", duplicated}, {"spurious", spurious},
                        {"worst_height_error", worst_dz}, {"worst_iou", worst_iou}};
  }
  std::printf("footholds: %d runs, %d with p*%s\n", fh_runs, fh_found,
              o.poses == "groundtruth"       ? ""
              : ds.base_groundtruth.empty() ? " (no base_groundtruth.txt: checked at their odometry coordinates)"
                                            : " (checked where the robot would place them: moved by the pose error at their time)");
  for (int w = 0; w < 2; ++w) {
    std::printf("  %s: %d checked on the true treads, %d with < 1 cm to spare, min margin %.1f mm\n", w ? "p**" : "p* ",
                fh_checked[w], fh_unsafe[w], fh_checked[w] ? 1000 * fh_min_margin[w] : 0.0);
  }
  writeFileAtomic(o.out + "/footholds.json", nlohmann::json{{"footholds", fh}}.dump(1) + "\n");
  writeFileAtomic(o.out + "/map.json", mj.dump(1) + "\n");  // last: the map is there when everything is
  return 0;
}

}  // namespace

void addMapCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("map", "Perception + polygon map over a dataset; footholds along the recorded path");
  auto* o = new MapOptions();  // lives as long as the app (the process)
  o->config.addTo(*cmd);
  cmd->add_option("--dataset", o->dataset, "dataset folder (TUM-style, see io/dataset.hpp)")->required();
  cmd->add_option("--out", o->out, "output folder for map.json and footholds.json")->required();
  cmd->add_option("--poses", o->poses, "camera poses: groundtruth | lio | fused (the state estimator over imu/joints/contacts/lio)");
  cmd->add_option("--every", o->every, "use every n-th depth frame, in [1, 1000000]")->check(integerIn(1, 1000000));
  cmd->add_option("--foothold-every", o->foothold_every, "generate footholds every n-th used frame, in [1, 1000000]")
      ->check(integerIn(1, 1000000));
  cmd->add_option("--inject-drift", o->drift, "add this height drift (m, in [-10, 10]) to the poses from --drift-after on")
      ->check(finiteIn(-10.0, 10.0));
  cmd->add_option("--drift-after", o->drift_after, "time (s, in [0, 1e10]) the injected drift starts")->check(finiteIn(0.0, 1e10));
  cmd->callback([o] {
    const int rc = runMap(*o);
    if (rc != 0) std::exit(rc);
  });
}

}  // namespace polygmap::apps
