#include "polygmap/planning/torso_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "polygmap/planning/swing_clearance.hpp"
#include "polygmap/planning/visible_tops.hpp"

namespace polygmap::planning {

namespace {

/// Area centroid of a simple ring (the vertex mean for a degenerate one).
Eigen::Vector2d centroid(const std::vector<Eigen::Vector2d>& ring) {
  double a = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  const size_t n = ring.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = ring[i];
    const Eigen::Vector2d& q = ring[(i + 1) % n];
    const double w = p.x() * q.y() - q.x() * p.y();
    a += w;
    c += w * (p + q);
  }
  if (std::abs(a) < 1e-12) {
    c.setZero();
    for (const auto& p : ring) c += p;
    return c / std::max<size_t>(1, n);
  }
  return c / (3.0 * a);
}

double pointSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double L2 = e.squaredNorm();
  const double t = L2 > 0 ? std::clamp((p - a).dot(e) / L2, 0.0, 1.0) : 0.0;
  return (a + t * e - p).norm();
}

/// Smallest distance between two rings (vertex to edge, both ways; 0 when a vertex is inside).
double ringDistance(const std::vector<Eigen::Vector2d>& A, const std::vector<Eigen::Vector2d>& B) {
  double d = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    const auto& P = pass == 0 ? A : B;
    const auto& Q = pass == 0 ? B : A;
    for (const auto& p : P) {
      if (pointInPolygon(Q, p)) return 0.0;
      for (size_t i = 0; i < Q.size(); ++i) d = std::min(d, pointSegment(p, Q[i], Q[(i + 1) % Q.size()]));
    }
  }
  return d;
}


/// Sorted parameters t of the line o + t d's crossings of the ring's edges.
std::vector<double> crossings(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& o, const Eigen::Vector2d& d) {
  std::vector<double> ts;
  const size_t n = ring.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p = ring[i], e = ring[(i + 1) % n] - ring[i];
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = p - o;
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (u >= 0.0 && u < 1.0) ts.push_back((w.x() * e.y() - w.y() * e.x()) / den);
  }
  std::sort(ts.begin(), ts.end());
  return ts;
}

/// Interval [a, b] (params along o + t d) of the line inside the ring that contains t = 0.
bool runThrough(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& o, const Eigen::Vector2d& d, double& a, double& b) {
  const std::vector<double> ts = crossings(ring, o, d);
  for (size_t i = 0; i + 1 < ts.size(); i += 2) {
    if (ts[i] <= 1e-9 && ts[i + 1] >= -1e-9) {
      a = ts[i];
      b = ts[i + 1];
      return true;
    }
  }
  return false;
}

/// The heading across an elongated outline (perpendicular to its long principal axis, from its
/// second moments of area), of the two directions the one nearer `ref`; false when the outline's
/// principal axes differ by less than `min_aspect` in length (a landing, a floor: no long axis).
bool acrossTread(const std::vector<Eigen::Vector2d>& ring, double ref, double min_aspect, double& yaw) {
  double A = 0, cx = 0, cy = 0, ixx = 0, iyy = 0, ixy = 0;  // integrals of 1, x, y, y^2, x^2, xy
  const size_t n = ring.size();
  if (n < 3) return false;
  const Eigen::Vector2d o = ring[0];  // relative coordinates (conditioning)
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p = ring[i] - o, q = ring[(i + 1) % n] - o;
    const double c = p.x() * q.y() - q.x() * p.y();
    A += c / 2;
    cx += (p.x() + q.x()) * c / 6;
    cy += (p.y() + q.y()) * c / 6;
    ixx += (p.y() * p.y() + p.y() * q.y() + q.y() * q.y()) * c / 12;
    iyy += (p.x() * p.x() + p.x() * q.x() + q.x() * q.x()) * c / 12;
    ixy += (p.x() * q.y() + 2 * p.x() * p.y() + 2 * q.x() * q.y() + q.x() * p.y()) * c / 24;
  }
  if (std::abs(A) < 1e-9) return false;
  cx /= A, cy /= A;
  // Central second moments (covariance of the area), sign-normalised by A (CW outlines).
  const double sxx = iyy / A - cx * cx, syy = ixx / A - cy * cy, sxy = ixy / A - cx * cy;
  const double tr = 0.5 * (sxx + syy), det = std::sqrt(std::max(0.0, 0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy));
  const double l1 = tr + det, l2 = tr - det;
  if (!(l2 > 0.0) || std::sqrt(l1 / l2) < min_aspect) return false;
  const double axis = 0.5 * std::atan2(2 * sxy, sxx - syy);  // the long axis
  yaw = axis + M_PI / 2;
  if (std::cos(yaw - ref) < 0) yaw += M_PI;
  yaw = std::remainder(yaw, 2 * M_PI);
  return true;
}

/// The first interval [enter, exit] (enter >= 0) of the ray o + t d, t >= 0, inside the ring.
bool firstRunAhead(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& o, const Eigen::Vector2d& d, double& enter, double& exit) {
  const std::vector<double> ts = crossings(ring, o, d);
  for (size_t i = 0; i + 1 < ts.size(); i += 2) {
    if (ts[i + 1] <= 0.0) continue;
    enter = std::max(0.0, ts[i]);
    exit = ts[i + 1];
    return true;
  }
  return false;
}

/// Does the sole inflated by c on every side (length L + 2c, width w + 2c), heading d, fit in
/// the ring somewhere along its centre line o + t d (on the runs of the outline through t = 0)? Tested on
/// its two long edges and its centre line (exact for a convex outline).
bool soleFits(const std::vector<Eigen::Vector2d>& ring, const FootGeometry& foot, const Eigen::Vector2d& o, const Eigen::Vector2d& d,
              double c) {
  const Eigen::Vector2d n(-d.y(), d.x());
  const double half = 0.5 * foot.width + c;
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  for (double e : {-half, 0.0, half}) {
    double a, b;
    if (!runThrough(ring, o + e * n, d, a, b)) return false;
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  }
  return hi - lo >= foot.length + 2.0 * c;
}

/// The sole's clearance on the ring: the largest c in [c_min, c_max] for which soleFits
/// (bisection; the fit is monotone in c on a convex outline), or -inf when not even the sole
/// shrunk by |c_min| fits.
double soleClearance(const std::vector<Eigen::Vector2d>& ring, const FootGeometry& foot, const Eigen::Vector2d& o,
                     const Eigen::Vector2d& d) {
  double lo = -0.45 * foot.width, hi = 0.3;
  if (!soleFits(ring, foot, o, d, lo)) return -std::numeric_limits<double>::infinity();
  if (soleFits(ring, foot, o, d, hi)) return hi;
  while (hi - lo > 5e-4) {
    const double m = 0.5 * (lo + hi);
    (soleFits(ring, foot, o, d, m) ? lo : hi) = m;
  }
  return lo;
}


/// Along the heading, the left sole's place minus the right sole's when each is centred on its
/// own run of the ring (the run along both of its long edges, as the planner centres a sole on
/// a tread); false when a sole's edge leaves the ring.
bool pairStagger(const std::vector<Eigen::Vector2d>& ring, const FootGeometry& foot, const Eigen::Vector2d& q, double yaw, double y_b,
                 double& stagger, double* mean = nullptr) {
  const Eigen::Vector2d d(std::cos(yaw), std::sin(yaw)), n(-d.y(), d.x());
  double mid[2];
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector2d o = q + (s == 0 ? y_b : -y_b) * n;
    double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
    for (double e : {-0.5 * foot.width, 0.5 * foot.width}) {
      double a, b;
      if (!runThrough(ring, o + e * n, d, a, b)) return false;
      lo = std::max(lo, a);
      hi = std::min(hi, b);
    }
    mid[s] = 0.5 * (lo + hi);
  }
  stagger = mid[0] - mid[1];
  if (mean) *mean = 0.5 * (mid[0] + mid[1]);
  return true;
}

/// The heading within +-window of yaw0 at which the pair's soles, each centred on its run, are
/// side by side (stagger 0; on a wedge: square to the radial bisector), or yaw0 when none is
/// found. A staggered pair from a heading not square to the tread stretches the legs.
double squareYaw(const std::vector<Eigen::Vector2d>& ring, const FootGeometry& foot, const Eigen::Vector2d& q, double yaw0, double y_b,
                 double window) {
  const int n = 24;
  double best = yaw0, best_abs = std::numeric_limits<double>::infinity();
  double prev_y = 0.0, prev_s = 0.0;
  bool have_prev = false;
  for (int i = 0; i <= n; ++i) {
    const double y = yaw0 - window + 2.0 * window * i / n;
    double st;
    if (!pairStagger(ring, foot, q, y, y_b, st)) {
      have_prev = false;
      continue;
    }
    if (std::abs(st) < best_abs) {
      best_abs = std::abs(st);
      best = y;
    }
    if (have_prev && (prev_s < 0) != (st < 0)) {
      // Bracketed root: bisection.
      double a = prev_y, b = y, sa = prev_s;
      for (int k = 0; k < 30; ++k) {
        const double m = 0.5 * (a + b);
        double sm;
        if (!pairStagger(ring, foot, q, m, y_b, sm)) break;
        if ((sm < 0) == (sa < 0)) {
          a = m;
          sa = sm;
        } else {
          b = m;
        }
      }
      const double r = 0.5 * (a + b);
      double sr;
      if (pairStagger(ring, foot, q, r, y_b, sr) && std::abs(sr) <= best_abs + 1e-12 &&
          (best_abs > 1e-4 || std::abs(r - yaw0) < std::abs(best - yaw0))) {
        best_abs = std::abs(sr);
        best = r;
      }
    }
    prev_y = y;
    prev_s = st;
    have_prev = true;
  }
  return best;
}

}  // namespace

double stancePairClearance(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& torso, double yaw, double y_b,
                           const FootGeometry& foot) {
  if (ring.size() < 3 || !torso.allFinite() || !std::isfinite(yaw)) return -std::numeric_limits<double>::infinity();
  const Eigen::Vector2d d(std::cos(yaw), std::sin(yaw)), n(-d.y(), d.x());
  // Centre line of each sole: p_f = p_t + R_z b_f, b_f = [0, +-y_b]; along it the sole centre is free.
  return std::min(soleClearance(ring, foot, torso + y_b * n, d), soleClearance(ring, foot, torso - y_b * n, d));
}

std::vector<TorsoPose> stairTorsoPath(const std::vector<Polygon3>& polygons, const TorsoPose& start, const PlanningParams& P,
                                      const StairPathOptions& o, std::string* why) {
  auto none = [&](const char* reason) {
    if (why) *why = reason;
    return std::vector<TorsoPose>{};
  };
  if (!start.position.allFinite() || !std::isfinite(start.yaw)) return none("start torso pose is not finite");
  const StairTerrain terrain(polygons, P.index_cell);
  const auto& S = terrain.surfaces();
  int cur = terrain.surfaceAt(start.position.head<2>());
  if (cur < 0) {
    // The torso above the seam of two mapped treads (an SS stance, the feet a tread apart; the
    // outlines leave a few centimetres between them): the nearest surface within `adjacency`.
    // (Farther boxes hold no outline within `adjacency`; the index lists the others in order.)
    double best = o.adjacency;
    const Eigen::Vector2d p0 = start.position.head<2>();
    for (int k : terrain.near(p0, p0, o.adjacency + 1e-6)) {
      const auto& r = S[k].ring;
      for (size_t i = 0; i < r.size(); ++i) {
        const double d = pointSegment(start.position.head<2>(), r[i], r[(i + 1) % r.size()]);
        if (d < best) {
          best = d;
          cur = k;
        }
      }
    }
  }
  if (cur < 0) return none("no surface under the torso");
  const int start_surface = cur;
  std::vector<Eigen::Vector2d> c(S.size());
  std::vector<double> z(S.size());
  for (size_t k = 0; k < S.size(); ++k) {
    c[k] = centroid(S[k].ring);
    z[k] = terrain.height(static_cast<int>(k), c[k]);
  }
  // Chain the step surfaces. The start surface is entered at the torso, not at its centroid
  // (the floor's centroid can be anywhere).
  std::vector<int> chain;
  std::vector<bool> used(S.size(), false);
  used[cur] = true;
  Eigen::Vector2d p = start.position.head<2>();
  Eigen::Vector2d h(std::cos(start.yaw), std::sin(start.yaw));
  double z_cur = terrain.height(cur, p);
  const double max_dz = std::max(P.max_step_up, P.max_step_down);
  while (static_cast<int>(chain.size()) < o.max_surfaces) {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    // Only surfaces whose box comes within `adjacency` of the current one's can be adjacent.
    for (int j : terrain.near(S[cur].lo, S[cur].hi, o.adjacency + 1e-6)) {
      if (used[j]) continue;
      const double dz = std::abs(z[j] - z_cur);
      if (dz <= P.level_tolerance || dz > max_dz + 1e-9) continue;  // a step up or down only
      const Eigen::Vector2d v = c[j] - p;
      const double d = v.norm();
      if (d < 1e-6 || std::acos(std::clamp(v.dot(h) / d, -1.0, 1.0)) > o.max_ahead_angle) continue;
      if (d >= best_d || ringDistance(S[cur].ring, S[j].ring) > o.adjacency) continue;
      best = j;
      best_d = d;
    }
    if (best < 0) break;
    used[best] = true;
    chain.push_back(best);
    h = (c[best] - p).normalized();
    p = c[best];
    z_cur = z[best];
    cur = best;
  }
  if (chain.empty()) return none("no step surface adjacent to the start surface ahead");

  // Poses at the centroids, heading along the chain (central differences).
  std::vector<Eigen::Vector2d> pts{start.position.head<2>()};
  // Each pose starts at its surface's centroid; the last surface's, when it is much larger than
  // the tread before it (a spiral's top tread reaching round the turn, a landing, the floor at
  // the bottom), or lies farther than max_top_offset aside of the line ahead (the top of the
  // flight seen only in part: the visible part's centroid is wherever the camera's view of it
  // is), can lie far off the flight's line (suite case 24, seed 100027: 0.5 m round the turn,
  // the pose heading back across it; n200 seed 1 cases 26 and 75: the top's centroid 0.3-0.6 m
  // aside turned the last pose 10-20 deg and the step onto the top came out 0.66 m wide / 4 cm
  // narrow). There the pose is on the line ahead — square to the tread before it, or along the
  // start heading — where it enters the surface plus half a tread spacing.
  std::vector<Eigen::Vector2d> anchor(chain.size());
  for (size_t i = 0; i < chain.size(); ++i) {
    anchor[i] = c[chain[i]];
    if (i + 1 == chain.size()) {
      const Eigen::Vector2d from = pts.back();
      const Eigen::Vector2d before = i >= 1 ? pts[pts.size() - 2] : Eigen::Vector2d(from - 0.3 * Eigen::Vector2d(std::cos(start.yaw), std::sin(start.yaw)));
      Eigen::Vector2d dir = (from - before).normalized();
      // After a tread the line ahead is square to that tread (the chord from the centroid before
      // it follows where the centroids lie, not the flight).
      double y_prev;
      if (i >= 1 && o.min_tread_aspect > 0.0 && acrossTread(S[chain[i - 1]].ring, std::atan2(dir.y(), dir.x()), o.min_tread_aspect, y_prev)) {
        dir = Eigen::Vector2d(std::cos(y_prev), std::sin(y_prev));
      }
      const bool large = i >= 1 && std::abs(signedArea(S[chain[i]].ring)) > 1.5 * std::abs(signedArea(S[chain[i - 1]].ring));
      const bool aside = o.max_top_offset > 0.0 && std::abs(dir.x() * (c[chain[i]] - from).y() - dir.y() * (c[chain[i]] - from).x()) > o.max_top_offset;
      double enter, exit;
      if ((large || aside) && firstRunAhead(S[chain[i]].ring, from, dir, enter, exit)) {
        // Half a tread spacing inside (at least 0.15 m: from the start the "spacing" to the
        // first centroid can be a few centimetres), at most half the run through it.
        const double half = std::max(0.5 * (from - before).norm(), 0.15);
        const Eigen::Vector2d e = from + (enter + std::min(0.5 * (exit - enter), half)) * dir;
        if (terrain.surfaceAt(e) == chain[i]) anchor[i] = e;
      }
    }
    pts.push_back(anchor[i]);
  }
  // Only treads count (a floor's or a large landing's centroid can be anywhere).
  auto isTread = [&](int k) { return std::abs(signedArea(S[k].ring)) <= o.max_tread_area; };
  const bool start_on_tread = (c[start_surface] - start.position.head<2>()).norm() < o.start_tread_radius && isTread(start_surface);
  // Standing on a tread (square to it), the first pose's heading within max_heading_change of the
  // robot's. Its central difference runs from the torso to the second surface's centroid, which
  // for a spiral's top tread (twice as deep as the others, reaching round the turn) pointed 50
  // deg off the next tread's own heading (suite case 24, seed 100027: 80 deg for a tread square
  // at about 26 deg), beyond what squaring the pose to its tread (max_yaw_adjust) recovers.
  // (Not between later poses: from a start on the floor 0.8 m away the first two chords of a
  // regular 22 deg spiral already differ by more.)
  auto headings = [&] {
    std::vector<double> yaw;
    for (size_t i = 1; i < pts.size(); ++i) {
      const Eigen::Vector2d d = i + 1 < pts.size() ? pts[i + 1] - pts[i - 1] : pts[i] - pts[i - 1];
      double y = std::atan2(d.y(), d.x());
      if (o.max_heading_change > 0.0 && i == 1 && start_on_tread) {
        y = start.yaw + std::clamp(std::remainder(y - start.yaw, 2 * M_PI), -o.max_heading_change, o.max_heading_change);
      }
      yaw.push_back(y);
    }
    return yaw;
  };
  std::vector<double> yaw = headings();
  // The first chained surface's heading is the reference (the approach may be at an angle).
  // Standing on a tread (its centroid near the torso; a floor's can be anywhere), the heading
  // from it to the next tread counts too: on a spiral with one tread mapped ahead, the turn is
  // between the tread under the robot and that one.
  std::vector<double> tread_yaw;
  for (size_t i = 0; i < chain.size(); ++i)
    if (isTread(chain[i])) tread_yaw.push_back(yaw[i]);
  double turn_on_stairs = 0.0;
  if (!tread_yaw.empty()) {
    turn_on_stairs = std::abs(std::remainder(tread_yaw.back() - tread_yaw.front(), 2 * M_PI));
    if (start_on_tread) {
      if (isTread(chain[0])) {
        const Eigen::Vector2d d0 = anchor[0] - c[start_surface];
        const double y0 = std::atan2(d0.y(), d0.x());
        turn_on_stairs = std::max(turn_on_stairs, std::abs(std::remainder(tread_yaw.back() - y0, 2 * M_PI)));
      }
      // ... and so does the robot's own heading there (it stands square to the tread it is on).
      turn_on_stairs = std::max(turn_on_stairs, std::abs(std::remainder(tread_yaw.back() - start.yaw, 2 * M_PI)));
    }
  }
  // ... and the treads' own orientations: the heading square to each elongated tread outline
  // (across its long principal axis), the largest turn from the first of them — or from the
  // robot's own heading when it stands on a tread (however far that tread's centroid): a flight
  // walked straight so far leaves the feet turned from the treads ahead. The chords between
  // centroids turn only where the centroids do, and the field of view cuts a wide flight's
  // treads to a strip whose centroids line up: a 4.5 deg spiral showed less than min_turn over
  // the treads mapped ahead, the robot walked it straight and at the top, 27 deg round, the step
  // onto it was 0.45-0.51 m long (suite n200 seed 1 cases 60, 62, 149; n40 case 1, 4.3 deg: the
  // inner sole had too little of the tread ahead).
  if (o.min_tread_aspect > 0.0) {
    std::vector<double> across;
    const double ref = start.yaw;
    double y;
    if (isTread(start_surface)) across.push_back(ref);
    for (size_t i = 0; i < chain.size(); ++i) {
      if (isTread(chain[i]) && acrossTread(S[chain[i]].ring, across.empty() ? ref : across.back(), o.min_tread_aspect, y)) across.push_back(y);
    }
    // The largest turn from the first (the top of a flight, if elongated, need not be square to it).
    for (size_t i = 1; i < across.size(); ++i) turn_on_stairs = std::max(turn_on_stairs, std::abs(std::remainder(across[i] - across.front(), 2 * M_PI)));
  }
  if (turn_on_stairs < o.min_turn) return none("the staircase does not turn: the straight path is kept");

  // Across the heading, move each pose from the centroid to where both soles of a stance pair
  // (p_f = p_t + R_z b_f, b_f = [0, +-y_b]) have room: on a wedge the depth along the heading
  // grows with the radius, so the inner sole at the centroid can be shorter of tread than the
  // sole itself. The clearance is measured on the visible tops (what the planner places on).
  if (o.foot_clearance > 0.0 && o.max_offset > 0.0) {
    VisibleTopsOptions vo;
    vo.index_cell = P.index_cell;
    const std::vector<Polygon3> tops = visibleTops(polygons, {}, vo);
    const StairTerrain top_terrain(tops, P.index_cell);
    std::vector<const std::vector<Eigen::Vector2d>*> ring(chain.size());
    for (size_t i = 0; i < chain.size(); ++i) {
      ring[i] = &S[chain[i]].ring;
      const int kt = top_terrain.surfaceAt(anchor[i]);
      if (kt >= 0 && top_terrain.surfaces()[kt].id == S[chain[i]].id) ring[i] = &top_terrain.surfaces()[kt].ring;
    }
    const double step = std::max(1e-3, o.offset_step);
    const int n_off = static_cast<int>(std::floor(o.max_offset / step + 1e-9));
    // Two passes: the offsets change the central-difference headings they were found for.
    std::vector<double> offset(chain.size(), 0.0);
    for (int pass = 0; pass < 2; ++pass) {
      for (size_t i = 0; i < chain.size(); ++i) {
        const Eigen::Vector2d n(-std::sin(yaw[i]), std::cos(yaw[i]));
        const Eigen::Vector2d c0 = anchor[i];
        const double z0 = z[chain[i]];
        // The previous pose's offset from its centroid (the start's: from this one's), which this
        // pose's stays within max_lateral_step of.
        const double prev = i == 0 ? n.dot(start.position.head<2>() - c0) : offset[i - 1];
        double best_t = 0.0, best_c = -std::numeric_limits<double>::infinity();
        bool reached = false;
        for (int j = 0; j <= n_off && !reached; ++j) {
          // Nearest offsets first; at equal distance the side with more room.
          for (double sgn : {1.0, -1.0}) {
            if (j == 0 && sgn < 0) continue;
            if (o.max_lateral_step > 0.0 && std::abs(sgn * j * step - prev) > o.max_lateral_step + 1e-9) continue;
            const Eigen::Vector2d q = c0 + sgn * j * step * n;
            // Stay on this step surface (same height): the torso is above its own tread.
            const int kq = terrain.surfaceAt(q);
            if (kq < 0 || std::abs(terrain.height(kq, q) - z0) > P.level_tolerance) continue;
            const double cl = stancePairClearance(*ring[i], q, yaw[i], P.y_b, o.foot);
            if (cl > best_c + 5e-4 || (cl >= o.foot_clearance && best_c < o.foot_clearance)) {
              best_c = cl;
              best_t = sgn * j * step;
            }
            if (cl >= o.foot_clearance) reached = true;
          }
        }
        if (std::isfinite(best_c)) {
          pts[i + 1] = c0 + best_t * n;
          offset[i] = best_t;
        } else {
          offset[i] = 0.0;
        }
      }
      yaw = headings();
    }
  }
  // Headings square to each tread (the pair side by side when each sole is centred on its run):
  // central differences are on a regular spiral's interior treads, not at its first and last.
  if (o.max_yaw_adjust > 0.0) {
    VisibleTopsOptions vo;
    vo.index_cell = P.index_cell;
    const std::vector<Polygon3> tops = visibleTops(polygons, {}, vo);
    const StairTerrain top_terrain(tops, P.index_cell);
    for (size_t i = 0; i < chain.size(); ++i) {
      const std::vector<Eigen::Vector2d>* ring = &S[chain[i]].ring;
      const int kt = top_terrain.surfaceAt(pts[i + 1]);
      if (kt >= 0 && top_terrain.surfaces()[kt].id == S[chain[i]].id) ring = &top_terrain.surfaces()[kt].ring;
      yaw[i] = squareYaw(*ring, o.foot, pts[i + 1], yaw[i], P.y_b, o.max_yaw_adjust);
      // And along it, the torso between the soles so placed (on a wedge: on its bisector).
      double st, mean;
      if (pairStagger(*ring, o.foot, pts[i + 1], yaw[i], P.y_b, st, &mean)) {
        const Eigen::Vector2d q = pts[i + 1] + mean * Eigen::Vector2d(std::cos(yaw[i]), std::sin(yaw[i]));
        const int kq = terrain.surfaceAt(q);
        if (kq >= 0 && std::abs(terrain.height(kq, q) - z[chain[i]]) <= P.level_tolerance) pts[i + 1] = q;
      }
    }
  }

  std::vector<TorsoPose> path;
  for (size_t i = 1; i < pts.size(); ++i) {
    TorsoPose t;
    t.position = Eigen::Vector3d(pts[i].x(), pts[i].y(), terrain.height(chain[i - 1], pts[i]) + P.torso_height);
    t.yaw = yaw[i - 1];
    path.push_back(t);
  }
  if (o.tail > 0.0) {
    TorsoPose end = path.back();
    end.position += o.tail * Eigen::Vector3d(std::cos(end.yaw), std::sin(end.yaw), 0.0);
    path.push_back(end);
  }
  if (why) why->clear();
  return path;
}

}  // namespace polygmap::planning
