#include "polygmap/planning/swing_clearance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace polygmap::planning {

StairTerrain::StairTerrain(const std::vector<Polygon3>& polygons, double min_cell) {
  for (size_t i = 0; i < polygons.size(); ++i) {
    const Polygon3& p = polygons[i];
    if (!p.validate().empty() || !(p.normal.z() > 0.1)) continue;
    Surface s;
    s.index = static_cast<int>(i);
    s.id = p.id;
    s.polygon = &p;
    for (const auto& v : p.vertices) s.ring.emplace_back(v.x(), v.y());
    if (signedArea(s.ring) < 0) std::reverse(s.ring.begin(), s.ring.end());
    s.lo = s.hi = s.ring.front();
    for (const auto& q : s.ring) {
      s.lo = s.lo.cwiseMin(q);
      s.hi = s.hi.cwiseMax(q);
    }
    surfaces_.push_back(std::move(s));
  }
  double area = 0.0, perimeter = 0.0;
  for (const Surface& s : surfaces_) {
    const Eigen::Vector2d e = s.hi - s.lo;
    area += e.x() * e.y();
    perimeter += e.x() + e.y();
  }
  index_ = mapping::BoxGrid(mapping::BoxGrid::cellFor(min_cell, area, perimeter, surfaces_.size()));
  for (size_t k = 0; k < surfaces_.size(); ++k) index_.insert(static_cast<int>(k), surfaces_[k].lo, surfaces_[k].hi);
}

double StairTerrain::height(int k, const Eigen::Vector2d& p) const { return surfaces_[k].polygon->heightAt(p.x(), p.y()); }

int StairTerrain::surfaceAt(const Eigen::Vector2d& p) const {
  int best = -1;
  double zb = -std::numeric_limits<double>::infinity();
  if (!p.allFinite()) return best;
  // The cells visit the surfaces out of index order: of equally high ones the lowest index wins,
  // as in a scan in index order.
  index_.forEach(p, p, [&](int k) {
    if (!pointInPolygon(surfaces_[k].ring, p)) return;
    const double z = height(k, p);
    if (z > zb || (z == zb && k < best)) {
      zb = z;
      best = k;
    }
  });
  return best;
}

std::vector<int> StairTerrain::near(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double margin) const {
  const Eigen::Vector2d m = Eigen::Vector2d::Constant(margin);
  if (!(lo.allFinite() && hi.allFinite() && std::isfinite(margin))) return {};
  return index_.query(lo - m, hi + m);
}

Eigen::Vector3d swingPosition(const SwingRequest& req, const SwingSolution& sol, double t) {
  const double u = swingProgress(t, req.t_lift, req.t_land, sol.rho);
  Eigen::Vector3d p = req.start + u * (req.end - req.start);
  p.z() = sol.profile.z(t);
  return p;
}

double swingYaw(const SwingRequest& req, const SwingSolution& sol, double t) {
  const double u = swingProgress(t, req.t_lift, req.t_land, sol.rho);
  return req.yaw_start + u * std::remainder(req.yaw_end - req.yaw_start, 2.0 * M_PI);
}

namespace {

/// Progress values at which the swing is checked: N equal steps of the horizontal path and N
/// equal steps of time (swingProgress's smoothstep is slow near both ends, where the foot still
/// rises or already descends steeply per unit of path), merged in order.
std::vector<double> progressSamples(int N) {
  std::vector<double> u;
  u.reserve(2 * static_cast<size_t>(N));
  for (int j = 1; j < N; ++j) {
    const double f = static_cast<double>(j) / N;
    u.push_back(f);
    u.push_back(f * f * (3.0 - 2.0 * f));
  }
  std::sort(u.begin(), u.end());
  u.erase(std::unique(u.begin(), u.end(), [](double a, double b) { return b - a < 1e-12; }), u.end());
  return u;
}

/// The geometry of one footprint sample against the nearby surfaces.
struct SampleGeometry {
  double u = 0.0;
  double lower = -std::numeric_limits<double>::infinity();  // sole z lower bound (no penetration)
  std::vector<std::pair<double, double>> bands;             // forbidden open sole-z intervals
};

struct EdgeHit {
  double dh;
  double z;
  int surface;
};

/// A footprint with its axes and corners precomputed (the hot loop avoids trigonometry).
struct FastRect {
  Eigen::Vector2d c, ax, ay;
  double hx, hy;
  std::array<Eigen::Vector2d, 4> k;
  Eigen::Vector2d lo, hi;
  explicit FastRect(const RotatingRectangle& r)
      : c(r.centre), ax(std::cos(r.theta), std::sin(r.theta)), ay(-ax.y(), ax.x()), hx(0.5 * r.length), hy(0.5 * r.width) {
    k = {c + hx * ax + hy * ay, c - hx * ax + hy * ay, c - hx * ax - hy * ay, c + hx * ax - hy * ay};
    lo = hi = k[0];
    for (const auto& q : k) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  double dist(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d d = p - c;
    const double ex = std::max(0.0, std::abs(d.dot(ax)) - hx), ey = std::max(0.0, std::abs(d.dot(ay)) - hy);
    return std::sqrt(ex * ex + ey * ey);
  }
  bool inside(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d d = p - c;
    return std::abs(d.dot(ax)) <= hx && std::abs(d.dot(ay)) <= hy;
  }
};

double segDist(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double L2 = ab.squaredNorm();
  const double s = L2 > 0.0 ? std::clamp((p - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

/// Horizontal distance segment-rectangle (0 when they meet): in the rectangle's frame the
/// segment is clipped against the box (Liang-Barsky); if nothing is left, the distance is the
/// smallest of the endpoint and corner distances.
double segRectDist(const FastRect& r, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d da = a - r.c, db = b - r.c;
  const double x0 = da.dot(r.ax), y0 = da.dot(r.ay), x1 = db.dot(r.ax), y1 = db.dot(r.ay);
  double t0 = 0.0, t1 = 1.0;
  const double dx = x1 - x0, dy = y1 - y0;
  auto clip = [&](double p, double q) {
    if (p == 0.0) return q >= 0.0;
    const double t = q / p;
    if (p < 0.0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
    return true;
  };
  if (clip(-dx, x0 + r.hx) && clip(dx, r.hx - x0) && clip(-dy, y0 + r.hy) && clip(dy, r.hy - y0) && t0 <= t1) return 0.0;
  double d = std::min(r.dist(a), r.dist(b));
  for (const auto& q : r.k) d = std::min(d, segDist(q, a, b));
  return d;
}

/// Visits the edges of the nearby surfaces that are not exempt for this footprint, and reports
/// overlap (footprint meets the surface) for the no-penetration rule.
template <class OnEdge, class OnOverlap>
void visit(const StairTerrain& terrain, const std::vector<int>& near, const RotatingRectangle& rect, double reach,
           OnEdge&& onEdge, OnOverlap&& onOverlap) {
  const FastRect fr(rect);
  EdgeHit hits[64];
  for (int k : near) {
    const auto& s = terrain.surfaces()[k];
    if (s.hi.x() < fr.lo.x() - reach || s.hi.y() < fr.lo.y() - reach || s.lo.x() > fr.hi.x() + reach || s.lo.y() > fr.hi.y() + reach) {
      continue;  // no edge within reach, no overlap
    }
    const size_t n = s.ring.size();
    int nh = 0;
    bool touches = false;
    std::vector<EdgeHit> more;
    for (size_t i = 0; i < n; ++i) {
      const auto& a = s.ring[i];
      const auto& b = s.ring[(i + 1) % n];
      if (std::max(a.x(), b.x()) < fr.lo.x() - reach || std::min(a.x(), b.x()) > fr.hi.x() + reach ||
          std::max(a.y(), b.y()) < fr.lo.y() - reach || std::min(a.y(), b.y()) > fr.hi.y() + reach) {
        continue;
      }
      const double dh = segRectDist(fr, a, b);
      if (dh <= 0.0) touches = true;
      if (dh < reach) {
        const EdgeHit h{dh, std::max(terrain.height(k, a), terrain.height(k, b)), k};
        if (nh < 64) hits[nh++] = h;
        else more.push_back(h);
      }
    }
    const bool bbox_meets = !(s.hi.x() < fr.lo.x() || s.hi.y() < fr.lo.y() || s.lo.x() > fr.hi.x() || s.lo.y() > fr.hi.y());
    int corners_in = 0;
    if (bbox_meets) {
      for (const auto& c : fr.k) corners_in += pointInPolygon(s.ring, c) ? 1 : 0;
    }
    const bool overlap = touches || corners_in > 0 || (bbox_meets && fr.inside(s.ring.front()));
    const bool inside = !touches && corners_in == 4;
    if (overlap) {
      double zmax = -std::numeric_limits<double>::infinity();
      for (const auto& c : fr.k) zmax = std::max(zmax, terrain.height(k, c));
      onOverlap(zmax, s.id);
    }
    if (!inside) {
      for (int i = 0; i < nh; ++i) onEdge(hits[i]);
      for (const auto& h : more) onEdge(h);
    }
  }
}

}  // namespace

SwingSolution SwingClearanceSolver::solve(const StairTerrain& terrain, const SwingRequest& req) const {
  SwingSolution sol;
  sol.profile.z_start = req.start.z();
  sol.profile.z_land = req.end.z();
  sol.profile.t_lift = req.t_lift;
  sol.profile.t_land = req.t_land;
  if (!req.start.allFinite() || !req.end.allFinite() || !std::isfinite(req.yaw_start) || !std::isfinite(req.yaw_end) ||
      !(req.t_lift > 0) || !(req.t_land > 0)) {
    sol.reason = "invalid swing (non-finite pose or non-positive duration)";
    return sol;
  }
  const double c = params_.clearance + params_.sampling_margin;
  const double H = params_.box_height;
  const double z_hi = std::max(req.start.z(), req.end.z());
  const RotatingRectangle r0 = footprint(foot_, req.start.head<2>(), req.yaw_start);
  const RotatingRectangle r1 = footprint(foot_, req.end.head<2>(), req.yaw_end);
  Eigen::Vector2d lo = r0.centre.cwiseMin(r1.centre), hi = r0.centre.cwiseMax(r1.centre);
  const std::vector<int> near = terrain.near(lo, hi, 0.5 * foot_.length + c + 0.05);

  // Rest placements: the footprint must not be inside a higher solid.
  const double tol = params_.penetration_tolerance;
  for (int end = 0; end < 2; ++end) {
    const RotatingRectangle& r = end ? r1 : r0;
    const double z = end ? req.end.z() : req.start.z();
    std::string bad;
    visit(terrain, near, r, 0.0, [](const EdgeHit&) {}, [&](double zs, int id) {
      if (zs > z + tol && bad.empty()) bad = "surface " + std::to_string(id);
    });
    if (!bad.empty()) {
      sol.reason = std::string(end ? "landing" : "lift-off") + " footprint is inside " + bad + " (below its top)";
      return sol;
    }
  }

  // Footprint samples along the horizontal path (independent of the apex and the delay).
  const double dyaw = std::remainder(req.yaw_end - req.yaw_start, 2.0 * M_PI);
  const double travel = (req.end.head<2>() - req.start.head<2>()).norm() + std::abs(dyaw) * 0.5 * foot_.length;
  const int N = std::max(8, static_cast<int>(std::ceil(travel / params_.sample_spacing)));
  const std::vector<double> us = progressSamples(N);
  std::vector<SampleGeometry> samples(us.size());
  for (size_t j = 0; j < us.size(); ++j) {
    SampleGeometry& g = samples[j];
    g.u = us[j];
    const Eigen::Vector2d p = req.start.head<2>() + g.u * (req.end.head<2>() - req.start.head<2>());
    const RotatingRectangle r = footprint(foot_, p, req.yaw_start + g.u * dyaw);
    visit(
        terrain, near, r, c,
        [&](const EdgeHit& h) {
          const double rr = std::sqrt(std::max(0.0, c * c - h.dh * h.dh));
          g.bands.emplace_back(h.z - rr - H, h.z + rr);
        },
        [&](double zs, int) { g.lower = std::max(g.lower, zs - tol); });
  }

  // For each delay rho: forbidden apex intervals, then the lowest admissible apex.
  const double a_min = z_hi + params_.min_lift, a_max = z_hi + params_.max_lift;
  double best = std::numeric_limits<double>::infinity(), best_rho = 0.0;
  std::vector<std::pair<double, double>> iv;
  for (double rho : params_.rho_candidates) {
    const double t0 = rho * req.t_lift, t_step = (1.0 - rho) * (req.t_lift + req.t_land);
    if (!(t_step > 0)) continue;
    if (rho > 0.0 && kSwingPeakSpeedRatio * travel > params_.max_horizontal_speed * t_step) continue;
    SwingProfile prof = sol.profile;
    iv.clear();
    double a = a_min;
    for (const auto& g : samples) {
      double al, be;
      prof.affine(t0 + swingProgressFraction(g.u) * t_step, al, be);
      if (be < 1e-9) {  // at an end: z fixed; the constraint cannot be met by lifting
        bool bad = al < g.lower;
        for (const auto& b : g.bands) bad = bad || (al > b.first && al < b.second);
        if (bad) iv.emplace_back(-1e300, 1e300);
        continue;
      }
      if (std::isfinite(g.lower)) a = std::max(a, (g.lower - al) / be);
      for (const auto& b : g.bands) iv.emplace_back((b.first - al) / be, (b.second - al) / be);
    }
    std::sort(iv.begin(), iv.end());
    for (const auto& in : iv) {
      if (in.first >= a) break;
      if (in.second > a) a = in.second;
    }
    if (a < best - 1e-9) {
      best = a;
      best_rho = rho;
    }
  }
  if (!(best <= a_max)) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "no swing clears the stair edges by %.2f m with a lift <= %.2f m", params_.clearance, params_.max_lift);
    sol.reason = buf;
    return sol;
  }
  sol.ok = true;
  sol.profile.z_apex = best;
  sol.rho = best_rho;
  sol.lift = best - z_hi;
  sol.min_clearance = clearanceOf(terrain, req, sol, &sol.nearest_surface);
  return sol;
}

double SwingClearanceSolver::clearanceOf(const StairTerrain& terrain, const SwingRequest& req, const SwingSolution& sol,
                                         int* nearest) const {
  const double H = params_.box_height;
  const double reach = 0.15;  // edges farther than this horizontally are not reported
  const RotatingRectangle r0 = footprint(foot_, req.start.head<2>(), req.yaw_start);
  const RotatingRectangle r1 = footprint(foot_, req.end.head<2>(), req.yaw_end);
  const std::vector<int> near = terrain.near(r0.centre.cwiseMin(r1.centre), r0.centre.cwiseMax(r1.centre), 0.5 * foot_.length + reach);
  const double T = req.t_lift + req.t_land;
  const double dyaw = std::remainder(req.yaw_end - req.yaw_start, 2.0 * M_PI);
  const double travel = (req.end.head<2>() - req.start.head<2>()).norm() + std::abs(dyaw) * 0.5 * foot_.length;
  const int N = std::max(8, static_cast<int>(std::ceil(travel / params_.sample_spacing)));
  const double t0 = sol.rho * req.t_lift, t_step = (1.0 - sol.rho) * T;
  double best = 1e9;
  int best_id = -1;
  for (const double u : progressSamples(N)) {
    const double z = sol.profile.z(t0 + swingProgressFraction(u) * t_step);
    const Eigen::Vector2d p = req.start.head<2>() + u * (req.end.head<2>() - req.start.head<2>());
    const RotatingRectangle r = footprint(foot_, p, req.yaw_start + u * dyaw);
    visit(
        terrain, near, r, reach,
        [&](const EdgeHit& h) {
          const double dv = std::max({0.0, z - h.z, h.z - (z + H)});
          const double d = std::hypot(h.dh, dv);
          if (d < best) {
            best = d;
            best_id = terrain.surfaces()[h.surface].id;
          }
        },
        [](double, int) {});
  }
  if (nearest) *nearest = best_id;
  return best;
}

}  // namespace polygmap::planning
