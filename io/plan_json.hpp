#pragma once
/// @file JSON for the footstep planner: the plan in two controller formats, and polygon lists
/// (maps) to plan on.
///
/// KUAVO foot-pose target trajectory (the `kuavo` object; the fields of kuavo_msgs/
/// footPoseTargetTrajectories): `timeTrajectory` (s), `footIndexTrajectory` (0 = left, 1 = right,
/// 2 = double support), `footPoseTrajectory` ([{"footPose": [x, y, z, yaw], "torsoPose": [x, y,
/// z, yaw]}]), `swingHeightTrajectory` (lift above the higher end, m) and, optionally,
/// `additionalFootPoseTrajectory` (per entry the swing waypoints [{"footPose": [...]}] at every
/// dt, empty for double support). One swing entry at each touchdown (the swing foot's target)
/// and one double-support entry at the end of its weight transfer (torso target). World frame.
/// The entries are io/kuavo_targets.hpp's KuavoTargets, as the ROS messages' are.
///
/// Per-step list (the `steps` object): {"ok", "reason", "gait", "dt", "duration", "steps": [{
/// "index", "side", "sole_pose": [x, y, z, yaw], "tread_id", "swing_height", "apex_z",
/// "lift_delay", "t_liftoff", "t_touchdown", "swing_duration", "transfer_duration",
/// "clearance" (null when no edge is near), "torso_pose", "waypoints": [[t, x, y, z, yaw], ...]}]}.
///
/// Polygon lists: {"polygons": [{"id", "vertices": [[x, y, z], ...], "normal": [..],
/// "offset"}]} (normal/offset optional: fitted from the vertices; `polygmap map`'s map.json, whose
/// polygons with "confirmed": false are skipped); treads.json's
/// {"surfaces": [{"id", "polygon": [[x, y, z], ...]}]} is read as well.
///
/// Read polygon lists are validated: every polygon has a unique non-negative integer "id", 3 to
/// kMaxPolygonVertices vertices within +-kMaxMapCoordinate m, all within kMaxPlaneDistance of its
/// plane (given or fitted), and a simple (not self-intersecting) outline seen from above; a list
/// has at most kMaxMapPolygons polygons, of which at most kMaxStackedPolygons lie over one place
/// (their XY bounding boxes share a kStackCell square cell). Anything else is
/// InputError("<file>: polygons[i]...").

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "polygmap/core/polygon.hpp"
#include "polygmap/planning/footstep_planner.hpp"

namespace polygmap {

/// Polygons in one map file. Planning looks polygons up in a spatial index, so its work grows
/// with the polygons near each query, but its visible-tops step intersects every pair of
/// overlapping polygons: polygons stacked over one place cost about the square of their depth,
/// bounded by kMaxStackedPolygons. At this limit `polygmap plan` took 0.45 s on a map spread over
/// its area and 5.7 s on 25 spirals of 396 wedges each stacked 124 deep (one loaded core).
constexpr size_t kMaxMapPolygons = 10000;
/// Polygons over one place at most: whose XY bounding boxes share one kStackCell cell (a box
/// larger than kStackBigCells cells counts as over every place). A spiral of 100 wedges (six
/// turns) puts 32 over its busiest cell; one of 2000 wedges 626 (30 s of planning alone).
constexpr size_t kMaxStackedPolygons = 128;
constexpr double kStackCell = 0.5;       ///< m, the cell of kMaxStackedPolygons
constexpr double kStackBigCells = 1024;  ///< a box over more cells than this counts everywhere
constexpr size_t kMaxPolygonVertices = 10000;  ///< vertices of one polygon
constexpr double kMaxMapCoordinate = 1e4;        ///< m, |x|, |y|, |z| of a vertex
constexpr double kMaxPlaneDistance = 0.01;       ///< m, a vertex's distance to its polygon's plane

nlohmann::json planToKuavoJson(const planning::Plan& plan, bool swing_waypoints = true);
nlohmann::json planToStepListJson(const planning::Plan& plan);
/// Writes {"kuavo": ..., "steps": ...} to `path`; throws InputError when it cannot.
void writePlanJson(const planning::Plan& plan, const std::string& path);

/// Reads a polygon list (see above); throws InputError("<path>: <what>") on bad input.
std::vector<Polygon3> readPolygonsJson(const std::string& path);
std::vector<Polygon3> polygonsFromJson(const nlohmann::json& j, const std::string& where);
nlohmann::json polygonsToJson(const std::vector<Polygon3>& polygons);
void writePolygonsJson(const std::vector<Polygon3>& polygons, const std::string& path);

}  // namespace polygmap
