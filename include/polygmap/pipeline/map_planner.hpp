#pragma once
/// @file The planning end of the pipeline on a polygon map: footholds (p*, p**) from the robot's
/// pose and soles, the torso path along a turning flight, and the footstep plan. What
/// `Pipeline::plan` does with its own map and odometry, usable on any map in any frame (the
/// simulator plans on a scene's true treads with it).

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "polygmap/core/humanoid.hpp"
#include "polygmap/core/polygon.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/foothold/foothold_generator.hpp"
#include "polygmap/planning/footstep_planner.hpp"

namespace polygmap::pipeline {

/// Wall time of one MapPlanner::plan, ms.
struct PlanTimings {
  double footholds = 0.0;  ///< the foothold candidates (p*, p**)
  double planning = 0.0;   ///< the rest: stance supports joined, torso path, footstep plan
};

/// Footholds and footstep plans on a polygon map. Stateful only in one respect: once a plan has
/// followed a turning flight (planning::stairTorsoPath), the next ones keep following it down to
/// its smaller continuation turn.
class MapPlanner {
 public:
  /// With the footholds' and the planner's parameters and the robot's dimensions.
  MapPlanner(const foothold::FootholdParams& footholds, const planning::PlanningParams& planning, const HumanoidDimensions& robot);

  /// Foothold candidates on `polygons` for the base pose and the two sole poses (all in the
  /// polygons' frame).
  foothold::FootholdResult footholds(const std::vector<Polygon3>& polygons, const Pose& T_base, const Pose& left,
                                     const Pose& right) const;

  /// A plan in `gait` ("DS"/"SS"), at most `max_steps` footsteps (< 0: planning.max_steps), from
  /// the torso pose `T_base` and the soles (nullopt: derived side by side from the torso) on
  /// `polygons` joined with the stance `supports` (pipeline::joinStanceSupports). The footholds
  /// (computed on `polygons` before the join) guide it when p* was found.
  planning::Plan plan(std::vector<Polygon3> polygons, const std::vector<Polygon3>& supports, const Pose& T_base,
                      const std::optional<std::array<Pose, 2>>& soles, const std::string& gait, int max_steps,
                      PlanTimings* timings = nullptr);

 private:
  planning::PlanningParams planning_;
  HumanoidDimensions robot_;
  foothold::FootholdGenerator footholds_;
  bool stairs_turn_ = false;  ///< the last plan followed a turning flight
};

}  // namespace polygmap::pipeline
