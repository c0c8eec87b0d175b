#include "polygmap/perception/plane_extractor.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "polygmap/core/error.hpp"
#include "polygmap/core/mask.hpp"

namespace polygmap::perception {

namespace {
// labels = 0 where mask != 0: cv::Mat::setTo(0, mask), which allocates a buffer on every call.
void clearWhere(cv::Mat1b& labels, const cv::Mat1b& mask) {
  const int rows = labels.rows, cols = labels.cols;  // (locals: a byte store may alias the Mat's fields)
  for (int v = 0; v < rows; ++v) {
    uint8_t* lab = labels[v];
    const uint8_t* m = mask[v];
    for (int u = 0; u < cols; ++u) lab[u] = m[u] ? 0 : lab[u];
  }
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

// The lower median (reorders v).
float median(std::vector<float>& v) {
  std::nth_element(v.begin(), v.begin() + (v.size() - 1) / 2, v.end());
  return v[(v.size() - 1) / 2];
}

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
  return p;
}
}  // namespace

PlaneExtractor::PlaneExtractor(const PerceptionParams& params, const CameraIntrinsics& K)
    : params_(checked(params, K)),
      K_(K),
      factor_(factorFor(params.processing_scale)),
      fill_(params.fill),
      diffusion_(params.diffusion),
      contours_(params.contours),
      fitter_(params.ransac) {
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
}

void PlaneExtractor::gatherPoints(const cv::Mat1b& mask, uint8_t value, const cv::Rect& roi, int region_px,
                                  const cv::Mat1f& depth, std::vector<Eigen::Vector3f>& out,
                                  const cv::Rect* within) const {
  out.clear();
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
  for (int v = v0; v < v1; v += s) {
    const int vp = v / factor_;
    if (vp >= Kp_.height) break;
    const uint8_t* m = mask.ptr<uint8_t>(vp);
    const float* z = depth.ptr<float>(v);
    const float ry = ray_y_[v];
    // up = u / factor_ stepped along, not divided per pixel (an integer division is ~25 cycles).
    int up = u0 / factor_, rem = u0 - up * factor_;
    const int sq = s / factor_, sr = s - sq * factor_;
    for (int u = u0; u < u1; u += s, up += sq, rem += sr) {
      if (rem >= factor_) ++up, rem -= factor_;
      if (up >= Kp_.width) break;
      const float zu = z[u];
      if (m[up] != value || !(zu >= zlo && zu <= zhi)) continue;  // in the region, a valid measurement
      out.emplace_back(ray_x_[u] * zu, ry * zu, zu);
    }
  }
}

const char* PlaneExtractor::splitRegion(int index, const PlaneFit& fit, ImageRegion& out) {
  if (!fit.has_plane) return "no plane";
  // Pixels of the region (processing scale) within the residual threshold of the plane, from
  // the filtered depth; everything happens inside the region's bounding box (+ 2 px margin).
  zeroMask(Kp_.height, Kp_.width, split_mask_);
  const cv::Rect roi = (cv::boundingRect(regions_[index].contour) + cv::Size(4, 4) - cv::Point(2, 2)) &
                       cv::Rect(0, 0, Kp_.width, Kp_.height);
  const float thr = static_cast<float>(params_.ransac.residual_threshold);
  const Eigen::Vector3f n = fit.normal.cast<float>();
  const float d = static_cast<float>(fit.d);
  const float ifx = static_cast<float>(1.0 / Kp_.fx), ify = static_cast<float>(1.0 / Kp_.fy);
  const float cx = static_cast<float>(Kp_.cx), cy = static_cast<float>(Kp_.cy);
  const uint8_t L = static_cast<uint8_t>(index + 1);
  int count = 0;
  for (int v = roi.y; v < roi.y + roi.height; ++v) {
    const uint8_t* lab = labels_.ptr<uint8_t>(v);
    const uint8_t* m = pvalid_.ptr<uint8_t>(v);
    const float* z = filtered_.ptr<float>(v);
    uint8_t* o = split_mask_.ptr<uint8_t>(v);
    const float ry = (static_cast<float>(v) - cy) * ify;
    for (int u = roi.x; u < roi.x + roi.width; ++u) {
      const float r = n.x() * (static_cast<float>(u) - cx) * ifx * z[u] + n.y() * ry * z[u] + n.z() * z[u] - d;
      const bool on = lab[u] == L && m[u] && std::abs(r) < thr;
      o[u] = on ? 255 : 0;
      count += on;
    }
  }
  const double min_area = contours_.minAreaFor(cv::Size(Kp_.width, Kp_.height));
  if (count < min_area) return "no part of the region on its plane is large enough";
  // Cut thin bridges, then the largest connected part.
  cv::Mat1b sub = split_mask_(roi);
  // Outside the ROI counts as 0 (the mask is 0 there: the same as cv::morphologyEx, which read it).
  morphology_.open(sub, sub, 3, RectMorphology::Border::Zero);
  // The largest connected part: the external contour enclosing the largest area (cheaper than
  // labelling every component), and the on-plane pixels inside it.
  tracer_.trace(sub, ContourRetrieval::External, roi.tl(), split_contours_);
  if (split_contours_.empty()) return "no part of the region on its plane is large enough";
  size_t k = 0;
  double k_area = -1.0;
  for (size_t j = 0; j < split_contours_.size(); ++j) {
    const double a = chainArea(split_contours_[j]);
    if (a > k_area) k_area = a, k = j;
  }
  zeroMask(roi.height, roi.width, split_part_);
  chainCorners(split_contours_[k], corners_);
  filler_.fill(split_part_, corners_, 255, -roi.tl());  // = cv::fillPoly(LINE_8, offset -roi.tl())
  cv::bitwise_and(sub, split_part_, sub);
  const int best_area = cv::countNonZero(sub);
  if (best_area < min_area) return "no part of the region on its plane is large enough";
  out.contour.assign(split_contours_[k].begin(), split_contours_[k].end());
  out.area_px = chainArea(out.contour);
  if (best_area < params_.contours.min_region_fill * out.area_px) return "its part on the plane encloses other surfaces";
  if (!simplifyContour(out.contour, out.area_px, params_.contours, out.polygon, out.refined)) return "degenerate polygon";
  // Full-resolution measurements inside the part.
  const cv::Rect part_box = cv::boundingRect(out.contour);
  gatherPoints(split_mask_, 255, roi, best_area, *last_depth_, split_points_, &part_box);
  return nullptr;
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

void PlaneExtractor::growEdges(std::vector<cv::Point2f>& poly, const PlaneFit& fit) {
  // The contour lies inside the surface's edge: the pixels on each side of an edge get blurred
  // normals (the diffusion and the normal's difference stencil at the processing scale), Canny
  // marks them, and the region is what lies inside the marks. Measured over the MuJoCo stairs,
  // the tread nose mapped ~1 cm behind the true nose. Beyond the true edge the measured depth
  // leaves the plane: past a nose the ray runs on to the riser below (farther), at a back edge
  // it meets the next riser (nearer; the vertex snap drops those onto the plane, at the crease),
  // at an occluding edge the nearer surface in front.
  const int max_px = params_.edge_growth_px;
  const int max_gap = params_.edge_growth_max_gap;
  const size_t n = poly.size();
  if (max_px <= 0 || n < 3 || !last_depth_) return;
  double area2 = 0.0;
  for (size_t k = 0; k < n; ++k) area2 += poly[k].x * poly[(k + 1) % n].y - poly[(k + 1) % n].x * poly[k].y;
  if (!(std::abs(area2) > 0.0)) return;
  const float side = area2 > 0.0 ? 1.0f : -1.0f;  // + : interior to the left of each edge
  const float tol = static_cast<float>(params_.edge_growth_tolerance);
  const float zlo = static_cast<float>(params_.validity.min_range), zhi = static_cast<float>(params_.validity.max_range);
  const Eigen::Vector3f nf = fit.normal.cast<float>();
  const float d = static_cast<float>(fit.d);
  grown_.resize(n);
  bool any = false;
  for (size_t k = 0; k < n; ++k) {
    const cv::Point2f a = poly[k], e = poly[(k + 1) % n] - poly[k];
    const float len = std::sqrt(e.dot(e));
    const cv::Point2f o = len > 0.0f ? cv::Point2f(side * e.y / len, -side * e.x / len) : cv::Point2f(0.0f, 0.0f);
    grown_[k] = {0.0f, 0.0f, o};
    if (len < 4.0f) continue;
    // Samples along the middle 70% of the edge (its ends are the corners', shared with the
    // neighbouring edges); per sample the run of on-plane pixels straight out from it.
    const int count = std::clamp(static_cast<int>(len / 4.0f), 2, 24);
    // Sample i's position along the edge, f = 0 at its start vertex and 1 at its end.
    const auto fAt = [count](int i) { return 0.15f + 0.7f * (static_cast<float>(i) + 0.5f) / static_cast<float>(count); };
    grow_runs_.clear();
    for (int i = 0; i < count; ++i) {
      const cv::Point2f p = a + fAt(i) * e;
      int run = 0, gap = 0;
      for (int step = 1; step <= max_px; ++step) {
        const int u = static_cast<int>(std::lround(p.x + static_cast<float>(step) * o.x));
        const int v = static_cast<int>(std::lround(p.y + static_cast<float>(step) * o.y));
        if (u < 0 || v < 0 || u >= K_.width || v >= K_.height) break;
        const float z = (*last_depth_)(v, u);
        if (!(z >= zlo && z <= zhi)) {
          if (++gap > max_gap) break;
          continue;
        }
        gap = 0;
        const float r = z * (nf.x() * ray_x_[u] + nf.y() * ray_y_[v] + nf.z()) - d;
        if (!(std::abs(r) <= tol)) break;
        run = step;
      }
      grow_runs_.push_back(static_cast<float>(run));
    }
    // The run as a straight line along the edge, r(f) = r0 + slope f (f = 0 at the edge's start,
    // 1 at its end), fitted robustly (Theil-Sen: the median pairwise slope, then the median
    // intercept): the contour's side can lie at an angle to the surface's edge (a dark tread's
    // ragged side, the closing rounding a corner), so one shift leaves a corner several cm
    // inside. Runs all alike give slope 0 and the median run, a plain shift.
    const int m = static_cast<int>(grow_runs_.size());
    grow_fit_.clear();
    for (int i = 0; i < m; ++i)
      for (int i2 = i + 1; i2 < m; ++i2) grow_fit_.push_back((grow_runs_[i2] - grow_runs_[i]) / (fAt(i2) - fAt(i)));
    const float slope = median(grow_fit_);
    grow_fit_.clear();
    for (int i = 0; i < m; ++i) grow_fit_.push_back(grow_runs_[i] - slope * fAt(i));
    const float r0 = median(grow_fit_);
    const float cap = static_cast<float>(max_px);
    grown_[k].shift0 = std::clamp(r0, 0.0f, cap);
    grown_[k].shift1 = std::clamp(r0 + slope, 0.0f, cap);
    any = any || grown_[k].shift0 > 0.0f || grown_[k].shift1 > 0.0f;
  }
  if (!any) return;
  // Vertex k joins edge j = k - 1 and edge k: the intersection of the two moved lines (edge j
  // through poly_j + shift0_j o_j and poly_k + shift1_j o_j, edge k through poly_k + shift0_k o_k
  // and poly_k+1 + shift1_k o_k), or (nearly parallel edges) the mean of the moved endpoints.
  grow_old_.assign(poly.begin(), poly.end());
  const float cap = 2.0f * static_cast<float>(max_px);
  for (size_t k = 0; k < n; ++k) {
    const size_t j = (k + n - 1) % n;
    const GrownEdge &gj = grown_[j], &gk = grown_[k];
    if (gj.shift1 == 0.0f && gk.shift0 == 0.0f && gj.shift0 == 0.0f && gk.shift1 == 0.0f) continue;
    const cv::Point2f pj = grow_old_[k] + gj.shift1 * gj.normal;  // edge j's moved end
    const cv::Point2f pk = grow_old_[k] + gk.shift0 * gk.normal;  // edge k's moved start
    const cv::Point2f dj = pj - (grow_old_[j] + gj.shift0 * gj.normal);
    const cv::Point2f dk = (grow_old_[(k + 1) % n] + gk.shift1 * gk.normal) - pk;
    const float lj = std::sqrt(dj.dot(dj)), lk = std::sqrt(dk.dot(dk));
    const float det = dj.x * dk.y - dj.y * dk.x;
    cv::Point2f delta;
    if (!(lj > 0.0f && lk > 0.0f && std::abs(det) >= 0.2f * lj * lk)) {  // (also a zero-length edge)
      delta = 0.5f * (pj + pk) - grow_old_[k];
    } else {
      // pj + a dj = pk + b dk.
      const cv::Point2f w = pk - pj;
      const float a = (w.x * dk.y - w.y * dk.x) / det;
      delta = pj + a * dj - grow_old_[k];
    }
    const float dl = std::sqrt(delta.dot(delta));
    if (dl > cap) delta *= cap / dl;
    poly[k] = grow_old_[k] + delta;
  }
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

void PlaneExtractor::extract(const DepthImage& frame, const Pose& T, PerceptionResult& out) {
  const auto t_start = Clock::now();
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
    out.valid_pixels = downsampleValid(frame.depth, params_.validity, factor_, kappa_m, filtered_, pvalid_);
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
  diffusion_.apply(filtered_, pvalid_, iterations_);
  out.timings.diffusion = msSince(t0);

  // 3. Normal map and its 8-bit image.
  t0 = Clock::now();
  NormalMap::computeColour(filtered_, pvalid_, Kp_, colour_, nvalid_);
  normals_stale_ = true;  // the float normals are computed on demand (normals())
  out.timings.normals = msSince(t0);

  // 4. Edges, closing, contours, polygons.
  t0 = Clock::now();
  contours_.extract(colour_, nvalid_, regions_);
  if (regions_.size() > 255) regions_.resize(255);  // 8-bit labels; min_area makes this unreachable at defaults
  out.timings.contours = msSince(t0);

  // 5. A plane per region: label image (edges removed), full-resolution valid depth inside,
  // RANSAC + refit, vertices by ray-plane intersection.
  t0 = Clock::now();
  zeroMask(Kp_.height, Kp_.width, labels_);
  for (size_t i = 0; i < regions_.size(); ++i) {
    chainCorners(regions_[i].contour, corners_);
    filler_.fill(labels_, corners_, static_cast<uint8_t>(i + 1));  // = cv::fillPoly(LINE_8)
  }
  clearWhere(labels_, contours_.edges());
  // Pixels left to each region once the regions inside it are painted over.
  // Counted by runs of one label: rows are long runs, and a histogram increment per pixel waits on
  // the previous one's store.
  region_px_.assign(regions_.size() + 1, 0);  // [0]: unlabelled pixels (counted, not used)
  int* px = region_px_.data();
  const int lrows = labels_.rows, lcols = labels_.cols;
  for (int v = 0; v < lrows; ++v) {
    const uint8_t* lab = labels_.ptr<uint8_t>(v);
    int start = 0;
    for (int u = 1; u < lcols; ++u) {
      if (lab[u] != lab[start]) {
        px[lab[start]] += u - start;
        start = u;
      }
    }
    if (lcols > 0) px[lab[start]] += lcols - start;
  }
  region_px_.erase(region_px_.begin());  // region i's count at i (shrinks in place)
  if (points_.size() < regions_.size()) points_.resize(regions_.size());
  for (size_t i = 0; i < regions_.size(); ++i) {
    gatherPoints(labels_, static_cast<uint8_t>(i + 1), cv::boundingRect(regions_[i].contour), region_px_[i], frame.depth,
                 points_[i]);
  }

  const Eigen::Matrix3d R = T.R();
  const Eigen::Vector3d cam = T.translation;
  const double cos_tilt = std::cos(params_.max_tilt_deg * M_PI / 180.0);
  const double half = 0.5 * (factor_ - 1);
  double world_ms = 0.0;
  // Emits one region's polygon: world frame, tilt test, Polygon3. Returns the status.
  auto emit = [&](const std::vector<cv::Point2f>& refined, double area_px, const PlaneFit& fit) {
    if (n_reg == out.regions.size()) spare_reports_.append(out.regions);
    RegionReport& rep = out.regions[n_reg++];
    rep.polygon_px.clear();
    for (const auto& p : refined) {
      rep.polygon_px.emplace_back(static_cast<float>(factor_ * p.x + half), static_cast<float>(factor_ * p.y + half));
    }
    rep.area_px = area_px * factor_ * factor_;
    rep.kept = false;
    rep.polygon_index = -1;
    if (!fit.ok) {
      rep.status = fit.reason;
      return;
    }
    // 6. World frame and the walkability (tilt) test; only walkable regions have their edges
    // grown to the surface's edge (a riser's grown outline is never used: time saved).
    const auto tw = Clock::now();
    const Eigen::Vector3d nw = R * fit.normal;  // still towards the camera
    if (nw.z() < cos_tilt) {
      rep.status = "tilted beyond perception.max_tilt_deg (or facing down)";
      world_ms += msSince(tw);
      return;
    }
    world_ms += msSince(tw);
    growEdges(rep.polygon_px, fit);
    const auto tw2 = Clock::now();
    if (n_poly == out.polygons.size()) spare_polygons_.append(out.polygons);
    Polygon3& P = out.polygons[n_poly];
    P.vertices.clear();
    for (size_t k = 0; k < rep.polygon_px.size(); ++k) {
      const cv::Point2f& px = rep.polygon_px[k];
      const Eigen::Vector3d ray = K_.ray(px.x, px.y);
      const double nr = fit.normal.dot(ray);
      const double t = std::abs(nr) > 1e-9 ? fit.d / nr : -1.0;
      if (!(t > 0.0) || !std::isfinite(t)) {
        rep.status = "a vertex ray misses the plane (plane seen edge-on)";
        world_ms += msSince(tw2);
        return;
      }
      P.vertices.push_back(R * vertexOnPlane(px, ray, t, fit) + cam);
    }
    if (signedAreaXY(P.vertices) < 0.0) std::reverse(P.vertices.begin(), P.vertices.end());
    Eigen::Vector3d newell = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < P.vertices.size(); ++k) newell += P.vertices[k].cross(P.vertices[(k + 1) % P.vertices.size()]);
    P.normal = nw.normalized();
    P.offset = P.normal.dot(P.vertices[0]);
    P.area = 0.5 * std::abs(newell.dot(P.normal));
    P.inlier_ratio = fit.inlier_ratio;
    P.rms_residual = fit.rms;
    P.stamp = frame.stamp;
    P.id = -1;
    rep.kept = true;
    rep.status = "kept";
    rep.polygon_index = static_cast<int>(n_poly);
    ++n_poly;
    world_ms += msSince(tw2);
  };

  for (size_t i = 0; i < regions_.size(); ++i) {
    const ImageRegion& reg = regions_[i];
    const uint32_t seed = static_cast<uint32_t>(params_.ransac.seed + 7919 * i);
    PlaneFit fit = fitter_.fit(points_[i], seed);
    // A region enclosing other surfaces (its outer contour would claim their area: a Polygon3
    // has no holes), or one whose edges did not close around a single plane (too many
    // outliers): output the largest connected parts of it lying on its dominant planes, one
    // plane at a time (at most max_planes_per_region).
    const bool encloses = region_px_[i] < params_.contours.min_region_fill * reg.area_px;
    if (!encloses && (fit.ok || !fit.has_plane)) {
      emit(reg.refined, reg.area_px, fit);
      continue;
    }
    std::vector<Eigen::Vector3f>& remaining = points_[i];
    for (int part = 0; part < params_.contours.max_planes_per_region && fit.has_plane; ++part) {
      const char* why = splitRegion(static_cast<int>(i), fit, split_region_);
      if (why) {
        if (part == 0) {
          PlaneFit failed = fit;
          failed.ok = false;
          failed.reason = why;
          emit(reg.refined, reg.area_px, failed);
        }
        break;
      }
      emit(split_region_.refined, split_region_.area_px, fitter_.fit(split_points_, seed + 1 + part));
      // Remove the part from the region and look for the next plane in what is left.
      // (split_mask_ is 0 outside the part's bounding box.)
      const cv::Rect part_box = cv::boundingRect(split_region_.contour);
      cv::Mat1b labels_box = labels_(part_box);
      clearWhere(labels_box, split_mask_(part_box));
      size_t kept = 0;
      for (size_t j = 0; j < remaining.size(); ++j) {
        const Eigen::Vector3f& q = remaining[j];
        // Nearest processing pixel (the argument is > -1 inside the image: +0.5 and truncation round it).
        const double iz = 1.0 / q.z();
        const int up = std::clamp(static_cast<int>((K_.fx * q.x() * iz + K_.cx - half) / factor_ + 0.5), 0, Kp_.width - 1);
        const int vp = std::clamp(static_cast<int>((K_.fy * q.y() * iz + K_.cy - half) / factor_ + 0.5), 0, Kp_.height - 1);
        if (!split_mask_(vp, up)) remaining[kept++] = q;
      }
      remaining.resize(kept);
      fit = fitter_.fit(remaining, seed + 101 + part);
    }
  }
  out.timings.world = world_ms;
  out.timings.planes = msSince(t0) - world_ms;
  finish();
}

}  // namespace polygmap::perception
