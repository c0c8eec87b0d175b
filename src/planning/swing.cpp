#include "polygmap/planning/swing.hpp"

#include <algorithm>
#include <cmath>

namespace polygmap::planning {

Eigen::Matrix3d rotZ(double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

Eigen::Vector3d footFromTorso(const TorsoPose& torso, Side side, double y_b, double z_t) {
  const Eigen::Vector3d b_f(0.0, side == Side::Left ? y_b : -y_b, -z_t);
  return torso.position + rotZ(torso.yaw) * b_f;
}

namespace {

/// The quarter sine's time warp: h(u) = u^2 / (2 u_b) for u < u_b, u - u_b / 2 beyond, scaled so
/// that h(1) = 1 (h' = 0 at u = 0, continuous everywhere).
double warp(double u, double& dh) {
  constexpr double ub = SwingProfile::kBlend;
  const double scale = 1.0 / (1.0 - 0.5 * ub);
  if (u < ub) {
    dh = scale * u / ub;
    return scale * 0.5 * u * u / ub;
  }
  dh = scale;
  return scale * (u - 0.5 * ub);
}

/// g(u) = sin(pi/2 h(u)): 0 -> 1 over u in [0, 1], g'(0) = g'(1) = 0.
double rise(double u, double& dg) {
  double dh;
  const double h = warp(std::clamp(u, 0.0, 1.0), dh);
  dg = 0.5 * M_PI * std::cos(0.5 * M_PI * h) * dh;
  return std::sin(0.5 * M_PI * h);
}

}  // namespace

void SwingProfile::affine(double t, double& alpha, double& beta) const {
  const double T = duration();
  t = std::clamp(t, 0.0, T);
  double dg;
  if (t <= t_lift) {
    beta = rise(t / t_lift, dg);
    alpha = z_start * (1.0 - beta);
  } else {
    beta = rise((T - t) / t_land, dg);
    alpha = z_land * (1.0 - beta);
  }
}

double SwingProfile::z(double t) const {
  double a, b;
  affine(t, a, b);
  return a + b * z_apex;
}

double SwingProfile::zdot(double t) const {
  const double T = duration();
  if (t < 0.0 || t > T) return 0.0;
  double dg;
  if (t <= t_lift) {
    rise(t / t_lift, dg);
    return (z_apex - z_start) * dg / t_lift;
  }
  rise((T - t) / t_land, dg);
  return -(z_apex - z_land) * dg / t_land;
}

double SwingProfile::maxVerticalSpeed() const {
  // g' peaks at the end of the blend, u = kBlend: pi/2 cos(pi/2 h(u_b)) / (1 - u_b / 2).
  constexpr double ub = kBlend;
  const double peak = 0.5 * M_PI * std::cos(0.25 * M_PI * ub / (1.0 - 0.5 * ub)) / (1.0 - 0.5 * ub);
  return peak * std::max(std::abs(z_apex - z_start) / t_lift, std::abs(z_apex - z_land) / t_land);
}

double swingProgress(double t, double t_lift, double t_land, double rho) {
  const double t0 = rho * t_lift;
  const double t_step = t_lift + t_land - rho * (t_lift + t_land);
  if (t <= t0) return 0.0;
  if (t >= t0 + t_step) return 1.0;
  const double f = (t - t0) / t_step;
  return f * f * (3.0 - 2.0 * f);
}

double swingProgressFraction(double u) {
  u = std::clamp(u, 0.0, 1.0);
  // The root in [0, 1] of 3s^2 - 2s^3 = u.
  return 0.5 - std::sin(std::asin(1.0 - 2.0 * u) / 3.0);
}

std::array<Eigen::Vector2d, 4> RotatingRectangle::corners() const {
  const Eigen::Vector2d ax(std::cos(theta), std::sin(theta)), ay(-ax.y(), ax.x());
  const Eigen::Vector2d hx = 0.5 * length * ax, hy = 0.5 * width * ay;
  return {centre + hx + hy, centre - hx + hy, centre - hx - hy, centre + hx - hy};
}

bool RotatingRectangle::contains(const Eigen::Vector2d& p) const { return distance(p) <= 0.0; }

double RotatingRectangle::distance(const Eigen::Vector2d& p) const {
  const double c = std::cos(theta), s = std::sin(theta);
  const Eigen::Vector2d d = p - centre;
  const double lx = c * d.x() + s * d.y(), ly = -s * d.x() + c * d.y();
  const double ex = std::max(0.0, std::abs(lx) - 0.5 * length), ey = std::max(0.0, std::abs(ly) - 0.5 * width);
  return std::hypot(ex, ey);
}

RotatingRectangle footprint(const FootGeometry& foot, const Eigen::Vector2d& ankle, double yaw) {
  RotatingRectangle r;
  // The sole rectangle spans [-heel, toe] along x from the ankle: its centre is (toe - heel) / 2 ahead.
  const double off = 0.5 * (foot.ankle_to_toe - foot.ankleToHeel());
  r.centre = ankle + off * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
  r.length = foot.length;
  r.width = foot.width;
  r.theta = yaw;
  return r;
}

bool rectanglesOverlap(const RotatingRectangle& a, const RotatingRectangle& b) {
  const auto ca = a.corners(), cb = b.corners();
  const Eigen::Vector2d axes[4] = {{std::cos(a.theta), std::sin(a.theta)}, {-std::sin(a.theta), std::cos(a.theta)},
                                   {std::cos(b.theta), std::sin(b.theta)}, {-std::sin(b.theta), std::cos(b.theta)}};
  for (const auto& ax : axes) {
    double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
    for (const auto& p : ca) {
      amin = std::min(amin, ax.dot(p));
      amax = std::max(amax, ax.dot(p));
    }
    for (const auto& p : cb) {
      bmin = std::min(bmin, ax.dot(p));
      bmax = std::max(bmax, ax.dot(p));
    }
    if (amax < bmin || bmax < amin) return false;  // separating axis
  }
  return true;
}

namespace {

double pointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double L2 = ab.squaredNorm();
  const double s = L2 > 0.0 ? std::clamp((p - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

bool segmentsIntersect(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const double d1 = cross(q - p, a - p), d2 = cross(q - p, b - p), d3 = cross(b - a, p - a), d4 = cross(b - a, q - a);
  return ((d1 > 0) != (d2 > 0) || d1 == 0 || d2 == 0) && ((d3 > 0) != (d4 > 0) || d3 == 0 || d4 == 0) &&
         std::min(p.x(), q.x()) <= std::max(a.x(), b.x()) + 1e-15 && std::min(a.x(), b.x()) <= std::max(p.x(), q.x()) + 1e-15 &&
         std::min(p.y(), q.y()) <= std::max(a.y(), b.y()) + 1e-15 && std::min(a.y(), b.y()) <= std::max(p.y(), q.y()) + 1e-15;
}

}  // namespace

double segmentRectangleDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const RotatingRectangle& r) {
  if (r.contains(a) || r.contains(b)) return 0.0;
  const auto c = r.corners();
  double d = std::min(r.distance(a), r.distance(b));
  for (int i = 0; i < 4; ++i) {
    const auto& p = c[i];
    const auto& q = c[(i + 1) % 4];
    if (segmentsIntersect(p, q, a, b)) return 0.0;
    d = std::min(d, pointSegmentDistance(p, a, b));
  }
  return d;
}

Side swingLeg(const TorsoPose& previous, const TorsoPose& next) {
  const Eigen::Vector3d dp = rotZ(previous.yaw).transpose() * (next.position - previous.position);
  const double dphi = std::remainder(next.yaw - previous.yaw, 2.0 * M_PI);
  return (dphi > 1e-9 || dp.y() > 1e-9) ? Side::Left : Side::Right;
}

std::vector<double> discretise(double duration, double dt) {
  std::vector<double> t;
  if (!(dt > 0.0) || !(duration > 0.0)) return t;
  const long n = std::lround(duration / dt);
  t.reserve(n);
  for (long i = 1; i <= n; ++i) t.push_back(i * dt);
  return t;
}

double roundToStep(double duration, double dt) { return std::max(1.0, std::round(duration / dt)) * dt; }

}  // namespace polygmap::planning
