#pragma once
/// @file A torso path that follows a turning staircase on the polygon map (world frame).
///
/// The footstep planner walks a torso path; without one it goes straight ahead along the start
/// heading, which leaves a spiral staircase after two or three treads. stairTorsoPath() reads the
/// turn from the map: starting on the surface under the torso it chains the next step surface
/// (a polygon adjacent to the current one, one step up or down, ahead of the current heading,
/// the nearest such) and puts a torso pose at each chained surface's centroid, heading along the
/// chain (central difference of the neighbouring centroids), and ends there (or `tail` past it). When the chain does not turn (heading change below `min_turn`), it returns an
/// empty path: the planner's default straight path (the paper's) is kept for straight stairs.

#include <cmath>
#include <string>
#include <vector>

#include "polygmap/core/polygon.hpp"
#include "polygmap/planning/planning_params.hpp"
#include "polygmap/planning/swing.hpp"

namespace polygmap::planning {

/// Options of the chaining (fixed geometry tolerances, not tuned per scene).
struct StairPathOptions {
  double adjacency = 0.10;         ///< two surfaces are adjacent when their outlines come this close, m
  double max_ahead_angle = 1.2;    ///< the next surface's centroid within this of the heading, rad
  double min_turn = 10.0 * M_PI / 180.0;  ///< smaller total heading changes keep the straight path, rad
  /// The path continues this far past the last centroid, m. 0: it ends there, so the plan ends
  /// on the last step surface the map shows (beyond a spiral's top tread lies the floor, far below).
  double tail = 0.0;
  int max_surfaces = 60;           ///< chained surfaces at most
};

/// The torso path along the staircase from `start` (torso poses after the start, world frame),
/// or empty when the stairs do not turn or no step surface is found (then `why`, if given, says
/// which). Heights: each surface's height at its centroid + params.torso_height.
std::vector<TorsoPose> stairTorsoPath(const std::vector<Polygon3>& polygons, const TorsoPose& start, const PlanningParams& params,
                                      const StairPathOptions& options = {}, std::string* why = nullptr);

}  // namespace polygmap::planning
