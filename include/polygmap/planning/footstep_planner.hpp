#pragma once
/// @file The footstep planner (the paper's "Footstep Planning"): from the torso pose
/// [x, y, z, phi] and a torso path to footsteps {(p_i^f, p_i^t, t_i)} with swing trajectories,
/// on the polygon map (world frame), in the DS (double step) or SS (single step) gait.
///
/// What it does, per footstep:
///  1. Stations along the torso path: the path's centre line is cut into runs of the map surface
///     under it. A tread (a run shorter than foot + nominal step) gets one station; a walkway
///     (floor, landing) gets an entry station (heel `approach_margin` past its edge), stations at
///     most `step_length` apart and a stop station (toe `approach_margin` before its far edge).
///     DS puts both feet on every station (lead then trail, a stable stance after the pair); SS
///     puts one foot per station, alternating, and squares the feet at the end.
///  2. The swing leg: the paper's rule (swingLeg) picks the DS lead leg and the first SS leg.
///  3. Foot placement: p_f = p_t + R_z(phi_t) b_f at the station's torso pose (the paper's
///     equation), then moved along the heading to centre the sole in the tread's safe region
///     (the run of the tread along both sole edges), or, on a tread shorter than the sole, with
///     the heel overhanging the lower edge (ascending, <= max_heel_overhang) or the toe
///     overhanging the tread's front edge (descending, <= max_toe_overhang); ascending, the toe
///     keeps riser_toe_margin to the next riser, the heel overhanging instead. With a foothold
///     result, the treads of p* and p** take the candidates' positions and the feet their
///     heading + theta_rel — unless |theta_rel| > max_candidate_turn_deg or the candidate is on
///     no surface along the path (then the path's stations stand). Height: the map polygon's
///     plane at the foot.
///  4. Foot overlap (the paper's rotating rectangles): when the swing foot's rectangle at
///     touchdown meets the stance foot's, the torso path is adjusted by shifting that station's
///     torso point sideways, away from the stance foot, in 1 cm steps up to max_overlap_shift.
///  5. Reach: step height (up <= max_step_up, down <= max_step_down), length and width relative
///     to the stance foot, and hip-to-ankle distance <= thigh + shank - reach_margin for both legs.
///     A step up too long or out of reach moves its sole back along the tread, 1 cm at a time, by
///     at most max_tread_pull (the heel keeping tread_margin); a DS pair's second foot starts from
///     the first one's pull.
///  6. Swing: the lowest profile clearing every stair edge (SwingClearanceSolver); descending
///     steps land slower (t_land * descend_land_factor).
///  7. Timing: durations are whole multiples of dt, so every event is at some t_i = i dt.
/// Any failure gives an explicit "no plan: <reason>" (Plan::ok false) and no steps past it.
///
/// Torso pose of a step (p_i^t): after the step's weight transfer, xy at the middle of the feet,
/// yaw the mean of the feet's yaws, z = the lower sole + torso_height. Along the trajectory the
/// torso moves linearly between consecutive step poses over swing + transfer.

#include <optional>
#include <string>
#include <vector>

#include "polygmap/core/foot.hpp"
#include "polygmap/core/humanoid.hpp"
#include "polygmap/core/param_registry.hpp"
#include "polygmap/core/polygon.hpp"
#include "polygmap/planning/planning_params.hpp"
#include "polygmap/planning/swing.hpp"
#include "polygmap/planning/swing_clearance.hpp"

namespace polygmap::foothold {
struct FootholdResult;
}

namespace polygmap::planning {


/// One planned footstep with its swing.
struct PlannedStep {
  int index = 0;
  Footstep footstep;              ///< side, sole origin (world), yaw, lift-off / touchdown times, tread id
  TorsoPose torso;                ///< p_i^t after the step's weight transfer
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< swing start (sole origin, world)
  double yaw_start = 0.0;
  SwingRequest request;
  SwingSolution swing;            ///< profile, lift delay, clearance achieved
  double t_transfer = 0.0;        ///< double support after touchdown (incl. DS stance), s
  double step_length = 0.0, step_width = 0.0, step_height = 0.0;  ///< vs the stance foot, m
  double toe_overhang = 0.0, heel_overhang = 0.0;  ///< beyond the tread edges, m (0: on the tread)
  double lateral_shift = 0.0;     ///< torso-path adjustment for foot overlap, m
  double max_speed_bound = 0.0;   ///< bound on the swing sole speed, m/s
  bool descending = false;
};

/// One sample of the whole-plan trajectory at t_i = i dt.
struct TrajectorySample {
  double t = 0.0;
  Eigen::Vector3d left = Eigen::Vector3d::Zero(), right = Eigen::Vector3d::Zero();  ///< sole origins, world
  double left_yaw = 0.0, right_yaw = 0.0;
  TorsoPose torso;
  int phase = 2;  ///< KUAVO footIndex: 0 = left swings, 1 = right swings, 2 = double support
};

/// The plan: footsteps, sampled trajectory, or the reason there is none.
struct Plan {
  bool ok = false;
  std::string reason;             ///< when !ok: why (message() adds "no plan: ")
  std::string gait;
  TorsoPose start_torso;
  Eigen::Vector3d start_left = Eigen::Vector3d::Zero(), start_right = Eigen::Vector3d::Zero();
  double start_yaw = 0.0;         ///< the start torso heading
  double start_left_yaw = 0.0, start_right_yaw = 0.0;  ///< start sole yaws (world)
  std::vector<PlannedStep> steps;
  std::vector<TrajectorySample> trajectory;  ///< t_0 = 0, then t_i = i dt to the end
  double duration = 0.0;
  double dt = 0.01;
  /// "ok", or "no plan: <reason>".
  std::string message() const { return ok ? "ok" : "no plan: " + reason; }
};

/// The current sole poses (world frame: sole origin, yaw) the plan starts from. Without it the
/// planner derives the start feet side by side from the torso pose (p_f = p_t + R_z(phi) b_f),
/// which only holds after a DS pair or a squared SS plan; after a truncated SS plan the feet are
/// staggered and must be given. Heights are taken from the map under each sole.
struct StartFeet {
  Eigen::Vector3d left = Eigen::Vector3d::Zero(), right = Eigen::Vector3d::Zero();
  double left_yaw = 0.0, right_yaw = 0.0;
};

/// `torso` moved sideways (perpendicular to its heading, in the world's horizontal plane) onto
/// the midpoint of the soles `feet`; its position along the heading, height and yaw unchanged.
/// The torso path's centre line starts there: a physical robot's estimated torso stands a few
/// cm to one side of its feet in double support, and stations placed off that offset never
/// match the feet already on them (the robot re-steps the same station, chasing its own sway).
TorsoPose centredBetweenFeet(const TorsoPose& torso, const StartFeet& feet);

/// The footstep planner. Stateless apart from its parameters.
class FootstepPlanner {
 public:
  /// A planner for `robot` (its foot, leg lengths and hip spacing) with `params`.
  FootstepPlanner(const PlanningParams& params, const HumanoidDimensions& robot);

  /// Plans from the torso pose `start` along `path` (torso poses after the start; empty: straight
  /// ahead along start.yaw for path_length). `max_steps` < 0: params.max_steps. `footholds`
  /// (optional): the foothold generator's result at the start; must have found p*. `start_feet`
  /// (optional): the current soles; when they are staggered along the heading (more than
  /// stagger_tolerance apart) the trailing foot swings first and the stations up to the
  /// leading foot are skipped, so the plan continues a truncated SS plan; the torso path then
  /// runs between them (centredBetweenFeet), while the plan's trajectory starts from `start`.
  Plan plan(const std::vector<Polygon3>& polygons, const TorsoPose& start, const std::vector<TorsoPose>& path = {},
            int max_steps = -1, const foothold::FootholdResult* footholds = nullptr,
            const StartFeet* start_feet = nullptr) const;

  /// Feet closer than this along the heading count as side by side (old first-leg rule), m.
  static constexpr double stagger_tolerance = 0.05;

  /// The parameters it plans with.
  const PlanningParams& params() const { return params_; }

 private:
  PlanningParams params_;
  HumanoidDimensions robot_;
};

/// Samples the plan's trajectory at t_i = i dt (called by plan(); exposed for tests).
std::vector<TrajectorySample> sampleTrajectory(const Plan& plan, double dt);

}  // namespace polygmap::planning
