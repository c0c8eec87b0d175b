#pragma once
/// @file Parameters of the simulated closed-loop climb (config section "loop"): the executor's
/// tracking-error model and the per-step judge. Header-only (the config loader includes it).

#include "polygmap/core/param_registry.hpp"

namespace polygmap::sim {

/// The kinematic robot tracking the plan, and the thresholds a step is judged against.
struct LoopParams {
  double landing_sigma = 0.0015;     ///< landing error sigma per horizontal axis (white per step), m
  double landing_bias_x = 0.0005;    ///< landing error bias along the foot's heading, m
  double landing_bias_y = 0.0;       ///< landing error bias to the foot's left, m
  double landing_yaw_sigma_deg = 0.2;  ///< landing heading error sigma, deg
  double stand_time = 1.0;           ///< standing (mapping) before the first plan, s
  /// No plan: the robot stands and replans every 0.5 s for up to this long (the map keeps
  /// improving from where it stands) before the safe stop, s. 0: stop at the first failure.
  double replan_wait = 1.5;
  double min_support = 0.75;         ///< a landed sole must have this fraction of its area on the tread
  double collision_tolerance = 0.003;  ///< swept sole box inside a solid deeper than this = collision, m
  double tread_height_tolerance = 0.02;  ///< |planned - true tread height| above this fails the step, m
  double support_tolerance = 0.005;  ///< a sole point is supported when its surface is within this below the sole, m
  int max_steps = 80;                ///< footsteps executed at most (no progress = failure)
  double max_time = 150.0;           ///< simulated time at most, s
  double trajectory_rate = 50.0;     ///< rows per second of the trajectories CSV, Hz
};

inline void registerParams(const ParamRegistry::Scope& s, LoopParams& p) {
  s.add("landing_sigma", &p.landing_sigma, 0.0, 0.1, "executor landing error sigma per horizontal axis, m");
  s.add("landing_bias_x", &p.landing_bias_x, -0.1, 0.1, "executor landing error bias along the foot heading, m");
  s.add("landing_bias_y", &p.landing_bias_y, -0.1, 0.1, "executor landing error bias to the foot's left, m");
  s.add("landing_yaw_sigma_deg", &p.landing_yaw_sigma_deg, 0.0, 10.0, "executor landing heading error sigma, deg");
  s.add("stand_time", &p.stand_time, 0.1, 10.0, "standing (mapping) before the first plan, s");
  s.add("replan_wait", &p.replan_wait, 0.0, 30.0, "no plan: stand and replan every 0.5 s for up to this long before the safe stop, s");
  s.add("min_support", &p.min_support, 0.0, 1.0, "judge: fraction of the sole area that must rest on the tread");
  s.add("collision_tolerance", &p.collision_tolerance, 0.0, 0.05, "judge: swept sole box inside a solid deeper than this is a collision, m");
  s.add("tread_height_tolerance", &p.tread_height_tolerance, 0.001, 0.2, "judge: largest |planned - true tread height|, m");
  s.add("support_tolerance", &p.support_tolerance, 0.0, 0.05, "judge: a sole point is supported when the surface under it is within this, m");
  s.add("max_steps", &p.max_steps, 1, 1000, "footsteps executed at most (else: no progress)");
  s.add("max_time", &p.max_time, 1.0, 3600.0, "simulated time at most, s");
  s.add("trajectory_rate", &p.trajectory_rate, 1.0, 500.0, "rows per second of the trajectories CSV, Hz");
}

}  // namespace polygmap::sim
