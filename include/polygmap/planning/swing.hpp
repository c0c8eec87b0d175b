#pragma once
/// @file The paper's footstep-planning equations ("Footstep Planning"): foot offsets from the
/// torso pose, the sinusoidal swing-height profile (made continuous), the horizontal swing
/// motion, the rotating-rectangle foot-overlap test, the swing-leg rule and the discretisation.
///
/// Frames: everything is in the world frame (z up); yaw is about world z.

#include <array>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/foot.hpp"

namespace polygmap::planning {

/// The paper's torso pose p_t = [x, y, z, phi]: torso position (world, m) and yaw phi (rad).
struct TorsoPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
};

/// R_z(phi): rotation about world z.
Eigen::Matrix3d rotZ(double phi);

/// p_f = p_t + R_z(phi_t) b_f with b_f = [0, +y_b (left) / -y_b (right), -z_t]: the foot position
/// (sole origin, world) for a torso pose. `y_b` is the lateral foot offset, `z_t` the torso
/// height above the sole.
Eigen::Vector3d footFromTorso(const TorsoPose& torso, Side side, double y_b, double z_t);

/// Swing-height profile over one swing of duration T = t_lift + t_land (t from lift-off).
///
/// The paper prints z(t) = z_max sin(pi t / 2 t_lift) for the lift and
/// z_max cos(pi (t - t_lift) / 2 t_land) + z0 for the landing, which jumps by z0 at t_lift
/// whenever the landing height z0 differs from the start (0), and leaves and meets the ground at
/// its largest vertical speed. The form used here keeps the quarter sine shapes but scales each
/// half between its own end heights, and starts each quarter wave through a short time warp, so
/// that the foot leaves and meets the ground at rest (a physical foot lifted at the paper's speed
/// needs an impulse: a 600 m/s^2 reference step at lift-off; one landing at it hits the tread):
///
///   z(t) = z_s + (z_a - z_s) g(t / t_lift)              0 <= t <= t_lift
///   z(t) = z_l + (z_a - z_l) g((T - t) / t_land)        t_lift < t <= T
///   g(u) = sin(pi/2 h(u)),  h(u) = (u^2 / (2 b) for u < b, u - b/2 beyond) / (1 - b/2)
///
/// with z_s the start (lift-off) sole height, z_l the landing height (the paper's z0), z_a the
/// apex (the paper's z_max, here absolute) and b = kBlend the blend's share of each half. z(0) =
/// z_s, z(t_lift) = z_a, z(T) = z_l; dz/dt = 0 at all three and continuous (C1). Past the blend
/// it is the paper's sine, a little faster (the warp makes up the blend's lost time). (A raised
/// cosine, also at rest at both ends, rises too slowly early on: a spiral's two-tread SS stride
/// found no apex clearing the intermediate nose within max_lift.)
struct SwingProfile {
  /// The share of each half (lift, landing) over which the foot's vertical velocity builds up
  /// from (or decays to) zero.
  static constexpr double kBlend = 0.2;
  double z_start = 0.0, z_land = 0.0, z_apex = 0.0;  ///< world z, m (z_apex >= both ends)
  double t_lift = 0.3, t_land = 0.3;                  ///< s

  /// T = t_lift + t_land, s; the sole height z(t) (world z, m) and its rate (m/s) at t s after
  /// lift-off (t clamped to [0, T] for z; the rate is 0 outside it).
  double duration() const { return t_lift + t_land; }
  double z(double t) const;
  double zdot(double t) const;
  /// The largest |dz/dt| over the swing (at the end of the lift's blend, or the start of the landing's).
  double maxVerticalSpeed() const;
  /// z(t) = alpha + beta * z_apex: the profile is affine in the apex (beta in [0, 1]).
  void affine(double t, double& alpha, double& beta) const;
};

/// Horizontal progress of the swing. The paper's x_f(t) = x_start + (x_end - x_start) t / t_step
/// is linear over t_step; here (1) the horizontal motion may start after a vertical lift delay
/// t0 = rho * t_lift and end rho * t_land before touchdown (t_step = T - rho (t_lift + t_land)),
/// so the foot can rise past a riser before moving towards it, and (2) it follows the smoothstep
/// u = 3s^2 - 2s^3 of the linear fraction s = (t - t0) / t_step, so the foot starts and stops
/// with zero horizontal velocity: the linear law's velocity steps at both ends are what a
/// physical swing foot overshoots (19 mm past a tread's target at a 0.9 m/s stop). Its peak
/// speed is kSwingPeakSpeedRatio times the mean. Returns u in [0, 1] (0 before t0, 1 after
/// t0 + t_step).
double swingProgress(double t, double t_lift, double t_land, double rho);

/// The inverse of swingProgress's smoothstep: the fraction s of t_step at which the progress is
/// u (u clamped to [0, 1]).
double swingProgressFraction(double u);

/// Peak over mean horizontal speed of swingProgress (the smoothstep's slope at s = 1/2).
constexpr double kSwingPeakSpeedRatio = 1.5;

/// The paper's rotating rectangle R_f(centre, width w, height h, theta): a foot's footprint.
struct RotatingRectangle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< world xy, m
  double length = 0.26;  ///< along the heading (the paper's h), m
  double width = 0.096;  ///< across (the paper's w), m
  double theta = 0.0;    ///< heading, rad

  /// Corners CCW: toe-left, heel-left, heel-right, toe-right... (any CCW order).
  std::array<Eigen::Vector2d, 4> corners() const;
  bool contains(const Eigen::Vector2d& p) const;
  /// Distance from a point to the rectangle (0 inside).
  double distance(const Eigen::Vector2d& p) const;
};

/// The footprint of a sole whose origin (under the ankle) is at `ankle` (world xy) with `yaw`.
RotatingRectangle footprint(const FootGeometry& foot, const Eigen::Vector2d& ankle, double yaw);

/// True when the two rectangles intersect (separating-axis test; touching counts).
bool rectanglesOverlap(const RotatingRectangle& a, const RotatingRectangle& b);

/// Horizontal distance between a 2D segment and a rectangle (0 when they intersect).
double segmentRectangleDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const RotatingRectangle& r);

/// The paper's swing-leg rule: Delta p_t = R_z(phi_{t-1})^T (p_t - p_{t-1}); the left leg swings
/// when the torso turns left (phi_t - phi_{t-1} > 0; the paper writes phi_t > 0, the heading
/// change in the previous torso frame) or moves left (Delta y_t > 0), else the right leg.
Side swingLeg(const TorsoPose& previous, const TorsoPose& next);

/// The paper's discretisation t_i = i dt, i = 1..N covering [0, duration]: N = round(duration / dt).
std::vector<double> discretise(double duration, double dt);

/// Rounds a duration to a whole number (>= 1) of steps dt, so every phase boundary is some t_i.
double roundToStep(double duration, double dt);

}  // namespace polygmap::planning
