#pragma once
/// @file Parameters of the footstep planner (config section "planning"), header-only so the
/// config loader can register them without linking the planning library.

#include <string>

#include "polygmap/core/param_registry.hpp"

namespace polygmap::planning {

/// Parameters of the footstep planner (config section "planning").
struct PlanningParams {
  std::string gait = "DS";        ///< "DS" (double step: both feet per tread) or "SS" (single step)
  double y_b = 0.10;              ///< lateral foot offset y_b in b_f = [0, +-y_b, -z_t], m
  double torso_height = 0.72;     ///< z_t: torso (base) height above the lower sole, m
  double dt = 0.01;               ///< discretisation Delta t (t_i = i Delta t), s
  double t_lift = 0.3;            ///< t_lift: lift-off phase of the swing, s
  double t_land = 0.3;            ///< t_land: landing phase of the swing, s
  double t_transfer = 0.2;        ///< double-support weight transfer after every step, s
  double t_stance = 0.4;          ///< DS: stable stance once both feet are on a tread, s
  double descend_land_factor = 1.5;  ///< descending steps: t_land multiplied by this
  double step_length = 0.25;      ///< largest spacing of walkway stations, m
  double max_step_length = 0.45;  ///< landing foot ahead of the stance foot, at most, m
  double min_step_width = 0.12;   ///< lateral distance between the feet, at least, m
  double max_step_width = 0.40;   ///< ... and at most, m
  double max_step_up = 0.20;      ///< highest step up, m
  double max_step_down = 0.20;    ///< deepest step down, m
  double tread_margin = 0.01;     ///< a sole that fits keeps at least this to the tread edges, m
  double approach_margin = 0.02;  ///< walkways: toe to the far edge / heel to the near edge, m
  /// Walkways: the toe keeps at least this from the mapped edge of a higher surface ahead (the
  /// first tread), m. Its mapped edge can lie 2 cm behind the true nose: at approach_margin (2 cm)
  /// the toe went under the nose (suite cases 0, 30, 37: the sole landed on the nose, 2-11% of
  /// it on the floor). (4 cm changed a `spiral` SS climb's stances until it stopped on a tread.)
  double walkway_riser_margin = 0.03;
  /// Walkways: the heel keeps at least this from the mapped edge of a higher surface behind it
  /// (the last tread of a descent, whose nose the heel passes under), m. A nose is mapped up to
  /// 1.5 cm inside the true one (dark treads) and the sole lands ~1 cm off: at approach_margin
  /// (2 cm) the heel landed on the nose (suite n200 seed 1 cases 90, 147, 188).
  double walkway_nose_margin = 0.04;
  /// Ascending a short tread: heel beyond its near edge, m. 5.5 cm of the 26 cm sole (79% on
  /// the tread, the ankle 4 cm inside the nose) lets a 0.24 m tread keep riser_toe_margin at the
  /// toe, and one mapped 2 cm short (the map's treads end inside the true edges) still 1 cm. The
  /// judge fails a sole below 75% (6.5 cm). At 4 cm, 0.243-0.252 m treads mapped 2-3 cm short
  /// got no plan (suite n40 seed 1 cases 1, 3, 18); at 5.5 cm the lowest executed support in that
  /// suite was 81% (the true treads are longer than the mapped ones the overhang is planned on).
  double max_heel_overhang = 0.055;
  /// Ascending: the toe keeps at least this to the tread's far edge (the next riser, which a
  /// toe landing long would hit), the sole moving back towards the near edge for it, its heel
  /// over the edge by at most max_heel_overhang. A heel landing short only overhangs the nose
  /// below; a toe landing long stands on the next riser's top edge. Covers the landing error
  /// plus the map's drift between seeing a tread and stepping on it (~1.5 cm in the suite).
  double riser_toe_margin = 0.025;
  /// Descending: the heel keeps at least this to the tread's back edge (the riser behind, which
  /// a heel landing short or turned touches), the toe overhanging the front edge by at most
  /// max_toe_overhang for it. A 0.28 m tread centres a 0.26 m sole 1 cm from each edge: under
  /// physics the second sole of a descending pair touched the riser behind on landing.
  double riser_heel_margin = 0.025;
  /// Ascending: a step too long or out of leg reach with the sole centred on its tread moves the
  /// sole back towards the tread's near edge by up to this (1 cm at a time, the heel keeping
  /// tread_margin), m. A 0.36 m tread centres a 0.26 m sole 5 cm from each edge, so 10 cm covers
  /// the deepest treads and wedges of the suite.
  double max_tread_pull = 0.10;
  double max_toe_overhang = 0.05;   ///< descending a short tread: toe beyond its front edge, m
  double level_tolerance = 0.02;  ///< height differences below this are level, m
  double max_overlap_shift = 0.08;  ///< largest sideways torso-path adjustment for overlap, m
  /// Foothold candidates are used only when theta_rel (the turn towards p*) is at most this, deg:
  /// on a tread too short for the eroded foot along the walking line, p* is where the tread is
  /// deep enough (a spiral wedge's outer end, 50 deg aside), and turning the feet to it leaves
  /// the torso path. Beyond it the path's own tread stations place the feet. 10, not 30: theta_rel
  /// is the bearing of p* from the base, and a p* close beside the base (the nearest safe cell of a
  /// tread just ahead) bears 20-30 deg off a straight flight; the feet turned that much (the
  /// generator's erosion assumed the robot's heading) and the next step came out too narrow in
  /// the turned stance foot's frame (suite n200 seed 1 case 143: -27.6 deg, then "step too narrow
  /// (0.11 m < 0.12 m)", a safe stop). The cost: a spiral walked on the straight default path no
  /// longer turns its feet to a candidate 10-30 deg aside (case 24: one step 81% on its tread, was 100%).
  double max_candidate_turn_deg = 10.0;
  double reach_margin = 0.01;     ///< hip-to-ankle distance at most thigh + shank - this, m
  double path_length = 6.0;       ///< default torso path: straight ahead this far, m
  int max_steps = 40;             ///< footsteps planned at most
  double swing_clearance = 0.03;  ///< c: swept foot box to every stair edge, m
  double box_height = 0.04;       ///< foot box height above the sole (toe cap, heel counter), m
  double min_lift = 0.02;         ///< swing apex at least this above the higher end, m
  double max_lift = 0.30;         ///< ... at most this (else no plan), m
  double max_swing_speed = 3.0;   ///< peak horizontal swing-foot speed (bounds the lift delay), m/s
  /// Cell of the spatial index the planner looks surfaces up in (StairTerrain, visibleTops), m:
  /// the smallest it uses. Not a configuration key: the plan does not depend on it, and a cell
  /// larger than the map makes every query a scan of all surfaces, the reference the index is
  /// tested against (tests/planning/terrain_index_test.cpp).
  double index_cell = 0.5;
};

/// Binds the "planning" section's keys (ranges and docs as in config/default.yaml) to `p`.
inline void registerParams(const ParamRegistry::Scope& s, PlanningParams& p) {
  s.add("gait", &p.gait, {"DS", "SS"}, "DS: double step (both feet on each tread, plan after a stable stance); SS: single step (alternate feet)");
  s.add("y_b", &p.y_b, 0.05, 0.3, "lateral foot offset y_b in b_f = [0, +-y_b, -z_t], m");
  s.add("torso_height", &p.torso_height, 0.3, 1.2, "z_t: torso (base) height above the lower sole, m");
  s.add("dt", &p.dt, 0.001, 0.1, "discretisation Delta t: t_i = i Delta t, s");
  s.add("t_lift", &p.t_lift, 0.05, 2.0, "t_lift: lift-off phase of a swing, s");
  s.add("t_land", &p.t_land, 0.05, 2.0, "t_land: landing phase of a swing, s");
  s.add("t_transfer", &p.t_transfer, 0.0, 2.0, "double-support weight transfer after every step, s");
  s.add("t_stance", &p.t_stance, 0.0, 5.0, "DS: stable stance once both feet are on a tread, s");
  s.add("descend_land_factor", &p.descend_land_factor, 1.0, 4.0, "descending steps: t_land multiplied by this (slower landing)");
  s.add("step_length", &p.step_length, 0.05, 0.6, "largest spacing of footsteps on a walkway (floor, landing), m");
  s.add("max_step_length", &p.max_step_length, 0.1, 0.8, "landing foot ahead of the stance foot, at most, m");
  s.add("min_step_width", &p.min_step_width, 0.0, 0.5, "lateral distance between the feet, at least, m");
  s.add("max_step_width", &p.max_step_width, 0.1, 0.8, "lateral distance between the feet, at most, m");
  s.add("max_step_up", &p.max_step_up, 0.0, 0.5, "highest step up (reach), m");
  s.add("max_step_down", &p.max_step_down, 0.0, 0.5, "deepest step down (reach), m");
  s.add("tread_margin", &p.tread_margin, 0.0, 0.1, "a sole that fits its tread keeps at least this to the tread edges, m");
  s.add("approach_margin", &p.approach_margin, 0.0, 0.2, "walkways: toe to the far edge and heel to the near edge, m");
  s.add("walkway_nose_margin", &p.walkway_nose_margin, 0.0, 0.3,
        "walkways: heel to the mapped edge of a higher surface behind (the last nose of a descent), m");
  s.add("walkway_riser_margin", &p.walkway_riser_margin, 0.0, 0.3,
        "walkways: toe to the mapped edge of a higher surface ahead (a nose overhangs the walkway), m");
  s.add("max_heel_overhang", &p.max_heel_overhang, 0.0, 0.15, "ascending a tread shorter than the sole: heel beyond its near edge, m");
  s.add("riser_toe_margin", &p.riser_toe_margin, 0.0, 0.15,
        "ascending: toe at least this short of the tread's far edge (the next riser), the heel overhanging by <= max_heel_overhang for it, m");
  s.add("riser_heel_margin", &p.riser_heel_margin, 0.0, 0.15,
        "descending: heel at least this inside the tread's back edge (the riser behind), the toe overhanging by <= max_toe_overhang for it, m");
  s.add("max_tread_pull", &p.max_tread_pull, 0.0, 0.3,
        "ascending: a step too long or out of reach moves the sole back along its tread by at most this, m");
  s.add("max_toe_overhang", &p.max_toe_overhang, 0.0, 0.15, "descending a tread shorter than the sole: toe beyond its front edge, m");
  s.add("level_tolerance", &p.level_tolerance, 0.0, 0.1, "height differences below this are level ground, m");
  s.add("max_candidate_turn_deg", &p.max_candidate_turn_deg, 0.0, 180.0,
        "foothold candidates are used only when theta_rel is within this, deg (else the path's tread stations)");
  s.add("max_overlap_shift", &p.max_overlap_shift, 0.0, 0.3, "largest sideways torso-path adjustment resolving a foot overlap, m");
  s.add("reach_margin", &p.reach_margin, 0.0, 0.2, "hip-to-ankle distance at most thigh + shank - this, m");
  s.add("path_length", &p.path_length, 0.1, 100.0, "default torso path: straight ahead this far, m");
  s.add("max_steps", &p.max_steps, 1, 1000, "footsteps planned at most");
  s.add("swing_clearance", &p.swing_clearance, 0.0, 0.2, "swept swing-foot box to every stair edge (nosing included), at least, m");
  s.add("box_height", &p.box_height, 0.0, 0.2, "swing-foot box height above the sole (toe cap, heel counter), m");
  s.add("min_lift", &p.min_lift, 0.0, 0.2, "swing apex at least this above the higher end of the swing, m");
  s.add("max_lift", &p.max_lift, 0.02, 0.6, "swing apex at most this above the higher end (else no plan), m");
  s.add("max_swing_speed", &p.max_swing_speed, 0.1, 10.0, "peak horizontal swing-foot speed (bounds the vertical lift delay), m/s");
  s.check([&p] {
    return p.min_step_width <= p.max_step_width ? std::string() : std::string("planning.min_step_width must be <= planning.max_step_width");
  });
  s.check([&p] { return p.min_lift <= p.max_lift ? std::string() : std::string("planning.min_lift must be <= planning.max_lift"); });
}

}  // namespace polygmap::planning
