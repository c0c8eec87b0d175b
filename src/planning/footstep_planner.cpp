#include "polygmap/planning/footstep_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "polygmap/foothold/foothold_generator.hpp"
#include "polygmap/planning/visible_tops.hpp"

namespace polygmap::planning {

namespace {

std::string fmt(const char* f, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

/// The torso path as a polyline of torso poses with arc length.
struct Path {
  std::vector<TorsoPose> pts;
  std::vector<double> s;
  double length() const { return s.back(); }
  TorsoPose at(double q) const {
    if (pts.size() == 1) return pts[0];
    q = std::clamp(q, 0.0, length());
    size_t i = std::upper_bound(s.begin(), s.end(), q) - s.begin();
    i = std::clamp<size_t>(i, 1, pts.size() - 1);
    const double L = s[i] - s[i - 1];
    const double a = L > 0 ? (q - s[i - 1]) / L : 0.0;
    TorsoPose p;
    p.position = pts[i - 1].position + a * (pts[i].position - pts[i - 1].position);
    p.yaw = pts[i - 1].yaw + a * std::remainder(pts[i].yaw - pts[i - 1].yaw, 2 * M_PI);
    return p;
  }
};

/// On the surface under the feet, a station moving them less than this is a shuffle, not
/// planned, m (on a tread the feet already fill, the walkway's far station lies a few cm ahead).
constexpr double kMinShuffle = 0.10;

/// The widest gap between surfaces along the path a stride spans (wider: the map ends), m.
/// Narrower than the sole (0.26 m), so nothing in such a gap can carry a foot.
constexpr double kMaxGap = 0.15;

struct Run {
  int surface = -1;  // terrain surface index, -1 = gap
  double s0 = 0, s1 = 0, z = 0;
};

enum class StationKind { Tread, Fixed };

struct Station {
  double s = 0.0;
  int run = -1;
  StationKind kind = StationKind::Fixed;
  int slope = 0;  // +1 ascending onto it, -1 descending, 0 level
  double yaw_offset = 0.0;
  bool on_tread = false;  // a tread's station (kept when a foothold candidate takes it over)
};

/// Interval [a, b] (params along o + t d) of the line inside the ring that contains t_ref.
bool lineRun(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& o, const Eigen::Vector2d& d, double t_ref,
             double& a, double& b) {
  std::vector<double> ts;
  const size_t n = ring.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p = ring[i], q = ring[(i + 1) % n];
    const Eigen::Vector2d e = q - p;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = p - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (u >= 0.0 && u < 1.0) ts.push_back(t);
  }
  std::sort(ts.begin(), ts.end());
  for (size_t i = 0; i + 1 < ts.size(); i += 2) {
    if (t_ref >= ts[i] - 1e-9 && t_ref <= ts[i + 1] + 1e-9) {
      a = ts[i];
      b = ts[i + 1];
      return true;
    }
  }
  return false;
}

struct FootState {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  double yaw = 0.0;
};

double meanYaw(double a, double b) { return std::atan2(std::sin(a) + std::sin(b), std::cos(a) + std::cos(b)); }

}  // namespace

FootstepPlanner::FootstepPlanner(const PlanningParams& params, const HumanoidDimensions& robot) : params_(params), robot_(robot) {}

TorsoPose centredBetweenFeet(const TorsoPose& torso, const StartFeet& feet) {
  const Eigen::Vector2d n(-std::sin(torso.yaw), std::cos(torso.yaw));  // the torso's left
  const Eigen::Vector2d mid = 0.5 * (feet.left + feet.right).head<2>();
  TorsoPose out = torso;
  out.position.head<2>() += n.dot(mid - torso.position.head<2>()) * n;
  return out;
}

Plan FootstepPlanner::plan(const std::vector<Polygon3>& polygons, const TorsoPose& start, const std::vector<TorsoPose>& path_in,
                           int max_steps, const foothold::FootholdResult* footholds, const StartFeet* start_feet) const {
  const PlanningParams& P = params_;
  const FootGeometry& foot = robot_.foot;
  Plan plan;
  plan.gait = P.gait;
  plan.dt = P.dt;
  plan.start_torso = start;
  if (max_steps < 0) max_steps = P.max_steps;
  auto fail = [&](std::string why) {
    plan.ok = false;
    plan.reason = std::move(why);
    plan.steps.clear();  // nothing of a failed plan is executable
    plan.trajectory.clear();
    return plan;
  };
  if (!start.position.allFinite() || !std::isfinite(start.yaw)) return fail("start torso pose is not finite");
  for (const auto& p : path_in) {
    if (!p.position.allFinite() || !std::isfinite(p.yaw)) return fail("torso path has a non-finite pose");
  }
  if (start_feet && (!start_feet->left.allFinite() || !start_feet->right.allFinite() || !std::isfinite(start_feet->left_yaw) ||
                     !std::isfinite(start_feet->right_yaw))) {
    return fail("start feet are not finite");
  }
  if (polygons.empty()) return fail("empty map (no polygons)");
  if (footholds && !footholds->found()) return fail("no foothold: " + footholds->reason);
  // The start soles: the given ones, or p_f = p_t + R_z(phi) b_f (side by side).
  Eigen::Vector3d start_pos[2];
  double start_yaw[2];
  for (Side side : {Side::Left, Side::Right}) {
    const int i = static_cast<int>(side);
    start_pos[i] = footFromTorso(start, side, P.y_b, P.torso_height);
    start_yaw[i] = start.yaw;
    if (start_feet) {
      start_pos[i] = side == Side::Left ? start_feet->left : start_feet->right;
      start_yaw[i] = side == Side::Left ? start_feet->left_yaw : start_feet->right_yaw;
    }
  }
  // The map as seen from above and consistent with the soles (visible_tops.hpp): overlapping
  // outlines of treads a step apart resolved in favour of the higher one, and nothing mapped
  // above a stance sole inside its footprint (the sole's height: the measured one when the feet
  // are given, else the map's under it).
  std::vector<Polygon3> tops;
  {
    const StairTerrain t0(polygons, P.index_cell);
    std::vector<StanceContact> contacts;
    for (int i = 0; i < 2; ++i) {
      const RotatingRectangle r = footprint(foot, start_pos[i].head<2>(), start_yaw[i]);
      const int k = t0.surfaceAt(r.centre);
      if (start_feet) {
        contacts.push_back({r, start_pos[i].z()});
      } else if (k >= 0) {
        // Side-by-side feet from the torso: the lowest surface under the sole is the one it is on.
        double z = t0.height(k, r.centre);
        for (int j = 0; j < static_cast<int>(t0.surfaces().size()); ++j) {
          if (pointInPolygon(t0.surfaces()[j].ring, r.centre)) z = std::min(z, t0.height(j, r.centre));
        }
        contacts.push_back({r, z});
      }
    }
    VisibleTopsOptions vo;
    vo.step_tolerance = vo.contact_tolerance = P.level_tolerance;
    vo.index_cell = P.index_cell;
    tops = visibleTops(polygons, contacts, vo);
  }
  const StairTerrain terrain(tops, P.index_cell);
  if (terrain.surfaces().empty()) return fail("no valid walkable polygon in the map");

  // Torso path: from the torso, sideways onto the start soles' midpoint when they are given.
  const TorsoPose origin = start_feet ? centredBetweenFeet(start, *start_feet) : start;
  Path path;
  path.pts.push_back(origin);
  if (path_in.empty()) {
    TorsoPose end = origin;
    end.position += P.path_length * Eigen::Vector3d(std::cos(start.yaw), std::sin(start.yaw), 0.0);
    path.pts.push_back(end);
  } else {
    path.pts.insert(path.pts.end(), path_in.begin(), path_in.end());
  }
  path.s.push_back(0.0);
  for (size_t i = 1; i < path.pts.size(); ++i) {
    path.s.push_back(path.s.back() + (path.pts[i].position - path.pts[i - 1].position).head<2>().norm());
  }

  // Start feet: the given soles, or p_f = p_t + R_z(phi) b_f (side by side); heights from the map.
  FootState feet[2];
  for (Side side : {Side::Left, Side::Right}) {
    const Eigen::Vector3d p = start_pos[static_cast<int>(side)];
    const double yaw = start_yaw[static_cast<int>(side)];
    const RotatingRectangle r = footprint(foot, p.head<2>(), yaw);
    const int k = terrain.surfaceAt(r.centre);
    if (k < 0) return fail(std::string("no map surface under the start ") + toString(side) + " foot");
    feet[static_cast<int>(side)].pos = Eigen::Vector3d(p.x(), p.y(), terrain.height(k, r.centre));
    feet[static_cast<int>(side)].yaw = yaw;
  }
  plan.start_left = feet[0].pos;
  plan.start_right = feet[1].pos;
  plan.start_yaw = start.yaw;
  plan.start_left_yaw = feet[0].yaw;
  plan.start_right_yaw = feet[1].yaw;
  // Staggered start feet (a truncated SS plan): the trailing foot swings first, past the leading
  // one. lead_s: the leading ankle along the start heading, relative to the torso.
  std::optional<Side> trailing;
  double lead_s = 0.0;
  int lead_surface = -1;
  {
    const Eigen::Vector2d h(std::cos(start.yaw), std::sin(start.yaw));
    const double sl = h.dot(feet[0].pos.head<2>() - start.position.head<2>());
    const double sr = h.dot(feet[1].pos.head<2>() - start.position.head<2>());
    if (start_feet && std::abs(sl - sr) > stagger_tolerance) {
      trailing = sl < sr ? Side::Left : Side::Right;
      const FootState& lead = feet[static_cast<int>(other(*trailing))];
      lead_s = std::max(sl, sr);
      lead_surface = terrain.surfaceAt(footprint(foot, lead.pos.head<2>(), lead.yaw).centre);
    }
  }

  // Runs of surfaces along the path centre line (5 mm samples; runs < 5 cm are noise).
  std::vector<Run> runs;
  const double ds = 0.005;
  for (double q = 0.0; q <= path.length() + 1e-9; q += ds) {
    const Eigen::Vector2d xy = path.at(q).position.head<2>();
    const int k = terrain.surfaceAt(xy);
    if (runs.empty() || runs.back().surface != k) runs.push_back({k, q, q, k >= 0 ? terrain.height(k, xy) : 0.0});
    runs.back().s1 = q;
  }
  {
    std::vector<Run> clean;
    for (const Run& r : runs) {
      if (!clean.empty() && r.s1 - r.s0 < 0.05 && &r != &runs.front()) {
        clean.back().s1 = r.s1;  // absorb a sliver
        continue;
      }
      if (!clean.empty() && clean.back().surface == r.surface) {
        clean.back().s1 = r.s1;
        continue;
      }
      clean.push_back(r);
    }
    runs.swap(clean);
  }
  if (runs.size() > 1 && runs.front().surface < 0 && runs[1].surface >= 0 &&
      (runs.front().s1 - runs.front().s0 < 0.05 || (runs[1].surface == lead_surface && runs.front().s1 - runs.front().s0 < kMaxGap))) {
    // The torso above the seam between two mapped treads (an SS stance with the feet a tread
    // apart; the outlines leave a centimetre between them), or above the unmapped crack behind
    // a tread the leading foot already stands on (a landing's far edge, on the way down): the
    // path starts on the next surface.
    runs[1].s0 = runs.front().s0;
    runs.erase(runs.begin());
  }
  if (runs.front().surface < 0) return fail("the torso path starts off the map");
  // A crack between two surfaces (the unmapped strip between a landing's far edge and the
  // first tread down, where the nosing hides the tread's back from the camera): through it the
  // map shows what lies below (the floor mapped under the flight), a short run lower than the
  // walkable runs on both sides. No sole fits on it (shorter than kMaxGap < the sole), so it is
  // a gap the stride spans like an unmapped one, not a drop ending the path: the soles still
  // go wholly on the surfaces either side (place() keeps every sole on its polygon).
  for (size_t i = 1; i + 1 < runs.size(); ++i) {
    Run& r = runs[i];
    if (r.surface < 0 || r.s1 - r.s0 > kMaxGap) continue;
    int before = -1, after = -1;
    for (int j = static_cast<int>(i) - 1; j >= 0; --j) {
      if (runs[j].surface >= 0) {
        before = j;
        break;
      }
    }
    for (size_t j = i + 1; j < runs.size(); ++j) {
      if (runs[j].surface >= 0) {
        after = static_cast<int>(j);
        break;
      }
    }
    if (before < 0 || after < 0 || runs[after].s0 - runs[before].s1 > kMaxGap) continue;
    if (r.z < runs[before].z - P.level_tolerance && r.z < runs[after].z - P.level_tolerance) r.surface = -1;
  }
  {
    std::vector<Run> merged;
    for (const Run& r : runs) {
      if (!merged.empty() && merged.back().surface < 0 && r.surface < 0) {
        merged.back().s1 = r.s1;
      } else {
        merged.push_back(r);
      }
    }
    runs.swap(merged);
  }
  // A drop deeper than the legs reach down (the far edge of a stair's top, a platform) ends the
  // walkable path like the map's end: the plan stops, feet squared, before it. (A step up out
  // of reach stays an explicit "step too high": it is an obstacle on the path.)
  for (size_t i = 1, last = 0; i < runs.size(); ++i) {
    if (runs[i].surface < 0) continue;
    if (runs[last].z - runs[i].z > P.max_step_down + P.level_tolerance) {
      runs.resize(i);
      break;
    }
    last = i;
  }

  // Stations.
  const double toe = foot.ankle_to_toe, heel = foot.ankleToHeel(), off = 0.5 * (toe - heel);
  std::vector<Station> stations;
  double s_prev = 0.0;
  auto walk = [&](int ri, double from, double to, int slope_first) {
    if (to < from + 0.02) return;
    const int n = std::max(1, static_cast<int>(std::ceil((to - from) / P.step_length - 1e-9)));
    for (int i = 1; i <= n; ++i) stations.push_back({from + (to - from) * i / n, ri, StationKind::Fixed, i == 1 ? slope_first : 0, 0.0});
  };
  for (size_t ri = 0; ri < runs.size(); ++ri) {
    const Run& r = runs[ri];
    if (r.surface < 0) {
      if (r.s1 - r.s0 > kMaxGap) break;  // end of the map along the path
      continue;
    }
    int next = -1;
    for (size_t j = ri + 1; j < runs.size(); ++j) {
      if (runs[j].surface >= 0) {
        next = static_cast<int>(j);
        break;
      }
      if (runs[j].s1 - runs[j].s0 > kMaxGap) break;
    }
    const bool last = next < 0;
    const double far = last ? std::min(r.s1 - P.approach_margin - toe, path.length()) : r.s1 - P.approach_margin - toe;
    if (ri == 0) {
      // Standing on a tread (shorter than foot + step): no further station on it.
      double len0 = r.s1 - r.s0;
      const TorsoPose tm = path.at(0.5 * (r.s0 + r.s1));
      double a0, b0;
      if (lineRun(terrain.surfaces()[r.surface].ring, tm.position.head<2>(), Eigen::Vector2d(std::cos(tm.yaw), std::sin(tm.yaw)), 0.0, a0, b0)) {
        len0 = b0 - a0;
      }
      // ... unless it is no tread: a short mapped surface is also the strip of floor the camera
      // saw before the first riser (it never sees the floor under and behind the robot); taken
      // for a tread, it left the feet 0.48 m from tread 1. A strip with no surface at another
      // level behind the torso (within 0.5 m) where the feet can still move kMinShuffle along it
      // gets its stations. (A spiral's tread is deep enough at the outer sole to move 10 cm on:
      // treated as a walkway, the SS robot planned a shuffle on it and then the next tread with
      // the heel 9 cm over its nose.)
      bool tread_behind = false;
      {
        const TorsoPose t0 = path.at(0.0);
        const Eigen::Vector2d back(-std::cos(t0.yaw), -std::sin(t0.yaw));
        for (double c = 0.02; c <= 0.5 + 1e-9 && !tread_behind; c += 0.01) {
          const Eigen::Vector2d x = t0.position.head<2>() + c * back;
          const int k2 = terrain.surfaceAt(x);
          tread_behind = k2 >= 0 && std::abs(terrain.height(k2, x) - r.z) > P.level_tolerance;
        }
      }
      if (!last && len0 < foot.length + P.step_length && (far < kMinShuffle || tread_behind)) {
        s_prev = 0.0;
        continue;
      }
      walk(static_cast<int>(ri), 0.0, far, 0);
      s_prev = stations.empty() ? 0.0 : stations.back().s;
      continue;
    }
    int prev_run = -1;
    for (int j = static_cast<int>(ri) - 1; j >= 0; --j) {
      if (runs[j].surface >= 0) {
        prev_run = j;
        break;
      }
    }
    const double dz = r.z - runs[prev_run].z;
    const int slope = dz > P.level_tolerance ? 1 : (dz < -P.level_tolerance ? -1 : 0);
    // The surface's own extent along the path (the run may be cut short by the path's end).
    double len = r.s1 - r.s0;
    {
      const double mid = 0.5 * (r.s0 + r.s1);
      const TorsoPose tm = path.at(mid);
      double a, b;
      if (lineRun(terrain.surfaces()[r.surface].ring, tm.position.head<2>(), Eigen::Vector2d(std::cos(tm.yaw), std::sin(tm.yaw)), 0.0, a, b)) {
        len = b - a;
      }
    }
    if (len < foot.length + P.step_length) {
      stations.push_back({0.5 * (r.s0 + r.s1) - off, static_cast<int>(ri), StationKind::Tread, slope, 0.0, true});
    } else {
      const double entry = r.s0 + P.approach_margin + heel;
      stations.push_back({entry, static_cast<int>(ri), StationKind::Fixed, slope, 0.0});
      walk(static_cast<int>(ri), entry, far, 0);
    }
    s_prev = stations.back().s;
  }
  (void)s_prev;

  // Footholds from the generator take over the stations of their treads — on a straight path.
  // A turning stair's path (path_in, stairTorsoPath) already puts each stance pair where both
  // soles keep foot_clearance to the tread's outline, heading square to the tread; the
  // candidate's theta_rel (towards the nearest safe point of a wedge) is not that heading (suite
  // case 0, seed 100003: a 4 deg spiral's candidate turned the feet -17 deg against the path's
  // +6, and the toe went under the next nosing).
  if (footholds && path_in.empty() && std::abs(footholds->theta_rel) <= P.max_candidate_turn_deg * M_PI / 180.0 + 1e-12) {
    for (const auto* cand : {footholds->primary ? &*footholds->primary : nullptr, footholds->secondary ? &*footholds->secondary : nullptr}) {
      if (!cand) continue;
      // A candidate behind the torso and above the lower start sole is the surface just
      // stepped down from (the generator searches all around within g_range for a higher
      // surface: on the way down that is the landing or tread behind): not on the way, unused.
      if (Eigen::Vector2d(std::cos(start.yaw), std::sin(start.yaw)).dot(cand->position.head<2>() - start.position.head<2>()) < 0 &&
          cand->position.z() > std::min(feet[0].pos.z(), feet[1].pos.z()) + P.level_tolerance) {
        continue;
      }
      // A candidate on no surface along the path (a turning stair: the generator's nearest
      // point lies on a tread the path does not cross) is left unused: the path's own tread
      // stations place the feet, as beyond max_candidate_turn_deg.
      const int k = terrain.surfaceAt(cand->position.head<2>());
      for (Station& st : stations) {
        if (runs[st.run].surface != k || k < 0) continue;
        if (!st.on_tread) {
          // A walkway (floor, landing): its stations keep their spacing (a candidate centred
          // in a 1 m landing is out of reach from the tread below); candidates place treads.
          break;
        }
        // Project the candidate's ankle point onto the path (nearest sample).
        const Eigen::Vector2d ankle = cand->position.head<2>() - off * Eigen::Vector2d(std::cos(cand->yaw), std::sin(cand->yaw));
        double best = 1e300, sb = st.s;
        for (double q = runs[st.run].s0 - 0.3; q <= runs[st.run].s1 + 0.3; q += 0.001) {
          const double d = (path.at(q).position.head<2>() - ankle).squaredNorm();
          if (d < best) {
            best = d;
            sb = q;
          }
        }
        st.s = sb;
        st.kind = StationKind::Fixed;
        st.yaw_offset = footholds->theta_rel;
        break;
      }
    }
  }
  bool squaring_only = false;
  if (trailing) {
    // The stations the leading foot already stands on (its tread) or has passed are done.
    size_t skip = 0;
    while (skip < stations.size() && ((stations[skip].on_tread && runs[stations[skip].run].surface == lead_surface) ||
                                      stations[skip].s <= lead_s + 0.02)) {
      ++skip;
    }
    if (skip == stations.size() && skip > 0) {
      // The leading foot is on the last station (the top of the stairs): the trailing foot
      // squares up beside it, and that is the whole plan.
      squaring_only = true;
      --skip;
    }
    stations.erase(stations.begin(), stations.begin() + static_cast<long>(skip));
  }
  if (stations.empty()) return fail("no foothold along the torso path");

  // Footsteps.
  const double t_lift = roundToStep(P.t_lift, P.dt), t_land = roundToStep(P.t_land, P.dt);
  const double t_transfer = P.t_transfer > 0 ? roundToStep(P.t_transfer, P.dt) : 0.0;
  const double t_stance = P.t_stance > 0 ? roundToStep(P.t_stance, P.dt) : 0.0;
  ClearanceParams cp;
  cp.clearance = P.swing_clearance;
  cp.box_height = P.box_height;
  cp.min_lift = P.min_lift;
  cp.max_lift = P.max_lift;
  cp.max_horizontal_speed = P.max_swing_speed;
  const SwingClearanceSolver solver(cp, foot);
  double t = 0.0;
  TorsoPose torso_prev = start;

  auto place = [&](const Station& st, Side side, double shift, double pull, FootState& out, PlannedStep& ps) -> std::string {
    const Run& r = runs[st.run];
    const int k = r.surface;
    const TorsoPose tp = path.at(st.s);
    const Eigen::Vector3d q3 = footFromTorso(tp, side, P.y_b + shift, P.torso_height);  // p_f = p_t + R_z b_f
    const Eigen::Vector2d q = q3.head<2>();
    const double yaw = tp.yaw + st.yaw_offset;
    const Eigen::Vector2d d(std::cos(yaw), std::sin(yaw)), n(-d.y(), d.x());
    double a1, b1, a2, b2;
    const auto& ring = terrain.surfaces()[k].ring;
    if (!lineRun(ring, q + 0.5 * foot.width * n, d, off, a1, b1) || !lineRun(ring, q - 0.5 * foot.width * n, d, off, a2, b2)) {
      return std::string("no foothold for the ") + toString(side) + " foot on surface " + std::to_string(terrain.surfaces()[k].id) +
             " (the sole is off the polygon)";
    }
    const double a = std::max(a1, a2), b = std::min(b1, b2);
    double ta = 0.0;  // ankle along d from q
    // The unmapped crack behind the tread along the path (0: none): the strip under the edge of
    // the higher surface before it, where a descending tread's back is hidden by that edge.
    // Measured along both sole edges from the tread's back edge: unmapped or lower ground (the
    // floor seen through it), or the tread's own ragged back edge, up to a surface higher than
    // the tread, within kMaxGap.
    double crack = 0.0;
    if (st.slope < 0) {
      const double zt = terrain.height(k, q + 0.5 * (a + b) * d);
      double edge = -1e300;  // the higher surface's edge along d, the nearer of the two lines
      for (const auto& [o, ai] : {std::pair{Eigen::Vector2d(q + 0.5 * foot.width * n), a1}, std::pair{Eigen::Vector2d(q - 0.5 * foot.width * n), a2}}) {
        double e = std::numeric_limits<double>::quiet_NaN();
        for (double c = 0.002; c <= kMaxGap + 1e-9; c += 0.002) {
          const Eigen::Vector2d x = o + (ai - c) * d;
          const int k2 = terrain.surfaceAt(x);
          if (k2 < 0 || terrain.height(k2, x) < zt - P.level_tolerance) continue;  // the crack
          // The tread itself again: its mapped back edge is ragged (a notch the sole line ran
          // into, with a sliver of the tread behind it); the crack and the edge are further back.
          if (k2 == k) continue;
          if (terrain.height(k2, x) > zt + P.level_tolerance) e = ai - c;  // the higher surface
          break;
        }
        edge = std::isnan(e) || std::isnan(edge) ? std::numeric_limits<double>::quiet_NaN() : std::max(edge, e);
      }
      if (!std::isnan(edge)) crack = std::max(0.0, a - edge);
    }
    // Stepping down onto a tread shorter than the sole (+ margins): the heel tread_margin inside
    // the tread's back edge, the toe over its front edge. Where that overhangs the toe beyond
    // max_toe_overhang and a crack lies behind the tread, the sole moves back by the excess: into
    // the heel's margin, then with the heel over the crack (at most max_heel_overhang, the heel
    // edge tread_margin short of the higher surface's edge). Without a crack the heel keeps its
    // margin to the riser. Beyond that the toe limit refuses the tread.
    // Descending onto a tread: the heel riser_heel_margin inside its back edge (the riser behind,
    // which a heel landing short would touch), the toe over the front edge for it by at most
    // half of max_toe_overhang (the other half is the landing error's, above the judge's 75%
    // support); never less than tread_margin.
    auto heelRoom = [&](double t, double a0, double b0) {
      const double room = std::min(a0 + P.riser_heel_margin + heel, b0 + 0.5 * P.max_toe_overhang - toe);
      return std::max(t, std::max(a0 + P.tread_margin + heel, room));
    };
    auto descentAnkle = [&](double a0, double b0) {
      double t0 = heelRoom(a0 + P.tread_margin + heel, a0, b0);
      const double excess = t0 + toe - b0 - P.max_toe_overhang;
      if (excess > 0 && crack > 0) {
        // The heel edge stays tread_margin from the higher surface's edge (crack is measured
        // in 2 mm samples: up to 2 mm long).
        t0 -= std::clamp(std::min({excess, crack - 0.002, P.tread_margin + P.max_heel_overhang}), 0.0, 1.0);
      }
      return t0;
    };
    if (st.kind == StationKind::Tread) {
      if (b - a >= foot.length + 2 * P.tread_margin) {
        ta = 0.5 * (a + b) - off;
        if (st.slope < 0) ta = heelRoom(ta, a, b);
      } else if (st.slope > 0) {
        ta = b - P.tread_margin - toe;
      } else if (st.slope < 0) {
        ta = descentAnkle(a, b);
      } else {
        return fmt("surface too short for the foot (%.3f m < %.3f m)", b - a, foot.length + 2 * P.tread_margin);
      }
    } else if (st.on_tread) {
      // A tread's station taken over by a foothold candidate (p*, p**): the candidate's place,
      // but kept tread_margin inside the tread's edges along both sole edges (the candidate was
      // found on the raw map; the visible top may be shorter), else the short-tread rule.
      const double m = P.tread_margin;
      if (b - a >= foot.length + 2 * m) {
        ta = std::clamp(ta, a + heel + m, b - toe - m);
        if (st.slope < 0) ta = heelRoom(ta, a, b);
      } else if (st.slope > 0) {
        ta = b - m - toe;
      } else if (st.slope < 0) {
        ta = descentAnkle(a, b);
      } else {
        ta = 0.5 * (a + b) - off;
      }
    } else if (ta - heel < a || ta + toe > b) {
      // A fixed station (walkway entry/stop, a foothold) sits on the path's centre line; the
      // surface's edge under the sole's own edges differs from the centre line's (an outline
      // not square to the path, a station shifted sideways for overlap, the map's edge error).
      // Slide the sole along its heading back onto the surface, keeping up to approach_margin
      // to both edges, when the surface is long enough for the sole.
      if (b - a >= foot.length) {
        const double m = std::min(P.approach_margin, 0.5 * (b - a - foot.length));
        ta = std::clamp(ta, a + heel + m, b - toe - m);
      }
    }
    // A walkway station with a higher surface just past its far edge (the first tread, mapped
    // from its nose): the toe walkway_riser_margin short of that edge along both sole edges —
    // the nose overhangs the walkway, and a toe under it lands on it. Where the surface is too
    // short for that (a deep spiral tread walked as a walkway), the heel stays on its near edge
    // and the toe keeps what is left (with the full 4 cm the heel hung 9 cm over the spiral's
    // nose below and the `spiral` SS climb stopped).
    if (!st.on_tread && st.kind != StationKind::Tread) {
      bool higher_ahead = false;
      for (const auto& [o, bi] : {std::pair{Eigen::Vector2d(q + 0.5 * foot.width * n), b1}, std::pair{Eigen::Vector2d(q - 0.5 * foot.width * n), b2}}) {
        for (double c = 0.005; c <= 0.06 + 1e-9 && !higher_ahead; c += 0.005) {
          const Eigen::Vector2d x = o + (bi + c) * d;
          const int k2 = terrain.surfaceAt(x);
          higher_ahead = k2 >= 0 && k2 != k && terrain.height(k2, x) > terrain.height(k, x) + P.level_tolerance;
        }
      }
      if (higher_ahead && ta + toe > b - P.walkway_riser_margin) ta = std::max(b - P.walkway_riser_margin - toe, std::min(ta, a + heel));
      // ... and the heel as far from a higher surface behind it (the last tread of a descent,
      // whose nose overhangs the floor; the floor's mapped outline can reach under that tread,
      // where the camera saw it before, so the floor's own edge does not keep the heel off it):
      // the heel walkway_nose_margin ahead of the farthest higher-surface point behind the ankle
      // along both sole edges, the toe keeping approach_margin to the far edge. (Suite n200 seed 1
      // cases 90, 147, 188: at approach_margin from the floor's mapped edge, 8 mm past the true
      // nose, the heel landed on the nose: 0% of the sole on the floor.)
      double heel_min = -1e300;
      for (const Eigen::Vector2d& o : {Eigen::Vector2d(q + 0.5 * foot.width * n), Eigen::Vector2d(q - 0.5 * foot.width * n)}) {
        for (double c = ta; c >= ta - heel - P.walkway_nose_margin - 1e-9; c -= 0.005) {
          const Eigen::Vector2d x = o + c * d;
          const int k2 = terrain.surfaceAt(x);
          if (k2 >= 0 && k2 != k && terrain.height(k2, x) > terrain.height(k, x) + P.level_tolerance) {
            heel_min = std::max(heel_min, c + P.walkway_nose_margin);
            break;
          }
        }
      }
      if (ta - heel < heel_min) ta = std::max(ta, std::min(heel_min + heel, b - P.approach_margin - toe));
    }
    // Ascending a tread: the toe kept riser_toe_margin short of the far edge (the next riser),
    // the sole moving back towards the near edge, its heel over that edge by at most
    // max_heel_overhang (past that the toe keeps what is left).
    if (st.slope > 0 && (st.kind == StationKind::Tread || st.on_tread)) {
      const double toe_room = std::max(P.tread_margin, P.riser_toe_margin);
      if (ta + toe > b - toe_room) ta = std::max(b - toe_room - toe, std::min(ta, a + heel - P.max_heel_overhang));
      // Too short even so: the toe tread_margin inside, and the heel limit below says by how much.
      if (ta + toe > b - P.tread_margin) ta = b - P.tread_margin - toe;
    }
    // Pulled back towards the near edge (a step up that came out too long or out of reach from
    // the stance foot): by at most `pull`, never past the heel's tread_margin — the toe only
    // gains room to the riser.
    if (pull > 0.0 && st.slope > 0 && (st.kind == StationKind::Tread || st.on_tread)) ta = std::min(ta, std::max(ta - pull, a + heel + P.tread_margin));
    ps.toe_overhang = std::max(0.0, ta + toe - b);
    ps.heel_overhang = std::max(0.0, a - (ta - heel));
    // The limit that applies: the overhang allowance on a short tread, ~0 (1 mm) elsewhere
    // (a walkway station, or the edge the slope does not allow to overhang).
    // (A tread's station taken over by a foothold candidate is still a tread: its limits hold.)
    const double heel_limit =
        st.on_tread && (st.slope > 0 || crack > 0) ? (st.slope > 0 ? P.max_heel_overhang : std::clamp(crack - P.tread_margin, 1e-3, P.max_heel_overhang))
                                                   : 1e-3;
    const double toe_limit = st.on_tread && st.slope < 0 ? P.max_toe_overhang : 1e-3;
    const char* where = st.on_tread ? "tread" : "walkway";
    if (ps.heel_overhang > heel_limit + 1e-9) {
      return std::string(where) + fmt(" too short: heel overhang %.3f m > %.3f m", ps.heel_overhang, heel_limit);
    }
    if (ps.toe_overhang > toe_limit + 1e-9) {
      return std::string(where) + fmt(" too short: toe overhang %.3f m > %.3f m", ps.toe_overhang, toe_limit);
    }
    const Eigen::Vector2d ankle = q + ta * d;
    const RotatingRectangle rect = footprint(foot, ankle, yaw);
    const int top = terrain.surfaceAt(rect.centre);
    if (top != k) return "foothold on surface " + std::to_string(terrain.surfaces()[k].id) + " is covered by another surface";
    out.pos = Eigen::Vector3d(ankle.x(), ankle.y(), terrain.height(k, rect.centre));
    out.yaw = yaw;
    ps.footstep.tread_id = terrain.surfaces()[k].id;
    return {};
  };

  // One attempt at a step to the station: placement, reach, swing. `pull` moves an ascending
  // tread's sole back towards its near edge (see place()).
  auto attempt = [&](const Station& st, Side side, double pull) -> std::string {
    PlannedStep ps;
    ps.index = static_cast<int>(plan.steps.size());
    FootState& sw = feet[static_cast<int>(side)];
    const FootState& stance = feet[static_cast<int>(other(side))];
    FootState target;
    // Placement with the torso-path adjustment for overlapping rectangles.
    bool placed = false;
    for (double shift = 0.0; shift <= P.max_overlap_shift + 1e-9; shift += 0.01) {
      PlannedStep trial = ps;
      const std::string why = place(st, side, shift, pull, target, trial);
      if (!why.empty()) return why;
      const RotatingRectangle a = footprint(foot, target.pos.head<2>(), target.yaw);
      const RotatingRectangle b = footprint(foot, stance.pos.head<2>(), stance.yaw);
      // The same sideways adjustment widens a step that comes out narrower than
      // min_step_width in the stance foot's frame (the inner foot of a turn, a staggered stance).
      const double width = std::abs((rotZ(stance.yaw).transpose() * (target.pos - stance.pos)).y());
      if (!rectanglesOverlap(a, b) && (width >= P.min_step_width - 1e-9 || shift + 0.01 > P.max_overlap_shift + 1e-9)) {
        ps = trial;
        ps.lateral_shift = shift;
        placed = true;
        break;
      }
    }
    if (!placed) return fmt("feet overlap even with the torso path shifted %.2f m sideways", P.max_overlap_shift, 0.0);
    // Reach.
    const double dz = target.pos.z() - stance.pos.z();
    ps.step_height = dz;
    if (dz > P.max_step_up + 1e-9) return fmt("step too high (%.2f m > %.2f m)", dz, P.max_step_up);
    if (-dz > P.max_step_down + 1e-9) return fmt("step too deep (%.2f m > %.2f m)", -dz, P.max_step_down);
    const Eigen::Vector3d rel = rotZ(stance.yaw).transpose() * (target.pos - stance.pos);
    ps.step_length = rel.x();
    ps.step_width = std::abs(rel.y());
    if (std::abs(rel.x()) > P.max_step_length + 1e-9) return fmt("step too long (%.2f m > %.2f m)", std::abs(rel.x()), P.max_step_length);
    if (ps.step_width > P.max_step_width + 1e-9) return fmt("step too wide (%.2f m > %.2f m)", ps.step_width, P.max_step_width);
    if (ps.step_width < P.min_step_width - 1e-9) return fmt("step too narrow (%.2f m < %.2f m)", ps.step_width, P.min_step_width);
    TorsoPose torso;
    torso.position.head<2>() = 0.5 * (target.pos.head<2>() + stance.pos.head<2>());
    torso.position.z() = std::min(target.pos.z(), stance.pos.z()) + P.torso_height;
    torso.yaw = meanYaw(target.yaw, stance.yaw);
    const double reach = robot_.thigh + robot_.shank - P.reach_margin;
    for (Side s2 : {Side::Left, Side::Right}) {
      const Eigen::Vector3d hip = torso.position + rotZ(torso.yaw) * robot_.hipInBase(s2);
      const Eigen::Vector3d sole = s2 == side ? target.pos : stance.pos;
      const double dl = (hip - (sole + Eigen::Vector3d(0, 0, foot.sole_height))).norm();
      if (dl > reach + 1e-9) return std::string(toString(s2)) + fmt(" foot out of leg reach (hip to ankle %.3f m > %.3f m)", dl, reach);
    }
    // Swing.
    ps.descending = target.pos.z() < sw.pos.z() - P.level_tolerance;
    ps.request.start = sw.pos;
    ps.request.end = target.pos;
    ps.request.yaw_start = sw.yaw;
    ps.request.yaw_end = target.yaw;
    ps.request.t_lift = t_lift;
    ps.request.t_land = ps.descending ? roundToStep(P.t_land * P.descend_land_factor, P.dt) : t_land;
    ps.swing = solver.solve(terrain, ps.request);
    if (!ps.swing.ok) return ps.swing.reason;
    const double T = ps.request.t_lift + ps.request.t_land;
    const double t_step = (1.0 - ps.swing.rho) * T;
    ps.max_speed_bound =
        std::hypot(kSwingPeakSpeedRatio * (target.pos - sw.pos).head<2>().norm() / t_step, ps.swing.profile.maxVerticalSpeed());
    ps.start = sw.pos;
    ps.yaw_start = sw.yaw;
    ps.footstep.side = side;
    ps.footstep.position = target.pos;
    ps.footstep.yaw = target.yaw;
    ps.footstep.t_liftoff = t;
    ps.footstep.t_touchdown = t + T;
    ps.t_transfer = t_transfer;
    ps.torso = torso;
    t += T + t_transfer;
    sw = target;
    torso_prev = torso;
    plan.steps.push_back(ps);
    return {};
  };

  // A step up whose sole, centred on the tread, lands too far ahead of the stance foot (a
  // deep tread, a wedge's outer side, the stance sole at the back of its tread) or out of leg
  // reach: the sole moves back along the tread, 1 cm at a time, up to max_tread_pull. (Suite
  // n200 seed 1 cases 60, 62, 149, 17, 161: spiral SS climbs stopped with the step 0-6 cm too
  // long or the legs 1-3 mm out of reach on treads with room behind the sole.)
  // The second foot of a DS pair starts from the first one's pull (the pair stays side by side).
  double pair_pull = 0.0;
  auto step = [&](const Station& st, Side side, double pull0 = 0.0) -> std::string {
    const bool can_pull = st.slope > 0 && (st.kind == StationKind::Tread || st.on_tread);
    double pull = can_pull ? std::min(pull0, P.max_tread_pull) : 0.0;
    std::string why = attempt(st, side, pull);
    if (!why.empty() && pull > 0.0) why = attempt(st, side, pull = 0.0);
    while (!why.empty() && can_pull && pull + 0.01 <= P.max_tread_pull + 1e-9) {
      if (why.rfind("step too long", 0) != 0 && why.find("out of leg reach") == std::string::npos) break;
      pull += 0.01;
      why = attempt(st, side, pull);
    }
    pair_pull = why.empty() && can_pull ? pull : 0.0;
    return why;
  };

  auto stepOrFail = [&](const Station& st, Side side, double pull0 = 0.0) -> std::string {
    const std::string why = step(st, side, pull0);
    if (why.empty()) return why;
    return why + " at step " + std::to_string(plan.steps.size() + 1) + " (" + toString(side) + " foot)";
  };

  // Both soles already where a station puts them (within 1.5 cm and 2 deg): the station is done.
  // A plan ending on a walkway's last station, replanned from there, gets that station again when
  // the sole is slid back onto the surface's edge (suite case 20, seed 100023: the DS robot
  // replanned after every stance and stepped in place on the landing for 80 steps).
  auto soleThere = [&](const Station& st, Side side) {
    FootState tgt;
    PlannedStep tmp;
    if (!place(st, side, 0.0, 0.0, tgt, tmp).empty()) return false;
    const FootState& now = feet[static_cast<int>(side)];
    return (tgt.pos.head<2>() - now.pos.head<2>()).norm() <= 0.015 && std::abs(tgt.pos.z() - now.pos.z()) <= P.level_tolerance &&
           std::abs(wrapAngle(tgt.yaw - now.yaw)) <= 2.0 * M_PI / 180.0;
  };
  auto alreadyThere = [&](const Station& st) { return soleThere(st, Side::Left) && soleThere(st, Side::Right); };
  TorsoPose station_prev = origin;
  Side last_side = Side::Left;
  bool first = true;
  for (size_t j = 0; j < stations.size() && static_cast<int>(plan.steps.size()) < max_steps; ++j) {
    const Station& st = stations[j];
    const TorsoPose tp = path.at(st.s);
    if (first && j + 1 < stations.size() && alreadyThere(st)) {
      station_prev = tp;
      continue;
    }
    if (P.gait == "DS") {
      const Side lead = first && trailing ? *trailing : swingLeg(station_prev, tp);
      std::string why = stepOrFail(st, lead);
      if (!why.empty()) return fail(why);
      if (static_cast<int>(plan.steps.size()) < max_steps && !squaring_only) {
        why = stepOrFail(st, other(lead), pair_pull);
        if (!why.empty()) return fail(why);
        plan.steps.back().t_transfer += t_stance;
        t += t_stance;
      }
    } else {
      Side side = first ? (trailing ? *trailing : swingLeg(station_prev, tp)) : other(last_side);
      // The first step never swings a sole to where it already stands: only the first step of
      // an SS plan is executed before the replan, so that step in place was all the robot did,
      // again and again (suite seed 2 case 31: on a landing's far end, the left sole 1.5-3.6 cm
      // beside its station, the right one on it; the right foot stepped in place 66 times).
      if (first && !trailing && soleThere(st, side) && !soleThere(st, other(side))) side = other(side);
      const std::string why = stepOrFail(st, side);
      if (!why.empty()) return fail(why);
      last_side = side;
      if (j + 1 == stations.size() && static_cast<int>(plan.steps.size()) < max_steps && !squaring_only) {
        const std::string why2 = stepOrFail(st, other(side));  // square the feet at the end
        if (!why2.empty()) return fail(why2);
      }
    }
    first = false;
    station_prev = tp;
  }
  plan.duration = t;
  plan.ok = true;
  plan.trajectory = sampleTrajectory(plan, P.dt);
  return plan;
}

std::vector<TrajectorySample> sampleTrajectory(const Plan& plan, double dt) {
  std::vector<TrajectorySample> out;
  if (!(dt > 0)) return out;
  FootState feet[2];
  feet[0] = {plan.start_left, plan.start_left_yaw};
  feet[1] = {plan.start_right, plan.start_right_yaw};
  TorsoPose torso = plan.start_torso;
  const long N = std::lround(plan.duration / dt);
  out.reserve(N + 1);
  size_t k = 0;
  for (long i = 0; i <= N; ++i) {
    const double t = i * dt;
    // Complete the steps that are over.
    while (k < plan.steps.size() && t >= plan.steps[k].footstep.t_touchdown + plan.steps[k].t_transfer - 1e-9) {
      const PlannedStep& s = plan.steps[k];
      feet[static_cast<int>(s.footstep.side)] = {s.footstep.position, s.footstep.yaw};
      torso = s.torso;
      ++k;
    }
    TrajectorySample smp;
    smp.t = t;
    FootState f[2] = {feet[0], feet[1]};
    TorsoPose tp = torso;
    smp.phase = 2;
    if (k < plan.steps.size() && t > plan.steps[k].footstep.t_liftoff - 1e-9) {
      const PlannedStep& s = plan.steps[k];
      const double ts = t - s.footstep.t_liftoff;
      const int si = static_cast<int>(s.footstep.side);
      if (t < s.footstep.t_touchdown - 1e-9) {
        smp.phase = si;
        f[si] = {swingPosition(s.request, s.swing, ts), swingYaw(s.request, s.swing, ts)};
      } else {
        f[si] = {s.footstep.position, s.footstep.yaw};
      }
      const double span = s.footstep.t_touchdown + s.t_transfer - s.footstep.t_liftoff;
      const double a = std::clamp(ts / span, 0.0, 1.0);
      tp.position = torso.position + a * (s.torso.position - torso.position);
      tp.yaw = torso.yaw + a * std::remainder(s.torso.yaw - torso.yaw, 2 * M_PI);
    }
    smp.left = f[0].pos;
    smp.left_yaw = f[0].yaw;
    smp.right = f[1].pos;
    smp.right_yaw = f[1].yaw;
    smp.torso = tp;
    out.push_back(smp);
  }
  return out;
}

}  // namespace polygmap::planning
