#include "polygmap/perception/plane_extractor.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "polygmap/core/error.hpp"
#include "polygmap/core/mask.hpp"
#include "polygmap/core/simple_polygon.hpp"

#include "simd.hpp"

namespace polygmap::perception {

namespace {
// The normal image's level test along a row: out[u] = 255 where a + b . colour(u) >= 0 (see
// planeStage). Vectorised.
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void levelRow(const uint8_t* __restrict c, int n, float a, float b0, float b1,
                                                       float b2, uint8_t* __restrict out) {
  for (int u = 0; u < n; ++u) {
    const float t = a + b0 * static_cast<float>(c[3 * u]) + b1 * static_cast<float>(c[3 * u + 1]) +
                    b2 * static_cast<float>(c[3 * u + 2]);
    out[u] = t >= 0.0f ? 255 : 0;
  }
}

// lab[u] = 0 where m[u] != 0, for one row (cv::Mat::setTo(0, mask), which allocates on every call).
void clearRow(uint8_t* __restrict lab, const uint8_t* __restrict m, int n) {
  for (int u = 0; u < n; ++u) lab[u] = m[u] ? 0 : lab[u];
}

// Stage timer: wall time (steady clock), or this thread's CPU time, which a loaded machine does
// not inflate (what the benchmark reports).
bool g_thread_cpu_clock = false;
struct Clock {
  using time_point = double;  // ms
  static double now() {
    if (g_thread_cpu_clock) {
      timespec ts;
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
    }
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
};
double msSince(double t0) { return Clock::now() - t0; }

int factorFor(double scale) { return std::max(1, static_cast<int>(std::lround(1.0 / scale))); }

// Intrinsics of the block-mean image: pixel u' is centred on input pixel f u' + (f - 1) / 2.
CameraIntrinsics blockIntrinsics(const CameraIntrinsics& K, int f) {
  CameraIntrinsics k = K;
  k.width = K.width / f;
  k.height = K.height / f;
  k.fx = K.fx / f;
  k.fy = K.fy / f;
  k.cx = (K.cx + 0.5) / f - 0.5;
  k.cy = (K.cy + 0.5) / f - 0.5;
  return k;
}

PerceptionParams checked(const PerceptionParams& p, const CameraIntrinsics& K) {
  const std::string why = K.validate();
  if (!why.empty()) throw InputError("perception: camera intrinsics: " + why);
  if (!(p.processing_scale > 0.0 && p.processing_scale <= 1.0)) {
    throw InputError("perception.processing_scale: must be in (0, 1]");
  }
  if (p.validity.min_range >= p.validity.max_range) throw InputError("perception.validity.min_range must be < max_range");
  if (p.contours.thresh1 > p.contours.thresh2) throw InputError("perception.contours.thresh1 must be <= thresh2");
  if (p.threads < 0 || p.threads > WorkerPool::kMaxThreads) {
    throw InputError("perception.threads: " + std::to_string(p.threads) + " outside [0, " +
                     std::to_string(WorkerPool::kMaxThreads) + "]");
  }
  return p;
}
}  // namespace

// The normals that may belong to a walkable region: within max_tilt_deg + this of world up, deg.
constexpr double kLevelMarginDeg = 30.0;
// Bands of rows the image passes of the plane stage are split in, at most.
constexpr int kMaxBands = 16;

// Polygon vertices the buffers are sized for up front (Douglas-Peucker leaves a region far fewer).
constexpr size_t kPolygonVertices = 128;

// One thread's scratch of the plane stage: its own fitter, edge growth and the split's masks
// (roi-sized views of buffers as large as the image), so regions are fitted side by side.
struct PlaneExtractor::Scratch {
  Scratch(const PerceptionParams& p, const CameraIntrinsics& K, const CameraIntrinsics& Kp)
      : fitter(p.ransac), growth(p, K) {
    const size_t n = static_cast<size_t>(Kp.width) * Kp.height;
    region_buf.resize(n), mask_buf.resize(n), part_buf.resize(n);
    // Sized up front: which thread fits which region varies frame to frame, so a thread may meet
    // its largest part or polygon late.
    const size_t points = 2 * static_cast<size_t>(std::max(p.ransac.max_points, 16));
    split_points.reserve(points), split_smoothed.reserve(points);
    ray_points.reserve(kPolygonVertices);
    corners.reserve(4 * static_cast<size_t>(Kp.width + Kp.height));
  }
  RansacPlaneFitter fitter;
  EdgeGrowth growth;
  RectMorphology morphology;  // the 3x3 opening of a part's on-plane pixels
  ContourTracer tracer;       // the split's external contours
  ContourSet contours;
  std::vector<cv::Point> corners;
  PolygonFiller filler;
  // The split of one region, all within roi (its box + 2 px): `region` = its pixels not yet in a
  // part, `mask` = the part's on-plane pixels, `part` = inside the part's contour.
  cv::Rect roi;
  std::vector<uint8_t> region_buf, mask_buf, part_buf;
  cv::Mat1b region, mask, part;
  ImageRegion split_region;
  std::vector<Eigen::Vector3f> split_points, split_smoothed;
  std::vector<Eigen::Vector3d> ray_points;  // a polygon's vertices by ray-plane intersection, world
  void views(const cv::Rect& r) {  // headers over the buffers: no allocation
    roi = r;
    region = cv::Mat1b(r.height, r.width, region_buf.data());
    mask = cv::Mat1b(r.height, r.width, mask_buf.data());
    part = cv::Mat1b(r.height, r.width, part_buf.data());
  }
};

// One polygon a region gives: the region itself, or one of its parts on a plane.
struct PlaneExtractor::Candidate {
  std::vector<cv::Point2f> polygon_px;  // input-resolution pixels (grown when kept)
  double area_px = 0.0;                 // input-resolution px^2
  PlaneFit fit;
  bool simple = true;
  int moves_undone = 0;
  const char* status = "";
  bool kept = false;
  Polygon3 polygon;  // when kept
};

// One region's full-resolution points (raw and smoothed) and the candidates it gave.
struct PlaneExtractor::RegionWork {
  std::vector<Eigen::Vector3f> points, smoothed;
  std::vector<Candidate> candidates;  // [0, count) are this frame's (the rest keep their memory)
  size_t count = 0;
  Candidate& next() {
    if (count == candidates.size()) {
      candidates.emplace_back();
      candidates.back().polygon_px.reserve(kPolygonVertices);
      candidates.back().polygon.vertices.reserve(kPolygonVertices);
    }
    return candidates[count++];
  }
};

PlaneExtractor::PlaneExtractor(const PerceptionParams& params, const CameraIntrinsics& K)
    : params_(checked(params, K)),
      K_(K),
      factor_(factorFor(params.processing_scale)),
      fill_(params.fill),
      diffusion_(params.diffusion),
      contours_(params.contours) {
  Kp_ = blockIntrinsics(K_, factor_);
  if (Kp_.width < 8 || Kp_.height < 8) throw InputError("perception.processing_scale: processing image below 8x8 px");
  // Same diffusion time in input pixels: the heat equation's spread sqrt(2 lambda t) is in
  // pixels, so t scales with the pixel area.
  const double s = 1.0 / factor_;
  iterations_ = static_cast<int>(std::lround(params_.diffusion.num_iter * s * s));
  if (params_.diffusion.num_iter > 0) iterations_ = std::max(iterations_, 1);
  ray_x_.resize(K_.width);
  ray_y_.resize(K_.height);
  for (int u = 0; u < K_.width; ++u) ray_x_[u] = static_cast<float>((u - K_.cx) / K_.fx);
  for (int v = 0; v < K_.height; ++v) ray_y_[v] = static_cast<float>((v - K_.cy) / K_.fy);
  cos_tilt_ = std::cos(params_.max_tilt_deg * M_PI / 180.0);
  pool_ = std::make_unique<WorkerPool>(params_.threads > 0 ? params_.threads : WorkerPool::hardwareThreads());
  for (int t = 0; t < pool_->threads(); ++t) scratch_.push_back(std::make_unique<Scratch>(params_, K_, Kp_));
}

PlaneExtractor::~PlaneExtractor() = default;
PlaneExtractor::PlaneExtractor(PlaneExtractor&&) noexcept = default;
PlaneExtractor& PlaneExtractor::operator=(PlaneExtractor&&) noexcept = default;

int PlaneExtractor::threads() const { return pool_->threads(); }

void PlaneExtractor::gatherPoints(const cv::Mat1b& mask, cv::Point origin, uint8_t value, const cv::Rect& roi,
                                  int region_px, const cv::Mat1f& depth, std::vector<Eigen::Vector3f>& out,
                                  std::vector<Eigen::Vector3f>& smoothed, const cv::Rect* within) const {
  out.clear();
  smoothed.clear();
  // An even grid at full resolution: stride point_stride, grown until about max_points remain
  // (deterministic: the grid is anchored at the region's bounding box).
  const double full_px = static_cast<double>(region_px) * factor_ * factor_;
  int s = std::max(1, params_.ransac.point_stride);
  while (full_px / (static_cast<double>(s) * s) > params_.ransac.max_points) ++s;
  const float zlo = static_cast<float>(params_.validity.min_range), zhi = static_cast<float>(params_.validity.max_range);
  int v0 = roi.y * factor_ + s / 2, v1 = std::min(K_.height, (roi.y + roi.height) * factor_);
  int u0 = roi.x * factor_ + s / 2, u1 = std::min(K_.width, (roi.x + roi.width) * factor_);
  if (within) {  // the first grid line at or after the window's start; the window's end
    const int wv0 = within->y * factor_, wu0 = within->x * factor_;
    if (wv0 > v0) v0 += (wv0 - v0 + s - 1) / s * s;
    if (wu0 > u0) u0 += (wu0 - u0 + s - 1) / s * s;
    v1 = std::min(v1, (within->y + within->height) * factor_);
    u1 = std::min(u1, (within->x + within->width) * factor_);
  }
  // The smoothed point of a sample: the filtered depth of its processing pixel on that pixel's ray.
  const bool want_smoothed = params_.ransac.max_smoothed_outlier_ratio < 1.0;
  const float pifx = static_cast<float>(1.0 / Kp_.fx), pcx = static_cast<float>(Kp_.cx);
  for (int v = v0; v < v1; v += s) {
    const int vp = v / factor_;
    if (vp >= Kp_.height) break;
    const uint8_t* m = mask.ptr<uint8_t>(vp - origin.y) - origin.x;
    const float* z = depth.ptr<float>(v);
    const float* zf = filtered_.ptr<float>(vp);
    const uint8_t* fv = pvalid_.ptr<uint8_t>(vp);
    const float ry = ray_y_[v];
    const float pry = static_cast<float>((vp - Kp_.cy) / Kp_.fy);
    // up = u / factor_ stepped along, not divided per pixel (an integer division is ~25 cycles).
    int up = u0 / factor_, rem = u0 - up * factor_;
    const int sq = s / factor_, sr = s - sq * factor_;
    for (int u = u0; u < u1; u += s, up += sq, rem += sr) {
      if (rem >= factor_) ++up, rem -= factor_;
      if (up >= Kp_.width) break;
      const float zu = z[u];
      if (m[up] != value || !(zu >= zlo && zu <= zhi)) continue;  // in the region, a valid measurement
      out.emplace_back(ray_x_[u] * zu, ry * zu, zu);
      if (want_smoothed && fv[up]) {
        const float zs = zf[up];
        smoothed.emplace_back((static_cast<float>(up) - pcx) * pifx * zs, pry * zs, zs);
      }
    }
  }
}

void PlaneExtractor::checkSmoothed(PlaneFit& fit, const std::vector<Eigen::Vector3f>& smoothed) const {
  // Far away the raw noise widens the outlier band (outlier_sigmas sigma(z)) past a sag of a few
  // cm; the diffused depth has a fraction of that noise, so a surface off its plane by more than
  // residual_threshold over much of it shows there.
  if (!fit.ok || !(params_.ransac.max_smoothed_outlier_ratio < 1.0) || smoothed.empty()) return;
  const Eigen::Vector3f n = fit.normal.cast<float>();
  const float d = static_cast<float>(fit.d), thr = static_cast<float>(params_.ransac.residual_threshold);
  int out = 0;
  for (const Eigen::Vector3f& q : smoothed) out += !(std::abs(n.dot(q) - d) < thr);
  if (static_cast<double>(out) > params_.ransac.max_smoothed_outlier_ratio * static_cast<double>(smoothed.size())) {
    fit.ok = false;
    fit.reason = "not one plane: its smoothed depth leaves perception.ransac.residual_threshold";
  }
}

int PlaneExtractor::onPlane(const PlaneFit& fit, double band, const cv::Mat1b& source, Scratch& w) const {
  const cv::Rect roi = w.roi;
  const float thr = static_cast<float>(band);
  const Eigen::Vector3f n = fit.normal.cast<float>();
  const float d = static_cast<float>(fit.d);
  const float ifx = static_cast<float>(1.0 / Kp_.fx), ify = static_cast<float>(1.0 / Kp_.fy);
  const float cx = static_cast<float>(Kp_.cx), cy = static_cast<float>(Kp_.cy);
  int count = 0;
  for (int v = roi.y; v < roi.y + roi.height; ++v) {
    const uint8_t* lab = source.ptr<uint8_t>(v - roi.y) - roi.x;
    const uint8_t* m = pvalid_.ptr<uint8_t>(v);
    const float* z = filtered_.ptr<float>(v);
    uint8_t* o = w.mask.ptr<uint8_t>(v - roi.y) - roi.x;
    const float ry = (static_cast<float>(v) - cy) * ify;
    for (int u = roi.x; u < roi.x + roi.width; ++u) {
      const float r = n.x() * (static_cast<float>(u) - cx) * ifx * z[u] + n.y() * ry * z[u] + n.z() * z[u] - d;
      const int on = (lab[u] != 0) & (m[u] != 0) & (std::abs(r) < thr);  // (no branch: vectorises)
      o[u] = static_cast<uint8_t>(-on);
      count += on;
    }
  }
  return count;
}

const char* PlaneExtractor::splitRegion(int index, const PlaneFit& fit, double band, bool within_part, Scratch& w) {
  if (!fit.has_plane) return "no plane";
  // Pixels of the region not yet in a part (or, within_part, of the last part), processing
  // scale, within `band` of the plane in the filtered depth; everything happens inside the
  // region's bounding box (+ 2 px margin), w.roi.
  const cv::Rect roi = w.roi;
  const int count = onPlane(fit, band, within_part ? w.mask : w.region, w);
  const double min_area = contours_.minAreaFor(cv::Size(Kp_.width, Kp_.height));
  if (count < min_area) return "no part of the region on its plane is large enough";
  // Cut thin bridges, then the largest connected part. (Outside the ROI counts as 0.)
  w.morphology.open(w.mask, w.mask, 3, RectMorphology::Border::Zero);
  ImageRegion& out = w.split_region;
  int best_area = 0;
  for (int cut = 0;; ++cut) {
    // The largest connected part: the external contour enclosing the largest area (cheaper than
    // labelling every component), and the on-plane pixels inside it.
    w.tracer.trace(w.mask, ContourRetrieval::External, roi.tl(), w.contours);
    if (w.contours.empty()) return "no part of the region on its plane is large enough";
    size_t k = 0;
    double k_area = -1.0;
    for (size_t j = 0; j < w.contours.size(); ++j) {
      const double a = chainArea(w.contours[j]);
      if (a > k_area) k_area = a, k = j;
    }
    zeroMask(roi.height, roi.width, w.part);
    chainCorners(w.contours[k], w.corners);
    w.filler.fill(w.part, w.corners, 255, -roi.tl());  // = cv::fillPoly(LINE_8, offset -roi.tl())
    out.contour.assign(w.contours[k].begin(), w.contours[k].end());
    out.area_px = chainArea(out.contour);
    // The pixels inside the contour that are not the part's (what it encloses), how many of them
    // are the region's own (off this plane), and their box.
    const uint8_t L = static_cast<uint8_t>(index + 1);
    int enclosed = 0, own = 0, x0 = roi.width, x1 = -1, y0 = roi.height, y1 = -1;
    for (int v = 0; v < roi.height; ++v) {
      uint8_t* m = w.mask.ptr<uint8_t>(v);
      const uint8_t* in = w.part.ptr<uint8_t>(v);
      const uint8_t* lab = labels_.ptr<uint8_t>(roi.y + v) + roi.x;
      for (int u = 0; u < roi.width; ++u) {
        const bool hole = in[u] && !m[u];
        m[u] = in[u] ? m[u] : 0;
        if (hole) {
          ++enclosed, own += lab[u] == L;
          x0 = std::min(x0, u), x1 = std::max(x1, u), y0 = std::min(y0, v), y1 = std::max(y1, v);
        }
      }
    }
    best_area = cv::countNonZero(w.mask);
    if (best_area < min_area) return "no part of the region on its plane is large enough";
    if (best_area >= params_.contours.min_region_fill * out.area_px) break;
    // The part encloses other surfaces (a Polygon3 has no holes). When what it encloses is mostly
    // the region itself off this plane (the ring a plane cuts from a bowl, a dome, a warped
    // plate), cut through the middle of it, across its longer side, and take the largest piece
    // (the rest stays in the region for its next plane): at most twice. Other regions inside it
    // (the floor around a staircase, seen through its open risers) stay a reason to drop it: its
    // pieces would wrap around them.
    if (cut == 2 || enclosed == 0 || 2 * own < enclosed) return "its part on the plane encloses other surfaces";
    const bool vertical = x1 - x0 <= y1 - y0 ? cut == 0 : cut == 1;
    if (vertical) {
      const int xc = (x0 + x1) / 2;
      for (int v = 0; v < roi.height; ++v)
        for (int u = std::max(0, xc - 1); u <= std::min(roi.width - 1, xc + 1); ++u) w.mask(v, u) = 0;
    } else {
      const int yc = (y0 + y1) / 2;
      for (int v = std::max(0, yc - 1); v <= std::min(roi.height - 1, yc + 1); ++v)
        for (int u = 0; u < roi.width; ++u) w.mask(v, u) = 0;
    }
  }
  const SimplifyStatus st = simplifyContour(out.contour, out.area_px, params_.contours, out.polygon, out.refined, &out.moves_undone);
  if (st == SimplifyStatus::Degenerate) return "degenerate polygon";
  out.simple = st == SimplifyStatus::Ok;
  // Full-resolution measurements inside the part.
  const cv::Rect part_box = cv::boundingRect(out.contour);
  gatherPoints(w.mask, roi.tl(), 255, roi, best_area, *last_depth_, w.split_points, w.split_smoothed, &part_box);
  return nullptr;
}

void PlaneExtractor::fitRegion(int i, Scratch& w) {
  const ImageRegion& reg = regions_[static_cast<size_t>(i)];
  RegionWork& rw = work_[static_cast<size_t>(i)];
  rw.count = 0;
  const double half = 0.5 * (factor_ - 1);
  // A candidate with the region's (or part's) polygon in input-resolution pixels.
  const auto add = [&](const ImageRegion& r, const PlaneFit& fit) {
    Candidate& c = rw.next();
    c.polygon_px.clear();
    for (const auto& p : r.refined) {
      c.polygon_px.emplace_back(static_cast<float>(factor_ * p.x + half), static_cast<float>(factor_ * p.y + half));
    }
    c.area_px = r.area_px * factor_ * factor_;
    c.fit = fit;
    c.simple = r.simple;
    c.moves_undone = r.moves_undone;
    c.status = "";
    c.kept = false;
  };
  // Fewer pixels whose normal is near level (within max_tilt + 30 deg of up, in blobs) than the
  // pixel floor: a wall, a riser, a cabinet's side. No part of it would be walkable, so it is
  // neither fitted nor split.
  if (region_level_[static_cast<size_t>(i)] < contours_.minAreaFor(cv::Size(Kp_.width, Kp_.height))) {
    PlaneFit steep;
    steep.reason = "tilted beyond perception.max_tilt_deg (its normals; not fitted)";
    add(reg, steep);
    return;
  }
  const uint8_t L = static_cast<uint8_t>(i + 1);
  gatherPoints(labels_, cv::Point(0, 0), L, cv::boundingRect(reg.contour), region_px_[static_cast<size_t>(i)], *last_depth_,
               rw.points, rw.smoothed);
  const uint32_t seed = static_cast<uint32_t>(params_.ransac.seed + 7919 * i);
  PlaneFit fit = w.fitter.fit(rw.points, seed);
  checkSmoothed(fit, rw.smoothed);
  // A region enclosing other surfaces (its outer contour would claim their area: a Polygon3
  // has no holes), or one whose edges did not close around a single plane (too many outliers,
  // or its smoothed depth off the plane): output the largest connected parts of it lying on its
  // dominant planes, one plane at a time (at most max_planes_per_region).
  const bool encloses = region_px_[static_cast<size_t>(i)] < params_.contours.min_region_fill * reg.area_px;
  if (!encloses && (fit.ok || !fit.has_plane)) {
    add(reg, fit);
    return;
  }
  // The region's own pixels within its box (+ 2 px margin), from the labels.
  const cv::Rect roi =
      (cv::boundingRect(reg.contour) + cv::Size(4, 4) - cv::Point(2, 2)) & cv::Rect(0, 0, Kp_.width, Kp_.height);
  w.views(roi);
  for (int v = 0; v < roi.height; ++v) {
    const uint8_t* lab = labels_.ptr<uint8_t>(roi.y + v) + roi.x;
    uint8_t* o = w.region.ptr<uint8_t>(v);
    for (int u = 0; u < roi.width; ++u) o[u] = lab[u] == L ? 255 : 0;
  }
  std::vector<Eigen::Vector3f>& remaining = rw.points;
  std::vector<Eigen::Vector3f>& remaining_smoothed = rw.smoothed;
  const double band = params_.ransac.residual_threshold;
  const double min_area = contours_.minAreaFor(cv::Size(Kp_.width, Kp_.height));
  const auto steep = [&](const PlaneFit& f) { return f.has_plane && (world_R_ * f.normal).z() < cos_tilt_; };
  for (int part = 0; part < params_.contours.max_planes_per_region && fit.has_plane; ++part) {
    if (steep(fit)) {
      // A plane too steep to walk on gives no polygon (the region is reported once, as tilted):
      // the walkable plane, if any, is looked for among the points of what is left whose normals
      // are near level (a wall and a floor in one region: the floor). None, or a steep one
      // again: nothing of the region is walkable.
      if (part == 0) add(reg, fit);
      w.split_points.clear();
      for (const Eigen::Vector3f& q : remaining) {
        const cv::Point p = processingPixel(q);
        if (level_(p.y, p.x)) w.split_points.push_back(q);
      }
      fit = w.fitter.fit(w.split_points, seed + 201 + part);
      if (!fit.has_plane || steep(fit)) break;
    }
    {
      const char* why = splitRegion(i, fit, band, false, w);
      if (why) {
        if (part == 0) {
          PlaneFit failed = fit;
          failed.ok = false;
          failed.reason = why;
          add(reg, failed);
        }
        break;
      }
      PlaneFit part_fit = w.fitter.fit(w.split_points, seed + 1 + part);
      checkSmoothed(part_fit, w.split_smoothed);
      // A curved surface (a sagging landing, a warped plate) has no part within the band of a
      // plane that is itself one plane: its band about the region's plane is curved, and the
      // part's own plane leaves points of it outside. Re-segmented within that part about the
      // part's own plane with the band halved (at most twice), its flatter piece is one plane;
      // the rest of the part stays in the region for the next plane.
      for (int tighter = 1; tighter <= 2 && !part_fit.ok && part_fit.has_plane && !steep(part_fit); ++tighter) {
        if (splitRegion(i, part_fit, band / (1 << tighter), true, w)) break;
        part_fit = w.fitter.fit(w.split_points, seed + 1 + part + 1000 * tighter);
        checkSmoothed(part_fit, w.split_smoothed);
      }
      add(w.split_region, part_fit);
    }
    // A curved surface (a sagging landing, a warped plate) has no part within the band of a
    // plane that is itself one plane: its band about the region's plane is curved, and the part's
    // own plane leaves points of it outside. Re-segmented within that part about the part's own
    // plane with the band halved (at most twice), its flatter piece is one plane; the rest of the
    // part stays in the region for the next plane.
    // Remove the part from the region and look for the next plane in what is left, unless no
    // blob of near-level normals as large as the pixel floor is left in it (no part of the rest
    // would be walkable).
    int level_left = 0;
    for (int v = 0; v < roi.height; ++v) {
      uint8_t* r = w.region.ptr<uint8_t>(v);
      const uint8_t* m = w.mask.ptr<uint8_t>(v);
      const uint8_t* lv = level_.ptr<uint8_t>(roi.y + v) + roi.x;
      for (int u = 0; u < roi.width; ++u) {
        r[u] = m[u] ? 0 : r[u];
        level_left += (r[u] != 0) & (lv[u] != 0);
      }
    }
    if (level_left < min_area) break;
    // A point is dropped when its nearest processing pixel is in the part.
    const auto inPart = [&](const cv::Point& p) { return roi.contains(p) && w.mask(p.y - roi.y, p.x - roi.x) != 0; };
    size_t kept = 0;
    for (size_t j = 0; j < remaining.size(); ++j) {
      if (!inPart(processingPixel(remaining[j]))) remaining[kept++] = remaining[j];
    }
    remaining.resize(kept);
    kept = 0;
    for (size_t j = 0; j < remaining_smoothed.size(); ++j) {
      if (!inPart(smoothedPixel(remaining_smoothed[j]))) remaining_smoothed[kept++] = remaining_smoothed[j];
    }
    remaining_smoothed.resize(kept);
    fit = w.fitter.fit(remaining, seed + 101 + part);
  }
}

cv::Point PlaneExtractor::processingPixel(const Eigen::Vector3f& q) const {
  // The nearest processing pixel of a full-resolution point (the argument is > -1 inside the
  // image: +0.5 and truncation round it).
  const double half = 0.5 * (factor_ - 1), iz = 1.0 / q.z();
  const int up = std::clamp(static_cast<int>((K_.fx * q.x() * iz + K_.cx - half) / factor_ + 0.5), 0, Kp_.width - 1);
  const int vp = std::clamp(static_cast<int>((K_.fy * q.y() * iz + K_.cy - half) / factor_ + 0.5), 0, Kp_.height - 1);
  return {up, vp};
}

cv::Point PlaneExtractor::smoothedPixel(const Eigen::Vector3f& q) const {
  const double iz = 1.0 / q.z();
  const int up = std::clamp(static_cast<int>(Kp_.fx * q.x() * iz + Kp_.cx + 0.5), 0, Kp_.width - 1);
  const int vp = std::clamp(static_cast<int>(Kp_.fy * q.y() * iz + Kp_.cy + 0.5), 0, Kp_.height - 1);
  return {up, vp};
}

Eigen::Vector3d PlaneExtractor::vertexOnPlane(const cv::Point2f& p, const Eigen::Vector3d& ray, double t,
                                              const PlaneFit& fit) const {
  // The contour runs along the edge pixels, which at a concave crease (a tread's back edge, where
  // the next riser rises) lie on the riser: a riser point h above the tread, seen from above and
  // in front, has its ray meet the tread's plane h cot(elevation) beyond the edge (1-3 cm on far
  // treads). Its measured point projected orthogonally onto the plane is the edge itself. Only
  // points in front of the plane (nearer along the ray) within vertex_snap are moved: behind the
  // plane (over a nose, down to lower ground) the measured point can be anywhere.
  const Eigen::Vector3d on_ray = t * ray;
  if (!(params_.vertex_snap > 0.0)) return on_ray;
  // The measured depth: the median of the valid full-resolution pixels around the vertex (the
  // raw depth: the filtered one is blurred across the edge at the processing scale).
  const int u = static_cast<int>(std::lround(p.x)), v = static_cast<int>(std::lround(p.y));
  float zs[9];
  int nz = 0;
  const float zlo = static_cast<float>(params_.validity.min_range), zhi = static_cast<float>(params_.validity.max_range);
  for (int y = std::max(0, v - 1); y <= std::min(K_.height - 1, v + 1); ++y)
    for (int x = std::max(0, u - 1); x <= std::min(K_.width - 1, u + 1); ++x) {
      const float z = (*last_depth_)(y, x);
      if (z >= zlo && z <= zhi) zs[nz++] = z;
    }
  if (nz < 5) return on_ray;
  std::nth_element(zs, zs + nz / 2, zs + nz);
  const double z = zs[nz / 2];
  const Eigen::Vector3d m = (z / ray.z()) * ray;  // the measured point on this ray (ray.z() = 1 for a pinhole ray)
  const double r = fit.normal.dot(m) - fit.d;     // signed distance, + towards the camera
  if (!(z < on_ray.z()) || !(std::abs(r) <= params_.vertex_snap)) return on_ray;
  return m - r * fit.normal;
}

void PlaneExtractor::worldPolygon(Candidate& c, const Pose& T, Scratch& w, Timestamp stamp) const {
  if (!c.fit.ok) {
    c.status = c.fit.reason;
    return;
  }
  if (!c.simple) {
    c.status = "outline crosses itself (a pinched region)";
    return;
  }
  // World frame and the walkability (tilt) test; only walkable regions have their edges grown to
  // the surface's edge (a riser's grown outline is never used: time saved).
  const PlaneFit& fit = c.fit;
  const Eigen::Matrix3d R = T.R();
  const Eigen::Vector3d nw = R * fit.normal;  // still towards the camera
  if (nw.z() < cos_tilt_) {
    c.status = "tilted beyond perception.max_tilt_deg (or facing down)";
    return;
  }
  c.moves_undone += w.growth.grow(c.polygon_px, fit.normal, fit.d, *last_depth_);
  Polygon3& P = c.polygon;
  P.vertices.clear();
  w.ray_points.resize(c.polygon_px.size());
  for (size_t k = 0; k < c.polygon_px.size(); ++k) {
    const cv::Point2f& px = c.polygon_px[k];
    const Eigen::Vector3d ray = K_.ray(px.x, px.y);
    const double nr = fit.normal.dot(ray);
    const double t = std::abs(nr) > 1e-9 ? fit.d / nr : -1.0;
    if (!(t > 0.0) || !std::isfinite(t)) {
      c.status = "a vertex ray misses the plane (plane seen edge-on)";
      return;
    }
    w.ray_points[k] = R * (t * ray) + T.translation;
    P.vertices.push_back(R * vertexOnPlane(px, ray, t, fit) + T.translation);
  }
  // The ray-plane points keep the image outline simple (a projective map of the image half-plane
  // in front of the plane onto the plane, then an affine one onto XY: the plane is within
  // max_tilt of level); a snapped vertex moves on its own and can fold it: undone for that vertex.
  const auto xy = [](const Eigen::Vector3d& q) { return Eigen::Vector2d(q.head<2>()); };
  const int snaps_undone = undoFoldingMoves(w.ray_points, P.vertices, xy);
  if (snaps_undone < 0 || !isSimplePolygon(P.vertices.size(), [&](size_t k) { return xy(P.vertices[k]); })) {
    c.status = "outline crosses itself on the plane";
    return;
  }
  c.moves_undone += snaps_undone;
  if (signedAreaXY(P.vertices) < 0.0) std::reverse(P.vertices.begin(), P.vertices.end());
  Eigen::Vector3d newell = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < P.vertices.size(); ++k) newell += P.vertices[k].cross(P.vertices[(k + 1) % P.vertices.size()]);
  P.normal = nw.normalized();
  P.offset = P.normal.dot(P.vertices[0]);
  P.area = 0.5 * std::abs(newell.dot(P.normal));
  // What is walkable is an area in metres, not in pixels: the same surface at any distance.
  if (P.area < params_.contours.min_area_m2) {
    c.status = "smaller than perception.contours.min_area_m2";
    return;
  }
  P.inlier_ratio = fit.inlier_ratio;
  P.rms_residual = fit.rms;
  P.stamp = stamp;
  P.id = -1;
  c.kept = true;
  c.status = "kept";
}

const cv::Mat3f& PlaneExtractor::normals() const {
  if (normals_stale_ && !filtered_.empty()) {
    cv::Mat1b nv;
    NormalMap::compute(filtered_, pvalid_, Kp_, normals_, nv);
  }
  normals_stale_ = false;
  return normals_;
}

void PlaneExtractor::useThreadCpuClock(bool on) { g_thread_cpu_clock = on; }

PerceptionResult PlaneExtractor::extract(const DepthImage& frame, const Pose& T_world_cam) {
  PerceptionResult out;
  extract(frame, T_world_cam, out);
  return out;
}

void PlaneExtractor::planeStage(const DepthImage& frame, const Pose& T, PerceptionResult& out, size_t& n_poly,
                                size_t& n_reg) {
  // 5. A plane per region: label image (edges removed), full-resolution valid depth inside,
  // RANSAC + refit, the splits.
  auto t0 = Clock::now();
  zeroMask(Kp_.height, Kp_.width, labels_);
  for (size_t i = 0; i < regions_.size(); ++i) {
    chainCorners(regions_[i].contour, corners_);
    filler_.fill(labels_, corners_, static_cast<uint8_t>(i + 1));  // = cv::fillPoly(LINE_8)
  }
  // Pixels left to each region once the regions inside it are painted over (edges removed).
  // Counted by runs of one label: rows are long runs, and a histogram increment per pixel waits on
  // the previous one's store.
  // Also per region, the pixels whose normal (the 8-bit normal image) lies within max_tilt + 30
  // deg of world up, in blobs (a 3x3 opening drops the lone ones a noisy wall has): a region with
  // fewer than the pixel floor (a wall, a riser) cannot give a walkable polygon, and is not fitted
  // or split at all (see fitRegion). Row by row, in bands on the pool's threads, each band its own
  // counts (integer sums: the same in any order).
  const int lrows = labels_.rows, lcols = labels_.cols;
  const Eigen::Vector3d up = T.R().transpose() * Eigen::Vector3d::UnitZ();  // world up, camera frame
  // n_k ~ (c_k + 0.5) / 127.5 - 1 from the colour c_k: n . up >= cos(tilt) as a + sum_k b_k c_k >= 0.
  const double cos_level = std::cos(std::min(90.0, params_.max_tilt_deg + kLevelMarginDeg) * M_PI / 180.0);
  const float b0 = static_cast<float>(up.x() / 127.5), b1 = static_cast<float>(up.y() / 127.5),
              b2 = static_cast<float>(up.z() / 127.5);
  const float a = static_cast<float>((0.5 / 127.5 - 1.0) * (up.x() + up.y() + up.z()) - cos_level);
  level_.create(lrows, lcols);
  const int bands = std::clamp(2 * pool_->threads(), 1, std::min(kMaxBands, lrows));
  const auto bandRows = [&](int b, int& v0, int& v1) { v0 = lrows * b / bands, v1 = lrows * (b + 1) / bands; };
  pool_->run(bands, [&](int b, int) {
    int v0, v1;
    bandRows(b, v0, v1);
    for (int v = v0; v < v1; ++v) {
      clearRow(labels_.ptr<uint8_t>(v), contours_.edges().ptr<uint8_t>(v), lcols);
      levelRow(colour_.ptr<uint8_t>(v), lcols, a, b0, b1, b2, level_.ptr<uint8_t>(v));
    }
  });
  level_morphology_.open(level_, level_, 3, RectMorphology::Border::Zero);
  const size_t nl = regions_.size() + 1;  // [0]: unlabelled pixels (counted, not used)
  band_counts_.assign(2 * nl * static_cast<size_t>(bands), 0);
  if (band_prefix_.size() < static_cast<size_t>(bands)) band_prefix_.resize(static_cast<size_t>(bands));
  pool_->run(bands, [&](int b, int) {
    int* px = band_counts_.data() + 2 * nl * static_cast<size_t>(b);
    int* level = px + nl;
    std::vector<int>& prefix = band_prefix_[static_cast<size_t>(b)];
    prefix.resize(static_cast<size_t>(lcols) + 1);
    int* pre = prefix.data();
    int v0, v1;
    bandRows(b, v0, v1);
    for (int v = v0; v < v1; ++v) {
      const uint8_t* lab = labels_.ptr<uint8_t>(v);
      const uint8_t* lv = level_.ptr<uint8_t>(v);
      pre[0] = 0;
      for (int u = 0; u < lcols; ++u) pre[u + 1] = pre[u] + (lv[u] != 0);
      int start = 0;
      for (int u = 1; u < lcols; ++u) {
        if (lab[u] != lab[start]) {
          px[lab[start]] += u - start;
          level[lab[start]] += pre[u] - pre[start];
          start = u;
        }
      }
      if (lcols > 0) px[lab[start]] += lcols - start, level[lab[start]] += pre[lcols] - pre[start];
    }
  });
  region_px_.assign(nl, 0);
  region_level_.assign(nl, 0);
  for (int b = 0; b < bands; ++b) {
    const int* px = band_counts_.data() + 2 * nl * static_cast<size_t>(b);
    for (size_t k = 0; k < nl; ++k) region_px_[k] += px[k], region_level_[k] += px[nl + k];
  }
  region_px_.erase(region_px_.begin());  // region i's count at i (shrinks in place)
  region_level_.erase(region_level_.begin());
  if (work_.size() < regions_.size()) work_.resize(regions_.size());
  world_R_ = T.R();
  // Regions side by side (largest first: they come sorted by area), each with its thread's scratch.
  pool_->run(static_cast<int>(regions_.size()), [&](int i, int thread) { fitRegion(i, *scratch_[static_cast<size_t>(thread)]); });
  out.timings.planes = msSince(t0);

  // 6. World polygons of the candidates, then the output in region order.
  t0 = Clock::now();
  pool_->run(static_cast<int>(regions_.size()), [&](int i, int thread) {
    RegionWork& rw = work_[static_cast<size_t>(i)];
    for (size_t k = 0; k < rw.count; ++k) worldPolygon(rw.candidates[k], T, *scratch_[static_cast<size_t>(thread)], frame.stamp);
  });
  for (size_t i = 0; i < regions_.size(); ++i) {
    const RegionWork& rw = work_[i];
    for (size_t k = 0; k < rw.count; ++k) {
      const Candidate& c = rw.candidates[k];
      if (n_reg == out.regions.size()) spare_reports_.append(out.regions);
      RegionReport& rep = out.regions[n_reg++];
      rep.polygon_px.assign(c.polygon_px.begin(), c.polygon_px.end());
      rep.area_px = c.area_px;
      rep.kept = c.kept;
      rep.status = c.status;
      rep.moves_undone = c.moves_undone;
      rep.polygon_index = -1;
      if (!c.kept) continue;
      if (n_poly == out.polygons.size()) spare_polygons_.append(out.polygons);
      Polygon3& P = out.polygons[n_poly];
      P.vertices.assign(c.polygon.vertices.begin(), c.polygon.vertices.end());
      P.normal = c.polygon.normal;
      P.offset = c.polygon.offset;
      P.area = c.polygon.area;
      P.inlier_ratio = c.polygon.inlier_ratio;
      P.rms_residual = c.polygon.rms_residual;
      P.stamp = c.polygon.stamp;
      P.id = c.polygon.id;
      rep.polygon_index = static_cast<int>(n_poly++);
    }
  }
  out.timings.world = msSince(t0);
}

void PlaneExtractor::extract(const DepthImage& frame, const Pose& T, PerceptionResult& out) {
  const auto t_start = Clock::now();
  pool_->wake();  // the workers up by the first parallel stage
  out.reason.clear();
  out.timings = StageTimings{};
  out.valid_pixels = 0;
  size_t n_poly = 0;
  size_t n_reg = 0;
  auto finish = [&] {
    // (Shrunk into pools, not resized: a warm frame allocates nothing when the caller passes
    // the same result again.)
    spare_polygons_.shrink(out.polygons, n_poly);
    spare_reports_.shrink(out.regions, n_reg);
    out.timings.total = msSince(t_start);
  };
  if (frame.empty()) {
    out.reason = "empty depth image";
    return finish();
  }
  if (frame.width() != K_.width || frame.height() != K_.height) {
    out.reason = "depth image is " + std::to_string(frame.width()) + "x" + std::to_string(frame.height()) +
                 " but the intrinsics are " + std::to_string(K_.width) + "x" + std::to_string(K_.height);
    return finish();
  }
  if (!T.isFinite()) {
    out.reason = "camera pose is not finite";
    return finish();
  }

  last_depth_ = &frame.depth;
  // 1. Validity (+ block mean to the processing scale, + dropout fill).
  auto t0 = Clock::now();
  const float kappa_m = static_cast<float>(params_.diffusion.kappaMetres());
  if (factor_ == 1) {
    out.valid_pixels = computeValidityMask(frame.depth, params_.validity, pvalid_);
    frame.depth.copyTo(filtered_);
  } else {
    out.valid_pixels = downsampleValid(frame.depth, params_.validity, factor_, kappa_m, filtered_, pvalid_, *pool_);
  }
  if (out.valid_pixels == 0) {
    out.reason = "no valid depth (all pixels 0, NaN or outside [" + std::to_string(params_.validity.min_range) + ", " +
                 std::to_string(params_.validity.max_range) + "] m)";
    out.timings.validity = msSince(t0);
    return finish();
  }
  // Isolated dropouts (dark, glossy treads) filled from their surroundings' plane.
  fill_.apply(filtered_, pvalid_);
  out.timings.validity = msSince(t0);

  // 2. Anisotropic diffusion (invalid pixels untouched and unused).
  t0 = Clock::now();
  diffusion_.apply(filtered_, pvalid_, iterations_, *pool_);
  out.timings.diffusion = msSince(t0);

  // 3. Normal map and its 8-bit image.
  t0 = Clock::now();
  NormalMap::computeColour(filtered_, pvalid_, Kp_, colour_, nvalid_, *pool_);
  normals_stale_ = true;  // the float normals are computed on demand (normals())
  out.timings.normals = msSince(t0);

  // 4. Edges, closing, contours, polygons.
  t0 = Clock::now();
  contours_.extract(colour_, nvalid_, regions_, pool_.get());
  if (regions_.size() > 255) regions_.resize(255);  // 8-bit labels; min_area makes this unreachable at defaults
  out.timings.contours = msSince(t0);

  // 5-6. Planes and world polygons.
  planeStage(frame, T, out, n_poly, n_reg);
  finish();
}

}  // namespace polygmap::perception
