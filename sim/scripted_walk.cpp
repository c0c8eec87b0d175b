#include "sim/scripted_walk.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "polygmap/core/error.hpp"

namespace polygmap::sim {
namespace {

constexpr double kStand = 1.0;           // standing still at the start and the end, s
constexpr double kSwayRoll = 0.02;       // base roll toward the stance foot at mid-swing, rad
constexpr double kMaxTurnPerStep = 0.4;  // heading change per flat step, rad
constexpr double kLiftEnd = 0.3;         // swing phases: lift [0, 0.3], move [0.3, 0.7], lower [0.7, 1]
constexpr double kLowerStart = 0.7;
constexpr double kCheckDt = 0.005;       // reachability check grid, s

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
Vec2 rot90(const Vec2& d) { return {-d.y(), d.x()}; }
Vec2 rotate(const Vec2& d, double a) { return {std::cos(a) * d.x() - std::sin(a) * d.y(), std::sin(a) * d.x() + std::cos(a) * d.y()}; }
double heading(const Vec2& d) { return std::atan2(d.y(), d.x()); }
double sideSign(Side s) { return s == Side::Left ? 1.0 : -1.0; }

std::vector<Vec2> outline(const Surface& s) {
  std::vector<Vec2> out;
  for (const auto& v : s.polygon.vertices) out.emplace_back(v.x(), v.y());
  return out;
}

Vec2 centroid(const std::vector<Vec2>& poly) {
  double a2 = 0;
  Vec2 c = Vec2::Zero(), mean = Vec2::Zero();
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec2& p = poly[i];
    const Vec2& q = poly[(i + 1) % poly.size()];
    const double w = cross2(p, q);
    a2 += w;
    c += w * (p + q);
    mean += p;
  }
  if (std::abs(a2) < 1e-12) return mean / static_cast<double>(poly.size());
  return c / (3.0 * a2);
}

/// Smallest width of a convex polygon (over its edge normals).
double minWidth(const std::vector<Vec2>& poly) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec2 e = poly[(i + 1) % poly.size()] - poly[i];
    if (e.norm() < 1e-9) continue;
    const Vec2 n = rot90(e).normalized();
    double lo = 1e300, hi = -1e300;
    for (const auto& p : poly) {
      lo = std::min(lo, n.dot(p));
      hi = std::max(hi, n.dot(p));
    }
    best = std::min(best, hi - lo);
  }
  return best;
}

bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

bool isTread(const Surface& s, double foot_length) {
  if (startsWith(s.name, "tread") || startsWith(s.name, "down")) return true;
  if (startsWith(s.name, "floor") || startsWith(s.name, "landing")) return false;
  return minWidth(outline(s)) < 2.0 * foot_length;
}

/// The parameter interval [lo, hi] of the line p + s d inside the polygon: the inside interval
/// that contains s_ref, else the nearest one. False when the line misses the polygon.
bool chord(const std::vector<Vec2>& poly, const Vec2& p, const Vec2& d, double s_ref, double& lo, double& hi) {
  std::vector<double> s;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i], e = poly[(i + 1) % poly.size()] - a;
    const double den = cross2(d, e);
    if (std::abs(den) < 1e-15) continue;
    const double u = cross2(a - p, d) / den;
    if (u < 0.0 || u >= 1.0) continue;
    s.push_back(cross2(a - p, e) / den);
  }
  std::sort(s.begin(), s.end());
  double best = std::numeric_limits<double>::infinity();
  bool found = false;
  for (size_t i = 0; i + 1 < s.size(); i += 2) {
    const double dist = s_ref < s[i] ? s[i] - s_ref : (s_ref > s[i + 1] ? s_ref - s[i + 1] : 0.0);
    if (dist < best) {
      best = dist;
      lo = s[i];
      hi = s[i + 1];
      found = true;
    }
  }
  return found;
}

/// One tread as the planner sees it: heading d, and per side the lateral foot line
/// origin + s d with the interval [lo, hi] of s where the whole sole width is on the tread.
struct TreadPlan {
  const Surface* surface = nullptr;
  Vec2 c, d;
  std::array<Vec2, 2> line;
  std::array<double, 2> lo{0, 0}, hi{0, 0};
};

}  // namespace

ScriptedWalk::ScriptedWalk(const std::vector<Surface>& surfaces, const std::vector<int>& route, const Pose& start,
                           const WalkParams& params, const HumanoidDimensions& dims)
    : params_(params), dims_(dims), kin_(dims) {
  if (params_.gait != "DS" && params_.gait != "SS")
    throw InputError("scripted walk: gait must be DS or SS, got '" + params_.gait + "'");
  if (!start.isFinite()) throw InputError("scripted walk: start pose is not finite");
  planFootsteps(surfaces, route, start);
  buildTrajectories();
  checkReachable();
}

void ScriptedWalk::planFootsteps(const std::vector<Surface>& surfaces, const std::vector<int>& route, const Pose& start) {
  if (route.empty()) throw InputError("scripted walk: the scene's route is empty");
  std::map<int, const Surface*> by_id;
  for (const auto& s : surfaces) by_id[s.id] = &s;
  std::vector<const Surface*> path;
  for (int id : route) {
    const auto it = by_id.find(id);
    if (it == by_id.end()) throw InputError("scripted walk: route names surface " + std::to_string(id) + ", which the scene lacks");
    const std::string why = it->second->polygon.validate();
    if (!why.empty() || !std::isfinite(it->second->height))
      throw InputError("scripted walk: surface " + std::to_string(id) + " ('" + it->second->name + "') is unusable: " +
                       (why.empty() ? std::string("height is not finite") : why));
    path.push_back(it->second);
  }
  const FootGeometry& foot = dims_.foot;
  const double half_hip = 0.5 * dims_.hip_spacing, half_w = 0.5 * foot.width;
  const double toe = foot.ankle_to_toe, heel = foot.ankleToHeel();

  // Initial stance: side by side about the start pose on the first surface.
  const double yaw0 = start.yaw();
  const Vec2 p0 = start.translation.head<2>(), n0 = rot90(Vec2(std::cos(yaw0), std::sin(yaw0)));
  for (Side s : {Side::Left, Side::Right}) {
    const int i = static_cast<int>(s);
    const Vec2 p = p0 + sideSign(s) * half_hip * n0;
    initial_.position[i] = Vec3(p.x(), p.y(), path[0]->height);
    initial_.yaw[i] = yaw0;
    initial_.surface[i] = path[0]->id;
  }
  Stance cur = initial_;
  Side next = Side::Left;

  auto step = [&](Side s, const Vec3& pos, double yaw, int surface) {
    Footstep f;
    f.side = s;
    f.position = pos;
    f.yaw = wrapAngle(yaw);
    f.tread_id = surface;
    steps_.push_back(f);
    const int i = static_cast<int>(s);
    cur.position[i] = pos;
    cur.yaw[i] = f.yaw;
    cur.surface[i] = surface;
    next = other(s);
  };
  // Alternating flat steps from `cur` to `target` (linear in position, heading interpolated).
  auto flatWalk = [&](const Stance& target) {
    double disp = 0, turn = 0;
    for (int i = 0; i < 2; ++i) {
      disp = std::max(disp, (target.position[i] - cur.position[i]).norm());
      turn = std::max(turn, std::abs(wrapAngle(target.yaw[i] - cur.yaw[i])));
    }
    if (disp < 1e-9 && turn < 1e-9) return;
    const int m = std::max({1, static_cast<int>(std::ceil(2.0 * disp / params_.max_flat_step - 1e-9)),
                            static_cast<int>(std::ceil(2.0 * turn / kMaxTurnPerStep - 1e-9))});
    const Stance from = cur;
    for (int k = 1; k <= m + 1; ++k) {
      const double f = std::min(1.0, static_cast<double>(k) / m);
      const int i = static_cast<int>(next);
      const Vec3 pos = from.position[i] + f * (target.position[i] - from.position[i]);
      step(next, pos, from.yaw[i] + f * wrapAngle(target.yaw[i] - from.yaw[i]), target.surface[i]);
    }
  };
  // Per side, the interval of the sole origin along d where the whole sole width lies on the
  // tread, for the foot lines offset +-hip/2 about c + delta n. False when a line misses it.
  auto intervals = [&](const std::vector<Vec2>& poly, const Vec2& c, const Vec2& d, double delta, TreadPlan& t) {
    const Vec2 n = rot90(d);
    for (Side side : {Side::Left, Side::Right}) {
      const int i = static_cast<int>(side);
      t.line[i] = c + (delta + sideSign(side) * half_hip) * n;
      double lo = -1e300, hi = 1e300;
      for (double off : {-half_w, 0.0, half_w}) {
        double l, h;
        if (!chord(poly, t.line[i] + off * n, d, 0.0, l, h)) return false;
        lo = std::max(lo, l);
        hi = std::min(hi, h);
      }
      // Sole origin range: the heel behind, the toe ahead of it.
      t.lo[i] = lo;
      t.hi[i] = hi;
    }
    return true;
  };
  auto planTread = [&](const Surface* s, const Vec2& c, const Vec2& d) {
    // The feet straddle the centroid line when both fit there with tread_margin to spare
    // front and back; otherwise (the inner foot on a spiral) the pair shifts sideways to the
    // nearest offset that gives that margin, or else the best margin found.
    const auto poly = outline(*s);
    const double want = 2.0 * params_.tread_margin;
    TreadPlan best;
    double best_margin = -std::numeric_limits<double>::infinity();
    for (int j = 0; j <= 200; ++j) {
      const double delta = (j % 2 ? 1.0 : -1.0) * 0.005 * ((j + 1) / 2);
      TreadPlan t;
      t.surface = s;
      t.c = c;
      t.d = d;
      if (!intervals(poly, c, d, delta, t)) continue;
      const double margin = std::min(t.hi[0] - t.lo[0], t.hi[1] - t.lo[1]) - foot.length;
      if (margin > best_margin + 1e-9) {
        best = t;
        best_margin = margin;
      }
      if (margin >= want - 1e-9) return t;
    }
    if (!best.surface) throw InputError("scripted walk: the feet do not fit on tread '" + s->name + "'");
    return best;
  };
  auto treadFoot = [&](const TreadPlan& t, Side side) {
    const int i = static_cast<int>(side);
    const double s = 0.5 * (t.lo[i] + t.hi[i]) - 0.5 * (toe - heel);  // sole centred in the depth
    const Vec2 p = t.line[i] + s * t.d;
    return Vec3(p.x(), p.y(), t.surface->height);
  };
  auto stanceAt = [&](const TreadPlan& t, bool before, const Surface* area) {
    Stance st;
    for (Side side : {Side::Left, Side::Right}) {
      const int i = static_cast<int>(side);
      const double s = before ? t.lo[i] - params_.tread_margin - toe : t.hi[i] + params_.tread_margin + heel;
      const Vec2 p = t.line[i] + s * t.d;
      st.position[i] = Vec3(p.x(), p.y(), area->height);
      st.yaw[i] = heading(t.d);
      st.surface[i] = area->id;
    }
    return st;
  };

  std::vector<TreadPlan> last_flight;
  size_t k = 1;
  while (k < path.size()) {
    if (isTread(*path[k], foot.length)) {
      // A flight: the maximal run of treads from k.
      size_t e = k;
      while (e < path.size() && isTread(*path[e], foot.length)) ++e;
      const size_t n = e - k;
      std::vector<Vec2> c(n);
      for (size_t j = 0; j < n; ++j) c[j] = centroid(outline(*path[k + j]));
      std::vector<Vec2> d(n);
      if (n == 1) {
        const Vec2 from = 0.5 * (cur.position[0] + cur.position[1]).head<2>();
        d[0] = (c[0] - from).norm() > 1e-9 ? Vec2((c[0] - from).normalized()) : Vec2(std::cos(cur.yaw[0]), std::sin(cur.yaw[0]));
      } else {
        for (size_t j = 1; j + 1 < n; ++j) d[j] = (c[j + 1] - c[j - 1]).normalized();
        const Vec2 first = (c[1] - c[0]).normalized(), last = (c[n - 1] - c[n - 2]).normalized();
        if (n >= 3) {
          // On a circular flight the end chord is turned by half a step from the tangent.
          const Vec2 second = (c[2] - c[1]).normalized(), before_last = (c[n - 2] - c[n - 3]).normalized();
          d[0] = rotate(first, -0.5 * std::atan2(cross2(first, second), first.dot(second)));
          d[n - 1] = rotate(last, 0.5 * std::atan2(cross2(before_last, last), before_last.dot(last)));
        } else {
          d[0] = first;
          d[n - 1] = last;
        }
      }
      std::vector<TreadPlan> flight;
      for (size_t j = 0; j < n; ++j) flight.push_back(planTread(path[k + j], c[j], d[j]));
      // Stop before the first tread on the area we stand on.
      const Surface* area = by_id.at(cur.surface[static_cast<int>(next)]);
      flatWalk(stanceAt(flight.front(), true, area));
      for (const auto& t : flight) {
        step(next, treadFoot(t, next), heading(t.d), t.surface->id);
        if (params_.gait == "DS") step(next, treadFoot(t, next), heading(t.d), t.surface->id);
      }
      last_flight = std::move(flight);
      k = e;
    } else {
      const Surface* area = path[k];
      if (!last_flight.empty()) {
        // Off the flight onto the area: both feet side by side past the last tread.
        const Stance st = stanceAt(last_flight.back(), false, area);
        for (int j = 0; j < 2; ++j) step(next, st.position[static_cast<int>(next)], st.yaw[static_cast<int>(next)], area->id);
        last_flight.clear();
      } else {
        // Two flat areas in a row: walk to the middle of the new one.
        const Vec2 c = centroid(outline(*area));
        const double yaw = cur.yaw[0] + 0.5 * wrapAngle(cur.yaw[1] - cur.yaw[0]);
        Stance st;
        for (Side side : {Side::Left, Side::Right}) {
          const int i = static_cast<int>(side);
          const Vec2 p = c + sideSign(side) * half_hip * rot90(Vec2(std::cos(yaw), std::sin(yaw)));
          st.position[i] = Vec3(p.x(), p.y(), area->height);
          st.yaw[i] = yaw;
          st.surface[i] = area->id;
        }
        flatWalk(st);
      }
      ++k;
    }
  }
  // A route that ends on a tread: bring the trailing foot up beside the leading one.
  if (!steps_.empty() && params_.gait == "SS" && !last_flight.empty()) {
    const auto& t = last_flight.back();
    step(next, treadFoot(t, next), heading(t.d), t.surface->id);
  }
}

void ScriptedWalk::buildTrajectories() {
  const double T_ds = params_.double_support, T_ss = params_.step_duration;
  for (int i = 0; i < 2; ++i) initial_pos_[i] = initial_.position[i];
  std::array<Vec3, 2> pos = initial_.position;
  std::array<double, 2> yaw = initial_.yaw;

  std::vector<double> kt, rt;  // knot times: base position / yaw, and base roll
  std::vector<Eigen::Matrix<double, 3, 1>> kp;
  std::vector<Eigen::Matrix<double, 1, 1>> ky, rv;
  double yaw_prev = yaw[0] + 0.5 * wrapAngle(yaw[1] - yaw[0]);
  auto knot = [&](double t) {
    const Vec3 mid = 0.5 * (pos[0] + pos[1]);
    kt.push_back(t);
    kp.push_back(Vec3(mid.x(), mid.y(), mid.z() + params_.base_height));
    const double y = yaw[0] + 0.5 * wrapAngle(yaw[1] - yaw[0]);
    yaw_prev += wrapAngle(y - yaw_prev);  // unwrapped
    ky.push_back(Eigen::Matrix<double, 1, 1>(yaw_prev));
    rt.push_back(t);
    rv.push_back(Eigen::Matrix<double, 1, 1>(0.0));
  };
  // Rest at the start: two equal knots.
  knot(0.0);
  double t = kStand;
  knot(t + 0.5 * T_ds + (T_ds > 0 ? 0.0 : 1e-3));
  for (auto& f : steps_) {
    const int i = static_cast<int>(f.side);
    f.t_liftoff = t + T_ds;
    f.t_touchdown = f.t_liftoff + T_ss;
    SwingPlan sp;
    sp.step = f;
    sp.from = pos[i];
    sp.from_yaw = yaw[i];
    sp.apex = std::max(pos[i].z(), f.position.z()) + params_.swing_clearance;
    swings_[i].push_back(sp);
    // Lean toward the stance foot at mid-swing.
    rt.push_back(0.5 * (f.t_liftoff + f.t_touchdown));
    rv.push_back(Eigen::Matrix<double, 1, 1>(f.side == Side::Left ? kSwayRoll : -kSwayRoll));
    pos[i] = f.position;
    yaw[i] = f.yaw;
    t = f.t_touchdown;
    knot(t + 0.5 * T_ds + (T_ds > 0 ? 0.0 : 1e-3));
  }
  duration_ = t + T_ds + kStand;
  knot(duration_);
  // The base comes to rest at each mid-double-support knot (zero velocity and acceleration):
  // with Catmull-Rom velocities it would already be ahead of (and above) the midpoint when the
  // rear foot lifts off, which costs ~2 cm of reachable base height on stairs.
  const std::vector<Eigen::Matrix<double, 3, 1>> zero(kt.size(), Vec3::Zero());
  base_pos_ = QuinticSpline<3>(kt, kp, zero, zero);
  base_yaw_ = QuinticSpline<1>::catmullRom(kt, ky);
  base_roll_ = QuinticSpline<1>::catmullRom(rt, rv);
}

void ScriptedWalk::sole(Side side, Timestamp t, Pose& T, Eigen::Vector3d& v, double& yaw_rate) const {
  const int i = static_cast<int>(side);
  Vec3 p = initial_pos_[i];
  double yaw = initial_.yaw[i];
  v.setZero();
  yaw_rate = 0.0;
  for (const auto& sp : swings_[i]) {
    if (t >= sp.step.t_touchdown) {
      p = sp.step.position;
      yaw = sp.step.yaw;
      continue;
    }
    if (t > sp.step.t_liftoff) {
      const double T_ss = sp.step.t_touchdown - sp.step.t_liftoff;
      const double tau = (t - sp.step.t_liftoff) / T_ss;
      double s, ds, dds;
      // Horizontal move and turn at the apex.
      smoothstep5((tau - kLiftEnd) / (kLowerStart - kLiftEnd), s, ds, dds);
      const double rate = ds / ((kLowerStart - kLiftEnd) * T_ss);
      const Vec3 delta = sp.step.position - sp.from;
      const double dyaw = wrapAngle(sp.step.yaw - sp.from_yaw);
      p.head<2>() = sp.from.head<2>() + s * delta.head<2>();
      v.head<2>() = rate * delta.head<2>();
      yaw = sp.from_yaw + s * dyaw;
      yaw_rate = rate * dyaw;
      // Vertical lift, then lowering.
      if (tau < kLowerStart) {
        smoothstep5(tau / kLiftEnd, s, ds, dds);
        p.z() = sp.from.z() + s * (sp.apex - sp.from.z());
        v.z() = ds / (kLiftEnd * T_ss) * (sp.apex - sp.from.z());
      } else {
        smoothstep5((tau - kLowerStart) / (1.0 - kLowerStart), s, ds, dds);
        p.z() = sp.apex + s * (sp.step.position.z() - sp.apex);
        v.z() = ds / ((1.0 - kLowerStart) * T_ss) * (sp.step.position.z() - sp.apex);
      }
    }
    break;
  }
  T = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vec3::UnitZ())), p);
}

RobotState ScriptedWalk::at(Timestamp t) const {
  RobotState st;
  st.t = t;
  const auto bp = base_pos_(t);
  const auto by = base_yaw_(t);
  const auto br = base_roll_(t);
  const double psi = by.p[0], dpsi = by.v[0], ddpsi = by.a[0];
  const double phi = br.p[0], dphi = br.v[0], ddphi = br.a[0];
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(psi, Vec3::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d R = Rz * Eigen::AngleAxisd(phi, Vec3::UnitX()).toRotationMatrix();
  st.T_world_base = Pose(R, bp.p);
  st.v_world = bp.v;
  st.a_world = bp.a;
  // R = Rz(psi) Rx(phi): omega = psi' z + Rz(psi) phi' x.
  const Vec3 ex = Rz.col(0);
  st.omega_world = dpsi * Vec3::UnitZ() + dphi * ex;
  st.omega_body = R.transpose() * st.omega_world;
  st.alpha_world = ddpsi * Vec3::UnitZ() + ddphi * ex + dpsi * Vec3::UnitZ().cross(dphi * ex);

  const Pose T_base_world = st.T_world_base.inverse();
  for (Side side : {Side::Left, Side::Right}) {
    const int i = static_cast<int>(side);
    double yaw_rate;
    sole(side, t, st.T_world_sole[i], st.v_sole_world[i], yaw_rate);
    LegAngles q;
    if (!kin_.inverse(side, T_base_world * st.T_world_sole[i], q)) {
      std::ostringstream os;
      os << "scripted walk: the " << toString(side) << " leg cannot reach its sole at t = " << t
         << " s (base " << params_.base_height << " m above the soles; lower sim.walk.base_height)";
      throw InputError(os.str());
    }
    // Relative twist of the sole in the base frame -> joint rates through the sole Jacobian.
    const Vec3 r = st.T_world_sole[i].translation - st.T_world_base.translation;
    Eigen::Matrix<double, 6, 1> twist;
    twist.head<3>() = R.transpose() * (st.v_sole_world[i] - st.v_world - st.omega_world.cross(r));
    twist.tail<3>() = R.transpose() * (yaw_rate * Vec3::UnitZ() - st.omega_world);
    const LegAngles dq = kin_.soleJacobian(side, q).partialPivLu().solve(twist);
    st.q.segment<6>(6 * i) = q;
    st.dq.segment<6>(6 * i) = dq;
    st.in_contact[i] = true;
    for (const auto& sp : swings_[i])
      if (t > sp.step.t_liftoff && t < sp.step.t_touchdown) st.in_contact[i] = false;
  }
  return st;
}

void ScriptedWalk::checkReachable() const {
  const int n = static_cast<int>(std::ceil(duration_ / kCheckDt));
  for (int k = 0; k <= n; ++k) at(std::min(duration_, k * kCheckDt));
}

}  // namespace polygmap::sim
