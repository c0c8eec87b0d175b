#pragma once
/// @file A torso path that follows a turning staircase on the polygon map (world frame).
///
/// The footstep planner walks a torso path; without one it goes straight ahead along the start
/// heading, which leaves a spiral staircase after two or three treads. stairTorsoPath() reads the
/// turn from the map: starting on the surface under the torso it chains the next step surface
/// (a polygon adjacent to the current one, one step up or down, ahead of the current heading,
/// the nearest such, by centroid), heading along the chain (central difference of the
/// neighbouring poses), and ends at the last one (or `tail` past it; the last surface's pose is
/// on the line ahead, not at its centroid, when that centroid lies more than `max_top_offset`
/// aside: the top of a flight is seen only in part). When the chain does not turn — the heading
/// change along it below `min_turn`, and so is that of the treads' own headings (across their
/// long principal axes, from the robot's heading when it stands on a tread) — it returns an
/// empty path: the planner's default straight path (the paper's) is kept for straight stairs.
///
/// Where on each surface: the planner puts a stance pair at p_f = p_t + R_z(phi_t) b_f,
/// b_f = [0, +-y_b, -z_t], each sole free to slide along the heading only. On a wedge tread the
/// depth along the heading grows with the radius (2 rho tan(a/2) at radius rho for a wedge of
/// angle a), so at the centroid the inner sole can have less tread than its own length (22 deg
/// wedges of 0.25..1.15 m: 0.25 m at the inner sole edge, for a 0.26 m sole). Each pose is
/// therefore moved from the centroid across its heading (for a wedge: along its radial
/// bisector) to the nearest point where both soles of the pair keep `foot_clearance` to the
/// surface's visible outline on every side (stancePairClearance()); when no point within
/// `max_offset` (and `max_lateral_step` of the previous pose's offset) does, to the point that
/// maximises the smaller of the two clearances. Then each
/// heading is turned (within `max_yaw_adjust`) to be square to its tread: the two soles, each
/// centred on its run of the tread as the planner places them, side by side (a staggered pair,
/// from the first tread's heading towards the start, over-stretches a leg).

#include <cmath>
#include <string>
#include <vector>

#include "polygmap/core/foot.hpp"
#include "polygmap/core/polygon.hpp"
#include "polygmap/planning/planning_params.hpp"
#include "polygmap/planning/swing.hpp"

namespace polygmap::planning {

/// Options of the chaining (fixed geometry tolerances, not tuned per scene).
struct StairPathOptions {
  double adjacency = 0.10;         ///< two surfaces are adjacent when their outlines come this close, m
  double max_ahead_angle = 1.2;    ///< the next surface's centroid within this of the heading, rad
  double min_turn = 10.0 * M_PI / 180.0;  ///< smaller total heading changes keep the straight path, rad
  /// min_turn for a caller whose previous plan on this flight already followed its turn (the
  /// pipeline sets it): from the middle of a gentle spiral the treads mapped ahead turn less than
  /// min_turn, and a straight path between two turning ones put the inner sole on the narrow end
  /// of a wedge (suite n40 seed 1 case 1, 4.3 deg per tread: 5.9 deg seen from tread 2), rad.
  double min_turn_continued = 3.0 * M_PI / 180.0;
  /// The turn also counts the treads' own headings (across each outline's long principal axis)
  /// for outlines whose principal axes differ in length by at least this factor (a 0.24-0.36 m
  /// tread 0.8-2 m wide: >= 2.2; a landing or floor has no long axis). 0: centroid chords only.
  double min_tread_aspect = 2.0;
  /// The surface under the torso is a tread when its centroid is this close (then the heading
  /// from it to the first chained one counts in the turn), m.
  double start_tread_radius = 0.4;
  /// Only surfaces up to this area count as treads in the turn test, m^2: a floor's or a large
  /// landing's centroid can lie anywhere (beside or under the flight), so the heading towards it
  /// says nothing about the stairs turning (going down the last tread onto the floor is not a turn).
  double max_tread_area = 1.0;
  /// The path continues this far past the last centroid, m. 0: it ends there, so the plan ends
  /// on the last step surface the map shows (beyond a spiral's top tread lies the floor, far below).
  double tail = 0.0;
  /// The last chained surface's centroid farther than this aside of the line ahead (the previous
  /// pose's chord, or the start heading) is not its pose: the point on that line half a tread
  /// spacing inside it is, m. 0: centroids only.
  double max_top_offset = 0.15;
  int max_surfaces = 60;           ///< chained surfaces at most
  /// Clearance wanted for both soles of a stance pair to their tread's outline, m (the planner
  /// centres a sole with tread_margin; the rest absorbs landing and map errors). 0: the poses
  /// stay at the centroids.
  double foot_clearance = 0.03;
  double max_offset = 0.35;        ///< a pose moves at most this far from the centroid, m
  /// ... and its offset differs from the previous pose's by at most this, m (the first pose's
  /// from the start's lateral offset to the first centroid, measured across that pose's
  /// heading): one DS step moves the stance pair sideways by about this much within the
  /// planner's step width limits (0.12-0.40 m around the 0.2 m stance). Without it a 0.315 m
  /// wedge tread's first pose jumped 0.27 m outward (where the tread is deep enough for 3 cm),
  /// which no step from the floor could reach. 0: no limit. (A start farther away could move
  /// further on the approach; a budget growing with that distance broke the `spiral` SS climb
  /// — replanning from nearer then changed the first poses — so the limit is the same.)
  double max_lateral_step = 0.08;
  double offset_step = 0.005;      ///< resolution of that move, m
  /// Each pose's heading is turned by at most this from the chain's to the one square to its
  /// tread (the pair's soles, each centred on its run, side by side), rad. 0: chain headings.
  double max_yaw_adjust = 0.35;
  /// Standing on a tread, the first pose's chain heading differs from the robot's by at most
  /// this before it is squared to its tread, rad: a flight turns by 0-15 deg per tread; the
  /// central difference towards a far or deep second surface can point 50 deg off. 0: no limit.
  double max_heading_change = 0.5;
  FootGeometry foot;               ///< the sole (its length, width and ankle position)
};

/// Clearance of the stance pair at torso point `torso` (xy, world) with heading `yaw` on a
/// tread outline `ring` (xy, CCW): for each sole on its centre line torso +- y_b n (n the left
/// normal of the heading), the largest c such that the sole inflated by c on every side fits in
/// the ring at some place along that line through it; the smaller of the two soles' values
/// (negative: only a sole shrunk by |c| fits; -inf: not even that, or bad input). Exact for a
/// convex outline.
double stancePairClearance(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& torso, double yaw, double y_b,
                           const FootGeometry& foot);

/// The torso path along the staircase from `start` (torso poses after the start, world frame),
/// or empty when the stairs do not turn or no step surface is found (then `why`, if given, says
/// which). Heights: each surface's plane at the pose + params.torso_height.
std::vector<TorsoPose> stairTorsoPath(const std::vector<Polygon3>& polygons, const TorsoPose& start, const PlanningParams& params,
                                      const StairPathOptions& options = {}, std::string* why = nullptr);

}  // namespace polygmap::planning
