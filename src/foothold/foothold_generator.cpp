#include "polygmap/foothold/foothold_generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <opencv2/imgproc.hpp>

#include "polygmap/core/error.hpp"
#include "polygmap/mapping/polygon_ops.hpp"

namespace polygmap::foothold {

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr float kNoData = std::numeric_limits<float>::quiet_NaN();
}  // namespace

namespace {
// The erosion kernel of a foot whose sole rectangle grows to half-sizes (ax along, ay across),
// swept over +-tol: 255 where a cell must be in the layer; centre = the foot centre.
cv::Mat1b footKernel(double ax, double ay, double tol, double g) {
  if (tol <= 0.0) {
    // Cells whose centres lie in [-ax, ax] x [-ay, ay] plus the first beyond a fractional edge:
    // the foot then lies inside the hull of cell centres that are all on the layer.
    const int kx = static_cast<int>(std::ceil(ax / g - 1e-9)), ky = static_cast<int>(std::ceil(ay / g - 1e-9));
    return cv::Mat1b(2 * ky + 1, 2 * kx + 1, uchar(255));
  }
  // Swept over +-tol in <= 0.5 deg steps; a cell is in when its centre is within one cell
  // (times sqrt 2, any orientation) of one of the rotated rectangles, plus the chord error
  // between yaw samples: the foot then lies inside the hull of the kernel's cell centres.
  const int steps = std::max(1, static_cast<int>(std::ceil(2.0 * tol / (0.5 * kDeg))));
  const double dth = 2.0 * tol / steps;
  const double infl = g * std::sqrt(2.0) + std::hypot(ax, ay) * dth * 0.5;
  const int k = static_cast<int>(std::ceil((std::hypot(ax, ay) + infl) / g));
  cv::Mat1b kernel(2 * k + 1, 2 * k + 1, uchar(0));
  for (int dr = -k; dr <= k; ++dr) {
    for (int dc = -k; dc <= k; ++dc) {
      const double x = dc * g, y = dr * g;
      for (int s = 0; s <= steps; ++s) {
        const double th = -tol + s * dth;
        const double qx = std::cos(th) * x + std::sin(th) * y, qy = -std::sin(th) * x + std::cos(th) * y;
        if (std::abs(qx) <= ax + infl && std::abs(qy) <= ay + infl) {
          kernel(dr + k, dc + k) = 255;
          break;
        }
      }
    }
  }
  return kernel;
}
// The span [xl, xr] of a convex hull (base_yaw XY) along the row y; false when the row misses
// it. Edges within 1e-9 m of the row count (a cell centre on the hull's edge is inside, whatever
// the rounding of the world-to-base rotation).
bool hullSpan(const std::vector<Eigen::Vector2d>& hull, double y, double& xl, double& xr) {
  xl = 1e300, xr = -1e300;
  for (size_t k = 0; k < hull.size(); ++k) {
    const auto& a = hull[k];
    const auto& c = hull[(k + 1) % hull.size()];
    constexpr double eps = 1e-9;
    if (y < std::min(a.y(), c.y()) - eps || y > std::max(a.y(), c.y()) + eps) continue;
    if (std::abs(a.y() - c.y()) < 1e-12) {
      xl = std::min({xl, a.x(), c.x()});
      xr = std::max({xr, a.x(), c.x()});
    } else {
      const double t = std::clamp((y - a.y()) / (c.y() - a.y()), 0.0, 1.0);
      const double x = a.x() + t * (c.x() - a.x());
      xl = std::min(xl, x);
      xr = std::max(xr, x);
    }
  }
  return xl <= xr;
}
}  // namespace

FootholdGenerator::Kernel::Kernel(cv::Mat1b k) : mask(std::move(k)) {
  // Decompose the kernel into axis-aligned rectangles (runs of rows with the same column span):
  // erosion by a union of kernels is the intersection of the erosions, and OpenCV erodes by a
  // rectangle separably, in O(1) per pixel.
  const int kr = mask.rows / 2, kc = mask.cols / 2;
  for (int r = 0; r < mask.rows; ++r) {
    int c0 = -1, c1 = -1;
    for (int c = 0; c < mask.cols; ++c) {
      if (mask(r, c)) {
        if (c0 < 0) c0 = c;
        c1 = c;
      }
    }
    if (c0 < 0) continue;
    for (int c = c0; c <= c1; ++c) mask(r, c) = 255;  // rows made convex (conservative)
    if (!rects.empty() && rects.back().dc0 == c0 - kc && rects.back().dc1 == c1 - kc && rects.back().dr1 == r - kr - 1) {
      rects.back().dr1 = r - kr;
    } else {
      rects.push_back({r - kr, r - kr, c0 - kc, c1 - kc});
    }
  }
}

FootholdGenerator::FootholdGenerator(const FootholdParams& params, const FootGeometry& foot) : params_(params), foot_(foot) {
  if (!(params_.g_res > 0.0) || !(params_.g_range >= params_.g_res)) {
    throw InputError("FootholdGenerator: needs g_res > 0 and g_range >= g_res");
  }
  const double g = params_.g_res;
  if (params_.erosion == "square") {
    const int n = std::max(0, params_.n_erosion);
    kernel_ = Kernel(cv::Mat1b(2 * n + 1, 2 * n + 1, uchar(255)));
    return;
  }
  const double ax = 0.5 * foot_.length + params_.margin_along;
  const double ay = 0.5 * foot_.width + params_.margin_across;
  const double tol = params_.yaw_tolerance_deg * kDeg;
  kernel_ = Kernel(footKernel(ax, ay, tol, g));
  if (params_.margin_along_preferred > params_.margin_along) {
    preferred_ = Kernel(footKernel(0.5 * foot_.length + params_.margin_along_preferred, ay, tol, g));
  }
}

cv::Mat1b FootholdGenerator::erode(const cv::Mat1b& mask, const Kernel& kernel) {
  cv::Mat1b out, tmp, shifted;
  for (const Rect& r : kernel.rects) {
    const int h = r.dr1 - r.dr0 + 1, w = r.dc1 - r.dc0 + 1;
    const cv::Mat k = cv::Mat::ones(h, w, CV_8U);
    // Outside the raster counts as unsupported (nothing is known beyond g_range).
    const bool centred = r.dr0 <= 0 && r.dr1 >= 0 && r.dc0 <= 0 && r.dc1 >= 0;
    cv::Mat1b& dst = out.empty() ? out : tmp;
    if (centred) {
      cv::erode(mask, dst, k, cv::Point(-r.dc0, -r.dr0), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    } else {
      // OpenCV wants the anchor inside the kernel: erode with the top-left anchor, giving
      // min over src(x + [0, w), y + [0, h)), then shift by (dc0, dr0).
      cv::erode(mask, shifted, k, cv::Point(0, 0), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
      dst = cv::Mat1b(mask.size(), uchar(0));
      const int rows = mask.rows, cols = mask.cols;
      const int r0 = std::max(0, -r.dr0), r1 = std::min(rows, rows - r.dr0);
      const int c0 = std::max(0, -r.dc0), c1 = std::min(cols, cols - r.dc0);
      if (r1 > r0 && c1 > c0) {
        shifted(cv::Range(r0 + r.dr0, r1 + r.dr0), cv::Range(c0 + r.dc0, c1 + r.dc0)).copyTo(dst(cv::Range(r0, r1), cv::Range(c0, c1)));
      }
    }
    if (&dst == &tmp) cv::bitwise_and(out, tmp, out);
  }
  if (out.empty()) out = mask.clone();
  return out;
}

FootholdResult FootholdGenerator::generate(const std::vector<Polygon3>& polygons, const Pose& T_world_base,
                                           const Pose& left, const Pose& right) const {
  double z = std::numeric_limits<double>::infinity();
  for (const Pose* sole : {&left, &right}) {
    for (const auto& c : foot_.corners()) z = std::min(z, ((*sole) * c).z());
  }
  if (!left.isFinite() || !right.isFinite()) z = std::numeric_limits<double>::quiet_NaN();
  return generate(polygons, T_world_base, z);
}

FootholdResult FootholdGenerator::generate(const std::vector<Polygon3>& polygons, const Pose& T_world_base,
                                           double z_foot) const {
  FootholdResult res;
  const double g = params_.g_res;
  res.g_res = g;
  res.half = static_cast<int>(std::floor(params_.g_range / g + 1e-9));
  res.z_foot = z_foot;
  const int n = 2 * res.half + 1;
  if (!T_world_base.isFinite() || !std::isfinite(z_foot)) {
    res.reason = "invalid input: non-finite base pose or sole height";
    return res;
  }
  const Eigen::Vector3d b = T_world_base.translation;
  const double psi = T_world_base.yaw();
  res.T_world_base_yaw = Pose::fromXYZYaw(b.x(), b.y(), b.z(), psi);
  const double cs = std::cos(psi), sn = std::sin(psi);
  // A point (x, y) of base_yaw in the world's XY.
  auto worldXY = [&](double x, double y) { return Eigen::Vector2d(b.x() + cs * x - sn * y, b.y() + sn * x + cs * y); };
  const double half = res.half;

  // Steps 1-6: per polygon the XY convex hull H_i (vertex z dropped), the cells of base_yaw
  // whose centres lie inside it (the paper's grid in the bounding box, kept inside H_i, then
  // moved to the base frame and range-filtered |x|, |y| <= g_range: sampling straight in base
  // cells does all three at once), height from the polygon's plane, and the per-cell maximum.
  res.height = cv::Mat1f(n, n, kNoData);
  // Per cell the polygon whose surface is its height (index into `hulls` / `surfaces`; kept when
  // the cell is removed for its height): where a layer's run of cells ends, the hulls give the
  // exact end between two cell centres (the candidate's centring below).
  cv::Mat1i owner(n, n, -1);
  std::vector<std::vector<Eigen::Vector2d>> hulls;
  std::vector<const Polygon3*> surfaces;
  std::vector<Eigen::Vector2d> hull_b;
  for (const Polygon3& p : polygons) {
    if (!p.validate().empty() || !(p.normal.z() > 0.1)) {
      ++res.polygons_rejected;
      continue;
    }
    std::vector<Eigen::Vector2d> pts;
    pts.reserve(p.vertices.size());
    for (const auto& v : p.vertices) {
      const double dx = v.x() - b.x(), dy = v.y() - b.y();
      pts.emplace_back(cs * dx + sn * dy, -sn * dx + cs * dy);
    }
    hull_b = mapping::convexHull(std::move(pts));
    if (hull_b.size() < 3) {
      ++res.polygons_rejected;
      continue;
    }
    double ymin = 1e300, ymax = -1e300;
    for (const auto& q : hull_b) {
      ymin = std::min(ymin, q.y());
      ymax = std::max(ymax, q.y());
    }
    const int r0 = std::max(0, static_cast<int>(std::ceil(ymin / g + half - 1e-9)));
    const int r1 = std::min(n - 1, static_cast<int>(std::floor(ymax / g + half + 1e-9)));
    bool used = false;
    const int id = static_cast<int>(hulls.size());
    for (int r = r0; r <= r1; ++r) {
      const double y = (r - half) * g;
      double xl, xr;
      if (!hullSpan(hull_b, y, xl, xr)) continue;
      const int c0 = std::max(0, static_cast<int>(std::ceil(xl / g + half - 1e-9)));
      const int c1 = std::min(n - 1, static_cast<int>(std::floor(xr / g + half + 1e-9)));
      float* row = res.height[r];
      int* own = owner[r];
      for (int c = c0; c <= c1; ++c) {
        const double x = (c - half) * g;
        const Eigen::Vector2d w = worldXY(x, y);
        const float zc = static_cast<float>(p.heightAt(w.x(), w.y()));
        if (!(row[c] >= zc)) row[c] = zc, own[c] = id;  // NaN-aware max
        used = true;
      }
    }
    if (used) {
      ++res.polygons_used;
      hulls.push_back(std::move(hull_b));
      surfaces.push_back(&p);
    }
  }

  // Step 7-8: z_foot given; remove cells above z_foot + g_z.
  const float z_cut = static_cast<float>(z_foot + params_.g_z);
  float zlo = std::numeric_limits<float>::infinity(), zhi = -zlo;
  int valid = 0;
  for (int r = 0; r < n; ++r) {
    float* row = res.height[r];
    for (int c = 0; c < n; ++c) {
      if (row[c] > z_cut) row[c] = kNoData;
      if (std::isnan(row[c])) continue;
      zlo = std::min(zlo, row[c]);
      zhi = std::max(zhi, row[c]);
      ++valid;
    }
  }
  res.eroded = cv::Mat1b(n, n, uchar(0));
  res.sole_layer = cv::Mat1b(n, n, uchar(0));
  if (res.polygons_used == 0) {
    res.reason = "no map polygon within g_range of the base";
    res.sole_layer_eroded = res.sole_layer.clone();
    return res;
  }

  // Step 9: height layers. Either cut at gaps (a histogram of heights at <= 1 mm), or the paper's
  // k = floor(z_base / h_layer).
  cv::Mat1i layer_of(n, n, -1);
  if (valid > 0) {
    if (params_.layering == "floor") {
      cv::Mat1i k_of(n, n, 0);
      std::map<int, int> index;  // floor(z_base / h_layer) -> layer
      for (int r = 0; r < n; ++r) {
        for (int c = 0; c < n; ++c) {
          const float zc = res.height(r, c);
          if (std::isnan(zc)) continue;
          k_of(r, c) = static_cast<int>(std::floor((zc - b.z()) / params_.h_layer));
          index.emplace(k_of(r, c), 0);
        }
      }
      int i = 0;
      for (auto& kv : index) kv.second = i++;
      res.layers.resize(index.size());
      for (int r = 0; r < n; ++r) {
        for (int c = 0; c < n; ++c) {
          if (!std::isnan(res.height(r, c))) layer_of(r, c) = index.at(k_of(r, c));
        }
      }
    } else {
      const double bin = std::max(1e-3, (zhi - zlo) / 200000.0);
      const int bins = static_cast<int>(std::floor((zhi - zlo) / bin)) + 1;
      std::vector<int> hist(bins, 0);
      auto binOf = [&](float zc) { return std::min(bins - 1, static_cast<int>(std::floor((zc - zlo) / bin))); };
      for (int r = 0; r < n; ++r) {
        for (int c = 0; c < n; ++c) {
          if (!std::isnan(res.height(r, c))) ++hist[binOf(res.height(r, c))];
        }
      }
      std::vector<int> layer_of_bin(bins, -1);
      int start = -1, last = -1;
      auto close = [&]() {
        // One run of occupied bins [start, last]; thicker than h_layer -> equal slices.
        const double thick = (last - start + 1) * bin;
        const int slices = std::max(1, static_cast<int>(std::ceil(thick / params_.h_layer - 1e-9)));
        const int first = static_cast<int>(res.layers.size());
        for (int s = 0; s < slices; ++s) res.layers.push_back({});
        for (int k = start; k <= last; ++k) {
          const int s = std::min(slices - 1, static_cast<int>((k - start) * bin / (thick / slices)));
          layer_of_bin[k] = first + s;
        }
      };
      for (int k = 0; k < bins; ++k) {
        if (!hist[k]) continue;
        if (start >= 0 && (k - last - 1) * bin > params_.layer_gap) {
          close();
          start = -1;
        }
        if (start < 0) start = k;
        last = k;
      }
      if (start >= 0) close();
      for (int r = 0; r < n; ++r) {
        for (int c = 0; c < n; ++c) {
          if (!std::isnan(res.height(r, c))) layer_of(r, c) = layer_of_bin[binOf(res.height(r, c))];
        }
      }
    }
  }
  for (auto& L : res.layers) L.mask = cv::Mat1b(n, n, uchar(0));  // (z_min, z_max: from the pass below)
  const float dlo = static_cast<float>(z_foot - params_.delta_foot), dhi = static_cast<float>(z_foot + params_.delta_foot);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> zmin(res.layers.size(), kInf), zmax(res.layers.size(), -kInf);
  for (int r = 0; r < n; ++r) {
    const int* lo = layer_of[r];
    const float* h = res.height[r];
    uchar* sole = res.sole_layer[r];
    for (int c = 0; c < n; ++c) {
      const int k = lo[c];
      if (k < 0) continue;
      const float zc = h[c];
      FootholdLayer& L = res.layers[k];
      L.mask(r, c) = 255;
      ++L.cells;
      zmin[k] = std::min(zmin[k], zc);
      zmax[k] = std::max(zmax[k], zc);
      if (zc >= dlo && zc <= dhi) sole[c] = 255;
    }
  }
  for (size_t k = 0; k < res.layers.size(); ++k) res.layers[k].z_min = zmin[k], res.layers[k].z_max = zmax[k];
  // Re-index after dropping empty slices (when there are any).
  const size_t before = res.layers.size();
  res.layers.erase(std::remove_if(res.layers.begin(), res.layers.end(), [](const FootholdLayer& L) { return L.cells == 0; }),
                   res.layers.end());
  if (res.layers.size() != before) {
    layer_of.setTo(-1);
    for (size_t k = 0; k < res.layers.size(); ++k) layer_of.setTo(static_cast<int>(k), res.layers[k].mask);
  }

  // Step 10: erode each layer by the foot (or N_erosion 3x3), P_eroded = union; the sole-height
  // layer eroded on its own. A layer on which the foot fits somewhere with the preferred margin
  // ahead and behind is eroded with it: its candidates then keep that margin on the map, where
  // centring alone can leave a run one cell long against an edge (a wedge's oblique front edge
  // meeting the across margin: the recorded spiral walk's 5 mm). A tread too short for it (the
  // paper's 0.28 m for a 0.26 m sole and 1 cm) keeps the foot-sized erosion and is centred on.
  std::vector<const Kernel*> kernel_of(res.layers.size(), &kernel_);
  for (size_t k = 0; k < res.layers.size(); ++k) {
    FootholdLayer& L = res.layers[k];
    L.eroded_cells = 0;
    if (!preferred_.rects.empty()) {
      L.eroded = erode(L.mask, preferred_);
      L.eroded_cells = cv::countNonZero(L.eroded);
    }
    if (L.eroded_cells > 0) {
      L.margin_along = params_.margin_along_preferred;
      kernel_of[k] = &preferred_;
    } else {
      L.margin_along = params_.erosion == "square" ? 0.0 : params_.margin_along;
      L.eroded = erode(L.mask, kernel_);
      L.eroded_cells = cv::countNonZero(L.eroded);
    }
    cv::bitwise_or(res.eroded, L.eroded, res.eroded);
  }
  res.sole_layer_eroded = erode(res.sole_layer, kernel_);

  // Step 11: p* = the eroded cell nearest the base with z > z_foot + Delta_foot; p** = the nearest
  // one in a higher layer with z > z(p*) + Delta_foot.
  // With centring along the heading, a run of eroded cells that the window cuts is not a
  // candidate: it reaches the first or last column where a foot still fits inside the window
  // (nothing is known beyond g_range), so its middle is not the middle of the surface, which goes
  // on. stairs_10: the first candidate on tread 1, when the window had just uncovered 0.27 m of
  // its 0.30, was centred in that: 7 mm from its true back edge, where the next frame's, with the
  // whole tread in range, had 18 mm. A landing or floor longer than the range then has none; the
  // planner places walkway steps from the map, not from candidates.
  cv::Mat1b cut(n, n, uchar(0));
  if (params_.centre_along_heading) {
    for (size_t l = 0; l < res.layers.size(); ++l) {
      const int first = kernel_of[l]->mask.cols / 2, last = n - 1 - first;  // the columns a foot centre can have
      const cv::Mat1b& E = res.layers[l].eroded;
      for (int r = 0; r < n; ++r) {
        const uchar* e = E[r];
        uchar* k = cut[r];
        for (int c = std::max(first, 0); c < n && e[c]; ++c) k[c] = 255;
        for (int c = std::min(last, n - 1); c >= 0 && e[c]; --c) k[c] = 255;
      }
    }
  }
  bool only_cut = false;  // the last search found eroded cells above z_min, all in cut runs
  const int ctr = res.half;
  auto nearest = [&](float z_min, int min_layer, int& br, int& bc) {
    long best = std::numeric_limits<long>::max();
    br = bc = -1;
    bool saw_cut = false;
    for (int r = 0; r < n; ++r) {
      const uchar* e = res.eroded[r];
      for (int c = 0; c < n; ++c) {
        if (!e[c] || !(res.height(r, c) > z_min) || layer_of(r, c) < min_layer) continue;
        if (cut(r, c)) {
          saw_cut = true;
          continue;
        }
        const long d = static_cast<long>(r - ctr) * (r - ctr) + static_cast<long>(c - ctr) * (c - ctr);
        if (d < best || (d == best && std::abs(r - ctr) < std::abs(br - ctr))) {
          best = d;
          br = r;
          bc = c;
        }
      }
    }
    only_cut = br < 0 && saw_cut;
    return br >= 0;
  };
  // Centring on cells alone is off by up to half a cell: the run's end cells are the last
  // centres inside the layer, its surface ends anywhere up to the next centre. Where the layer
  // ends between two centres of a row (the hull of the cell's polygon ends, or a higher polygon's
  // begins), the hulls tell exactly. The foot centred on eroded cells (c0 .. c1) of row r needs
  // the kernel's rows r - kr .. r + kr from column c0 - kc to c1 + kc: its heel must clear the
  // latest of those rows' exact starts and its toe the earliest of their exact ends; the centre
  // moves from the cells' middle to the middle of those (by less than half a cell; not for a
  // kernel that is not one centred rectangle, e.g. swept over a yaw tolerance).
  auto runEnd = [&](int r, int c_in, int step) {
    const int c_out = c_in + step;
    const double x_in = (c_in - half) * g, x_out = (c_out - half) * g, mid = 0.5 * (x_in + x_out);
    if (c_out < 0 || c_out >= n || owner(r, c_in) < 0) return mid;  // the window's edge: nothing known beyond
    const int o_in = owner(r, c_in), o_out = owner(r, c_out);
    const double y = (r - half) * g;
    double xl, xr;
    if (!hullSpan(hulls[o_in], y, xl, xr)) return mid;
    double e = step > 0 ? xr : xl;
    const Eigen::Vector2d w = worldXY(x_out, y);
    if (o_out >= 0 && o_out != o_in && surfaces[o_out]->heightAt(w.x(), w.y()) > surfaces[o_in]->heightAt(w.x(), w.y()) &&
        hullSpan(hulls[o_out], y, xl, xr)) {
      e = step > 0 ? std::min(e, xl) : std::max(e, xr);  // a higher surface takes over first
    }
    // Anything else (the cell beyond removed or layered apart though its polygon goes on) keeps
    // the cell boundary, as the raster has it.
    return (e - x_in) * step >= -1e-9 && (x_out - e) * step >= -1e-9 ? e : mid;  // (1e-9: the raster's edge rule)
  };
  auto centreBetweenEdges = [&](int r, int c0, int c1, int k) {
    const double cells = (0.5 * (c0 + c1) - half) * g;  // the middle of the run's cell centres
    const Kernel& K = *kernel_of[k];
    if (K.rects.size() != 1 || K.rects.front().dc0 != -K.rects.front().dc1) return cells;
    const Rect& q = K.rects.front();
    const cv::Mat1b& M = res.layers[k].mask;
    double heel = -std::numeric_limits<double>::infinity(), toe = std::numeric_limits<double>::infinity();
    for (int rr = std::max(0, r + q.dr0); rr <= std::min(n - 1, r + q.dr1); ++rr) {
      int a = c0 + q.dc0, z = c1 + q.dc1;
      if (a < 0 || z >= n || !M(rr, a) || !M(rr, z)) return cells;  // (erosion guarantees them)
      while (a > 0 && M(rr, a - 1)) --a;
      while (z < n - 1 && M(rr, z + 1)) ++z;
      heel = std::max(heel, runEnd(rr, a, -1));
      toe = std::min(toe, runEnd(rr, z, +1));
    }
    return cells + std::clamp(0.5 * (heel + toe) - cells, -0.5 * g, 0.5 * g);
  };
  auto makeCandidate = [&](int r, int c) {
    FootholdCandidate cand;
    const int k = layer_of(r, c);
    cand.layer = k;
    const FootholdLayer& L = res.layers[k];
    auto toWorld = [&](double x, double y, double zc) {
      const Eigen::Vector2d w = worldXY(x, y);
      return Eigen::Vector3d(w.x(), w.y(), zc);
    };
    const Eigen::Vector2d cell = res.cellCentre(r, c);
    cand.nearest_cell = toWorld(cell.x(), cell.y(), res.height(r, c));
    double x = cell.x();
    int cc = c;
    if (params_.centre_along_heading) {
      int c0 = c, c1 = c;
      while (c0 > 0 && L.eroded(r, c0 - 1)) --c0;
      while (c1 < n - 1 && L.eroded(r, c1 + 1)) ++c1;
      x = centreBetweenEdges(r, c0, c1, k);
      cc = (c0 + c1) / 2;
    }
    cand.position_base = Eigen::Vector2d(x, cell.y());
    cand.position = toWorld(x, cell.y(), res.height(r, cc));
    cand.yaw = psi;
    // Clearance from the distance transform of the layer (raster limits are not tread edges):
    // distance to the nearest cell centre outside the layer, minus half a cell. Computed in a
    // window reaching 0.25 m beyond the foot; a value is clamped to the distance to the window's
    // edge, so it never overstates the clearance (it is exact up to 0.25 m).
    const int wr = static_cast<int>(std::ceil((std::max(0.5 * foot_.length, 0.5 * foot_.width) + 0.25) / g));
    const cv::Rect win = cv::Rect(c - wr, r - wr, 2 * wr + 1, 2 * wr + 1) & cv::Rect(0, 0, n, n);
    cv::Mat1b padded;
    cv::copyMakeBorder(L.mask(win), padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(255));
    cv::Mat1f dt;
    cv::distanceTransform(padded, dt, cv::DIST_L2, cv::DIST_MASK_5);  // 5x5 chamfer: < 2% error
    auto dtAt = [&](double xb, double yb) {
      const double fc = xb / g + half - win.x + 1.0, fr = yb / g + half - win.y + 1.0;  // +1: padding
      const int c0 = static_cast<int>(std::floor(fc)), r0 = static_cast<int>(std::floor(fr));
      if (c0 < 0 || r0 < 0 || c0 + 1 >= dt.cols || r0 + 1 >= dt.rows) return 0.0;
      const double tx = fc - c0, ty = fr - r0;
      const double v = (1 - ty) * ((1 - tx) * dt(r0, c0) + tx * dt(r0, c0 + 1)) + ty * ((1 - tx) * dt(r0 + 1, c0) + tx * dt(r0 + 1, c0 + 1));
      // Window edges that are not the raster's limit bound what the window can tell.
      double bound = std::numeric_limits<double>::infinity();
      if (win.x > 0) bound = std::min(bound, fc - 1.0);
      if (win.y > 0) bound = std::min(bound, fr - 1.0);
      if (win.x + win.width < n) bound = std::min(bound, win.width - (fc - 1.0));
      if (win.y + win.height < n) bound = std::min(bound, win.height - (fr - 1.0));
      return std::min(v, bound);
    };
    cand.edge_distance = dtAt(x, cell.y()) * g - 0.5 * g;
    const double ax = 0.5 * foot_.length, ay = 0.5 * foot_.width;
    double m = std::numeric_limits<double>::infinity();
    const int sx = std::max(2, static_cast<int>(std::ceil(2 * ax / (0.5 * g)))), sy = std::max(2, static_cast<int>(std::ceil(2 * ay / (0.5 * g))));
    for (int i = 0; i <= sx; ++i) {
      const double px = x - ax + 2 * ax * i / sx;
      m = std::min({m, dtAt(px, cell.y() - ay), dtAt(px, cell.y() + ay)});
    }
    for (int i = 0; i <= sy; ++i) {
      const double py = cell.y() - ay + 2 * ay * i / sy;
      m = std::min({m, dtAt(x - ax, py), dtAt(x + ax, py)});
    }
    cand.foot_margin = m * g - 0.5 * g;
    return cand;
  };

  int r1 = -1, c1 = -1;
  if (!nearest(static_cast<float>(z_foot + params_.delta_foot), 0, r1, c1)) {
    bool higher = false;
    for (const auto& L : res.layers) higher = higher || L.z_max > z_foot + params_.delta_foot;
    if (valid == 0) res.reason = "every surface within g_range is higher than z_foot + g_z";
    else if (!higher) res.reason = "no surface higher than z_foot + delta_foot (and at most z_foot + g_z) within g_range";
    else if (only_cut) res.reason = "the higher surfaces that fit the foot run on beyond g_range (their middle is not known yet)";
    else res.reason = "higher surfaces exist, but none fits the foot with its margins after erosion";
    return res;
  }
  res.primary = makeCandidate(r1, c1);
  const Eigen::Vector3d d = res.primary->position - b;
  res.theta_rel = wrapAngle(std::atan2(d.y(), d.x()) - psi);
  int r2 = -1, c2 = -1;
  if (nearest(static_cast<float>(res.height(r1, c1) + params_.delta_foot), layer_of(r1, c1) + 1, r2, c2)) {
    res.secondary = makeCandidate(r2, c2);
  }
  return res;
}

}  // namespace polygmap::foothold
