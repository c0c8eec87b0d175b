#include "polygmap/pipeline/map_planner.hpp"

#include "polygmap/core/stage_clock.hpp"
#include "polygmap/pipeline/pipeline.hpp"
#include "polygmap/planning/torso_path.hpp"

namespace polygmap::pipeline {

MapPlanner::MapPlanner(const foothold::FootholdParams& footholds, const planning::PlanningParams& planning,
                       const HumanoidDimensions& robot)
    : planning_(planning), robot_(robot), footholds_(footholds, robot.foot) {}

foothold::FootholdResult MapPlanner::footholds(const std::vector<Polygon3>& polygons, const Pose& T_base, const Pose& left,
                                               const Pose& right) const {
  return footholds_.generate(polygons, T_base, left, right);
}

planning::Plan MapPlanner::plan(std::vector<Polygon3> polygons, const std::vector<Polygon3>& supports, const Pose& T_base,
                                const std::optional<std::array<Pose, 2>>& soles, const std::string& gait, int max_steps,
                                PlanTimings* timings) {
  const double t0 = stageClockMs();
  double footholds_ms = 0.0;
  planning::PlanningParams pp = planning_;
  pp.gait = gait;
  const planning::FootstepPlanner planner(pp, robot_);
  planning::TorsoPose start;
  start.position = T_base.translation;
  start.yaw = T_base.yaw();
  // The candidates guide the plan when the generator found p*; without one (the top of the
  // stairs, a landing) the planner works on the map alone.
  foothold::FootholdResult f;
  if (soles) {
    StageTimer timer(&footholds_ms);
    f = footholds(polygons, T_base, (*soles)[0], (*soles)[1]);
  } else {
    f.reason = "no sole poses";
  }
  joinStanceSupports(polygons, supports, pp.level_tolerance);
  // Start from the given soles, not feet derived side by side from the torso: after a
  // truncated SS plan the feet are staggered (one a tread ahead).
  std::optional<planning::StartFeet> feet;
  if (soles) feet = planning::StartFeet{(*soles)[0].translation, (*soles)[1].translation, (*soles)[0].yaw(), (*soles)[1].yaw()};
  // The turning stair's path starts where the planner's centre line does: between the soles.
  const planning::TorsoPose path_start = feet ? planning::centredBetweenFeet(start, *feet) : start;
  // A turning staircase (spiral): the torso path follows the map's treads; straight stairs keep
  // the planner's straight path (stairTorsoPath returns none). Once a plan has followed the turn,
  // the next ones keep following it down to min_turn_continued.
  planning::StairPathOptions so;
  so.foot = robot_.foot;
  if (stairs_turn_) so.min_turn = so.min_turn_continued;
  const std::vector<planning::TorsoPose> path = planning::stairTorsoPath(polygons, path_start, pp, so);
  stairs_turn_ = !path.empty();
  planning::Plan plan = planner.plan(polygons, start, path, max_steps, f.found() ? &f : nullptr, feet ? &*feet : nullptr);
  if (timings) *timings = {footholds_ms, stageClockMs() - t0 - footholds_ms};
  return plan;
}

}  // namespace polygmap::pipeline
