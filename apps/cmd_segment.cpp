// `polygmap segment`: the perception stage on one depth PNG (polygons.json + overlay.png), or
// over every frame of a dataset (per-frame time, polygon count, accuracy against ground truth).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/cli_checks.hpp"
#include "apps/commands.hpp"
#include "io/atomic_file.hpp"
#include "io/dataset.hpp"
#include "io/png16.hpp"
#include "polygmap/core/error.hpp"
#include "polygmap/core/simple_polygon.hpp"
#include "polygmap/perception/plane_extractor.hpp"

namespace polygmap::apps {

namespace {

struct SegmentOptions {
  ConfigOptions config;
  std::string depth, camera, pose, out, dataset;
  int every = 1;
};

// Optical frame -> a level world frame (x forward, y left, z up) at the origin: the default
// when no pose is given, so "up" is the camera's -y.
Pose levelCamera() {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Pose(R, Eigen::Vector3d::Zero());
}

Pose parsePose(const std::string& s) {
  std::istringstream is(s);
  double v[7];
  for (double& x : v) {
    if (!(is >> x)) throw InputError("--pose \"" + s + "\": expected 7 numbers \"tx ty tz qx qy qz qw\"");
  }
  std::string rest;
  if (is >> rest) throw InputError("--pose \"" + s + "\": expected exactly 7 numbers");
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (!(std::abs(q.norm() - 1.0) < 1e-3)) throw InputError("--pose: quaternion (qx qy qz qw) must have unit norm");
  return Pose(q, Eigen::Vector3d(v[0], v[1], v[2]));
}


perception::PerceptionParams paramsFor(const Config& cfg, const io::DatasetCamera& cam) {
  perception::PerceptionParams p = cfg.perception;
  if (cam.min_range > 0) p.validity.min_range = cam.min_range;
  if (cam.max_range > 0) p.validity.max_range = cam.max_range;
  return p;
}

// The per-stage wall times of one frame, ms (PerceptionResult::timings).
nlohmann::json timingsJson(const perception::StageTimings& t) {
  return {{"validity", t.validity}, {"diffusion", t.diffusion}, {"normals", t.normals}, {"contours", t.contours},
          {"planes", t.planes},     {"world", t.world},         {"total", t.total}};
}

// "validity 0.10 diffusion 0.52 ... ms": where a frame's time went.
std::string timingsText(const perception::StageTimings& t) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "validity %.2f diffusion %.2f normals %.2f contours %.2f planes %.2f world %.2f",
                t.validity, t.diffusion, t.normals, t.contours, t.planes, t.world);
  return buf;
}

nlohmann::json resultJson(const perception::PerceptionResult& r) {
  nlohmann::json polys = nlohmann::json::array();
  for (size_t i = 0; i < r.polygons.size(); ++i) {
    const Polygon3& P = r.polygons[i];
    nlohmann::json v = nlohmann::json::array();
    for (const auto& p : P.vertices) v.push_back({p.x(), p.y(), p.z()});
    polys.push_back({{"id", static_cast<int>(i)},
                     {"vertices", v},
                     {"normal", {P.normal.x(), P.normal.y(), P.normal.z()}},
                     {"offset", P.offset},
                     {"area", P.area},
                     {"inlier_ratio", P.inlier_ratio},
                     {"rms_residual", P.rms_residual},
                     {"stamp", P.stamp}});
  }
  nlohmann::json regions = nlohmann::json::array();
  for (const auto& reg : r.regions) {
    nlohmann::json px = nlohmann::json::array();
    for (const auto& p : reg.polygon_px) px.push_back({p.x, p.y});
    regions.push_back({{"polygon_px", px},
                       {"area_px", reg.area_px},
                       {"status", reg.status},
                       {"polygon", reg.polygon_index},
                       {"moves_undone", reg.moves_undone}});
  }
  return {{"polygons", polys}, {"regions", regions}, {"valid_pixels", r.valid_pixels}, {"timings_ms", timingsJson(r.timings)}};
}

// Outlines of a frame that cross themselves: each region's image polygon (kept or not) and each
// output polygon's XY ring (what the map's checkPolygon tests). Perception never gives one; the
// count is the check a user can run on their own sensor's frames.
struct OutlineCheck {
  int image = 0, image_crossing = 0, world = 0, world_crossing = 0, moves_undone = 0;
  void add(const perception::PerceptionResult& r) {
    for (const auto& reg : r.regions) {
      if (reg.polygon_px.size() < 3) continue;
      ++image;
      moves_undone += reg.moves_undone;
      image_crossing += !isSimplePolygon(reg.polygon_px.size(), [&](size_t k) {
        return Eigen::Vector2d(reg.polygon_px[k].x, reg.polygon_px[k].y);
      });
    }
    for (const Polygon3& P : r.polygons) {
      ++world;
      world_crossing += !isSimplePolygon(P.vertices.size(), [&](size_t k) { return Eigen::Vector2d(P.vertices[k].head<2>()); });
    }
  }
};

// Normal image (upsampled) with every region's polygon: kept ones green and numbered, dropped
// ones red; invalid depth black.
cv::Mat overlay(const perception::PlaneExtractor& ex, const DepthImage& depth, const perception::PerceptionResult& r) {
  cv::Mat img;
  cv::resize(ex.normalColour(), img, cv::Size(depth.width(), depth.height()), 0, 0, cv::INTER_NEAREST);
  const auto& v = ex.params().validity;
  for (int y = 0; y < depth.height(); ++y) {
    for (int x = 0; x < depth.width(); ++x) {
      if (!DepthImage::isValid(depth.depth(y, x), static_cast<float>(v.min_range), static_cast<float>(v.max_range))) {
        img.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 0, 0);
      }
    }
  }
  cv::Mat fill = img.clone();
  for (const auto& reg : r.regions) {
    std::vector<cv::Point> pts;
    for (const auto& p : reg.polygon_px) pts.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    if (pts.size() < 3) continue;
    if (reg.kept) cv::fillPoly(fill, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(0, 200, 0));
  }
  cv::addWeighted(img, 0.6, fill, 0.4, 0.0, img);
  for (const auto& reg : r.regions) {
    std::vector<cv::Point> pts;
    for (const auto& p : reg.polygon_px) pts.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    if (pts.size() < 3) continue;
    cv::polylines(img, std::vector<std::vector<cv::Point>>{pts}, true, reg.kept ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255),
                  reg.kept ? 2 : 1, cv::LINE_AA);
    if (reg.kept) {
      cv::Point2f c(0, 0);
      for (const auto& p : reg.polygon_px) c += p;
      c *= 1.0f / static_cast<float>(reg.polygon_px.size());
      const Polygon3& P = r.polygons[reg.polygon_index];
      char label[64];
      std::snprintf(label, sizeof label, "#%d z=%.3f", reg.polygon_index, P.meanHeight());
      cv::putText(img, label, c, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    }
  }
  return img;
}

DepthImage readDepthPng(const std::string& path, const io::DatasetCamera& cam) {
  // The header first (regular file, PNG, 16-bit, the camera's size): decoding a FIFO would
  // block, and a PNG declaring a huge size would allocate it before failing.
  const std::string why = io::checkPng(path, cam.intrinsics);
  if (!why.empty()) throw InputError(path + ": " + why);
  return DepthImage::fromRaw16(io::decodePng16(path, cam.intrinsics.width, cam.intrinsics.height), 1.0 / cam.depth_scale);
}

void segmentOne(const SegmentOptions& o) {
  if (o.camera.empty()) throw InputError("segment: --depth needs --camera camera.yaml");
  if (o.out.empty()) throw InputError("segment: --depth needs --out DIR");
  prepareOutputFolder(o.out, {"polygons.json", "overlay.png"});
  const Config cfg = o.config.load();
  const io::DatasetCamera cam = io::readCameraYaml(o.camera);
  const DepthImage depth = readDepthPng(o.depth, cam);
  const Pose T = o.pose.empty() ? levelCamera() : parsePose(o.pose);
  perception::PlaneExtractor ex(paramsFor(cfg, cam), cam.intrinsics);
  const perception::PerceptionResult r = ex.extract(depth, T);
  if (!r.reason.empty()) throw InputError(o.depth + ": " + r.reason);
  writeFileAtomic(o.out + "/polygons.json", resultJson(r).dump(2) + "\n");
  if (!cv::imwrite(o.out + "/overlay.png", overlay(ex, depth, r))) throw InputError(o.out + "/overlay.png: cannot write");
  std::printf("%zu polygons (%zu regions) in %.2f ms (%s ms) -> %s/polygons.json, overlay.png\n", r.polygons.size(),
              r.regions.size(), r.timings.total, timingsText(r.timings).c_str(), o.out.c_str());
  for (const auto& P : r.polygons) {
    std::printf("  area %.3f m2  height %.3f m  normal (%.3f %.3f %.3f)  inliers %.3f  rms %.1f mm\n", P.area,
                P.meanHeight(), P.normal.x(), P.normal.y(), P.normal.z(), P.inlier_ratio, P.rms_residual * 1e3);
  }
}

// Accuracy of one frame against treads.json. Each polygon's area is sampled on a 1 cm grid; a
// sample is on surface k when k's xy polygon contains it and the planes agree within 5 mm there
// (a floor split into pieces is still one walkable plane). The polygon is on a walkable surface
// when >= 75% of its samples are (its outline may overhang by up to the 2 cm boundary tolerance);
// its height error is the mean over its samples on the surface most of them are on.
struct Accuracy {
  int polygons = 0, matched = 0, false_pos = 0;
  std::vector<double> height_err, normal_err_deg;
  std::vector<int> detected_ids;
};

Accuracy evaluate(const std::vector<Surface>& surfaces, const std::vector<Polygon3>& polys) {
  Accuracy a;
  std::vector<std::vector<Eigen::Vector2d>> sxy(surfaces.size());
  for (size_t k = 0; k < surfaces.size(); ++k)
    for (const auto& v : surfaces[k].polygon.vertices) sxy[k].push_back(v.head<2>());
  for (const auto& P : polys) {
    ++a.polygons;
    std::vector<Eigen::Vector2d> pxy;
    double x1 = 1e18, x2 = -1e18, y1 = 1e18, y2 = -1e18;
    for (const auto& v : P.vertices) {
      pxy.push_back(v.head<2>());
      x1 = std::min(x1, v.x()), x2 = std::max(x2, v.x()), y1 = std::min(y1, v.y()), y2 = std::max(y2, v.y());
    }
    const double step = std::max(0.01, std::sqrt((x2 - x1) * (y2 - y1) / 20000.0));  // <= ~20000 samples
    std::vector<int> on(surfaces.size(), 0);
    std::vector<double> err(surfaces.size(), 0.0);
    int n = 0, on_any = 0;
    for (double x = x1 + 0.5 * step; x < x2; x += step) {
      for (double y = y1 + 0.5 * step; y < y2; y += step) {
        if (!pointInPolygon(pxy, {x, y})) continue;
        ++n;
        bool any = false;
        for (size_t k = 0; k < surfaces.size(); ++k) {
          const double e = std::abs(P.heightAt(x, y) - surfaces[k].height);
          if (e <= 0.005 && pointInPolygon(sxy[k], {x, y})) ++on[k], err[k] += e, any = true;
        }
        on_any += any;
      }
    }
    const size_t best = static_cast<size_t>(std::max_element(on.begin(), on.end()) - on.begin());
    if (n == 0 || surfaces.empty() || on_any < 0.75 * n) {
      ++a.false_pos;
      continue;
    }
    ++a.matched;
    a.height_err.push_back(err[best] / on[best]);
    a.normal_err_deg.push_back(std::acos(std::clamp(P.normal.z(), -1.0, 1.0)) * 180.0 / M_PI);
    a.detected_ids.push_back(surfaces[best].id);
  }
  return a;
}

void segmentDataset(const SegmentOptions& o) {
  if (!o.out.empty()) prepareOutputFolder(o.out, {"segment.json"});
  const Config cfg = o.config.load();
  const io::Dataset ds = io::readDataset(o.dataset);
  if (ds.frames.empty()) throw InputError(o.dataset + "/depth.txt: lists no depth frames (empty or only comments)");
  perception::PlaneExtractor ex(paramsFor(cfg, ds.camera), ds.camera.intrinsics);
  const bool have_gt = !ds.camera_groundtruth.empty();
  if (!have_gt) std::fprintf(stderr, "%s: no groundtruth.txt: level camera pose, no accuracy figures\n", o.dataset.c_str());
  std::vector<double> times, herr, nerr;
  std::vector<perception::StageTimings> stage_times;
  OutlineCheck outlines;
  int n_frames = 0, polygons = 0, false_pos = 0, matched = 0;
  perception::PerceptionResult r;
  nlohmann::json frames = nlohmann::json::array();
  const size_t N = ds.frames.size();
  for (size_t i = 0; i < N; i += static_cast<size_t>(std::max(1, o.every))) {
    const Timestamp t = ds.frames[i].t;
    const std::optional<Pose> T = have_gt ? poseAtTime(ds.camera_groundtruth, t) : std::optional<Pose>(levelCamera());
    if (!T) continue;
    DepthImage depth = ds.depth(i);
    depth.stamp = t;
    ex.extract(depth, *T, r);
    ++n_frames;
    times.push_back(r.timings.total);
    stage_times.push_back(r.timings);
    outlines.add(r);
    polygons += static_cast<int>(r.polygons.size());
    std::string acc;
    if (have_gt && !ds.surfaces.empty()) {
      const Accuracy a = evaluate(ds.surfaces, r.polygons);
      false_pos += a.false_pos;
      matched += a.matched;
      herr.insert(herr.end(), a.height_err.begin(), a.height_err.end());
      nerr.insert(nerr.end(), a.normal_err_deg.begin(), a.normal_err_deg.end());
      char buf[96];
      std::snprintf(buf, sizeof buf, " matched %d false %d", a.matched, a.false_pos);
      acc = buf;
    }
    const int bar = static_cast<int>(30.0 * (i + 1) / N);
    std::fprintf(stderr, "\r[%-30s] %zu/%zu", std::string(bar, '#').c_str(), i + 1, N);
    std::printf("\nframe %zu t=%.3f: %.2f ms (%s), %zu polygons%s%s%s", i, t, r.timings.total,
                timingsText(r.timings).c_str(), r.polygons.size(), acc.c_str(), r.reason.empty() ? "" : ", ",
                r.reason.c_str());
    frames.push_back({{"frame", i},
                      {"t", t},
                      {"ms", r.timings.total},
                      {"timings_ms", timingsJson(r.timings)},
                      {"polygons", r.polygons.size()},
                      {"reason", r.reason}});
  }
  std::fprintf(stderr, "\n");
  std::printf("\n");
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  const double tmax = times.empty() ? 0.0 : *std::max_element(times.begin(), times.end());
  std::printf("%d frames: median %.2f ms, max %.2f ms, %d polygons\n", n_frames, median(times), tmax, polygons);
  // The median of each stage over the frames (the stage medians need not add up to the frame's).
  perception::StageTimings med;
  const auto stageMedian = [&](double perception::StageTimings::*field) {
    std::vector<double> v;
    for (const auto& st : stage_times) v.push_back(st.*field);
    return median(v);
  };
  for (double perception::StageTimings::*f :
       {&perception::StageTimings::validity, &perception::StageTimings::diffusion, &perception::StageTimings::normals,
        &perception::StageTimings::contours, &perception::StageTimings::planes, &perception::StageTimings::world,
        &perception::StageTimings::total})
    med.*f = stageMedian(f);
  std::printf("stage medians, ms: %s\n", timingsText(med).c_str());
  std::printf("outlines crossing themselves: %d of %d region outlines in the image, %d of %d polygons in the world "
              "(%d refinement moves undone that would have folded one)\n",
              outlines.image_crossing, outlines.image, outlines.world_crossing, outlines.world, outlines.moves_undone);
  if (!herr.empty() || false_pos > 0) {
    const double hmax = herr.empty() ? 0.0 : *std::max_element(herr.begin(), herr.end());
    const double nmax = nerr.empty() ? 0.0 : *std::max_element(nerr.begin(), nerr.end());
    std::printf("accuracy: %d matched, %d not on a walkable surface (precision %.1f%%), height error median %.2f mm max %.2f mm, "
                "normal error max %.2f deg\n",
                matched, false_pos, polygons ? 100.0 * matched / polygons : 100.0, 1e3 * median(herr), 1e3 * hmax, nmax);
    std::printf("(recall and boundary Hausdorff need per-tread visibility: see tests/perception for those figures)\n");
  }
  if (!o.out.empty()) {
    writeFileAtomic(o.out + "/segment.json",
        nlohmann::json{{"frames", frames},
                          {"median_ms", median(times)},
                          {"stage_median_ms", timingsJson(med)},
                          {"outlines",
                           {{"image", outlines.image},
                            {"image_crossing", outlines.image_crossing},
                            {"world", outlines.world},
                            {"world_crossing", outlines.world_crossing},
                            {"moves_undone", outlines.moves_undone}}}}
                           .dump(2) +
                       "\n");
  }
}

}  // namespace

void addSegmentCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("segment", "Perception: depth frame(s) -> world-frame stair polygons");
  auto* o = new SegmentOptions();  // lives as long as the app (the process)
  o->config.addTo(*cmd);
  auto* depth = cmd->add_option("--depth", o->depth, "16-bit depth PNG (units: camera.yaml depth_scale per metre)");
  cmd->add_option("--camera", o->camera, "camera.yaml (intrinsics, depth_scale; a dataset's format)");
  cmd->add_option("--pose", o->pose, "camera optical frame pose in the world \"tx ty tz qx qy qz qw\" (default: level camera at the origin)");
  cmd->add_option("--out", o->out, "output folder: polygons.json and overlay.png (--dataset: segment.json)");
  auto* dataset = cmd->add_option("--dataset", o->dataset, "run every frame of a dataset folder");
  cmd->add_option("--every", o->every, "--dataset: use every N-th frame, in [1, 1000000]")->check(integerIn(1, 1000000));
  depth->excludes(dataset);
  cmd->callback([o] {
    if (!o->dataset.empty()) return segmentDataset(*o);
    if (o->depth.empty()) throw InputError("segment: give --depth FILE.png --camera camera.yaml --out DIR, or --dataset DIR");
    segmentOne(*o);
  });
}

}  // namespace polygmap::apps
