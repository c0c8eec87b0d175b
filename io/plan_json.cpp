#include "io/plan_json.hpp"

#include "io/atomic_file.hpp"
#include "io/input_file.hpp"
#include "io/kuavo_targets.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>

#include "polygmap/core/error.hpp"
#include "polygmap/mapping/box_grid.hpp"
#include "polygmap/mapping/polygon_ops.hpp"

namespace polygmap {

using nlohmann::json;
using planning::Plan;

namespace {

json pose4(const Eigen::Vector3d& p, double yaw) { return json::array({p.x(), p.y(), p.z(), yaw}); }
json pose4(const planning::TorsoPose& t) { return pose4(t.position, t.yaw); }

}  // namespace

json planToKuavoJson(const Plan& plan, bool swing_waypoints) {
  const KuavoTargets k = kuavoTargets(plan, swing_waypoints);
  json poses = json::array(), extra = json::array();
  for (size_t i = 0; i < k.size(); ++i) {
    poses.push_back({{"footPose", k.foot_pose[i]}, {"torsoPose", k.torso_pose[i]}});
    json wp = json::array();
    for (const KuavoPose& p : k.swing_waypoints[i]) wp.push_back({{"footPose", p}});
    extra.push_back({{"data", wp}});
  }
  json j = {{"timeTrajectory", k.time}, {"footIndexTrajectory", k.foot_index}, {"footPoseTrajectory", poses},
            {"swingHeightTrajectory", k.swing_height}};
  if (swing_waypoints) j["additionalFootPoseTrajectory"] = extra;
  return j;
}

json planToStepListJson(const Plan& plan) {
  json steps = json::array();
  for (const auto& s : plan.steps) {
    json wp = json::array();
    const auto [first, end] = swingSampleRange(plan, s);
    const bool left = s.footstep.side == Side::Left;
    for (size_t i = first; i < end; ++i) {
      const auto& smp = plan.trajectory[i];
      const Eigen::Vector3d& p = left ? smp.left : smp.right;
      wp.push_back({smp.t, p.x(), p.y(), p.z(), left ? smp.left_yaw : smp.right_yaw});
    }
    steps.push_back({{"index", s.index},
                     {"side", toString(s.footstep.side)},
                     {"sole_pose", pose4(s.footstep.position, s.footstep.yaw)},
                     {"tread_id", s.footstep.tread_id},
                     {"swing_height", s.swing.lift},
                     {"apex_z", s.swing.profile.z_apex},
                     {"lift_delay", s.swing.rho},
                     {"t_liftoff", s.footstep.t_liftoff},
                     {"t_touchdown", s.footstep.t_touchdown},
                     {"swing_duration", s.footstep.t_touchdown - s.footstep.t_liftoff},
                     {"transfer_duration", s.t_transfer},
                     {"clearance", s.swing.nearest_surface >= 0 ? json(s.swing.min_clearance) : json(nullptr)},
                     {"torso_pose", pose4(s.torso)},
                     {"waypoints", wp}});
  }
  return {{"ok", plan.ok}, {"reason", plan.ok ? std::string() : plan.message()}, {"gait", plan.gait}, {"dt", plan.dt},
          {"duration", plan.duration}, {"steps", steps}};
}

void writePlanJson(const Plan& plan, const std::string& path) {
  const json j = {{"kuavo", planToKuavoJson(plan)}, {"steps", planToStepListJson(plan)}};
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write the plan");
  out << j.dump(1) << "\n";
  if (!out) throw InputError(path + ": write failed");
}

namespace {

Eigen::Vector3d vec3(const json& v, const std::string& where) {
  if (!v.is_array() || v.size() != 3) throw InputError(where + ": expected [x, y, z]");
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number()) throw InputError(where + ": expected numbers in [x, y, z]");
    p[i] = v[i].get<double>();
  }
  if (!p.allFinite()) throw InputError(where + ": non-finite coordinate");
  return p;
}

/// Whether `v` is a valid polygon id (an integer in [0, 2^31 - 1]).
bool validId(const json& v) { return v.is_number_integer() && v.get<long long>() >= 0 && v.get<long long>() <= 2147483647LL; }

}  // namespace

namespace {

// At most kMaxStackedPolygons polygons over one place (see kMaxStackedPolygons): boxes over at
// most kStackBigCells cells are counted per cell, larger ones (a floor under everything) over
// every place, so the count costs at most kStackBigCells cells per polygon.
void checkStacking(const std::vector<Polygon3>& polygons, const std::string& where, const char* key) {
  mapping::BoxGrid grid(kStackCell);
  size_t big = 0;
  for (size_t i = 0; i < polygons.size(); ++i) {
    Eigen::Vector2d lo = polygons[i].vertices.front().head<2>(), hi = lo;
    for (const auto& v : polygons[i].vertices) {
      lo = lo.cwiseMin(v.head<2>());
      hi = hi.cwiseMax(v.head<2>());
    }
    if (grid.cellsOf(lo, hi) > kStackBigCells) {
      ++big;
    } else {
      grid.insert(static_cast<int>(i), lo, hi);
    }
  }
  Eigen::Vector2d at = Eigen::Vector2d::Zero();
  const size_t n = grid.maxPerCell(&at) + big;
  if (n <= kMaxStackedPolygons) return;
  char b[200];
  std::snprintf(b, sizeof b, ": %zu %s over one place (bounding boxes sharing the %.1f m cell at x %.1f, y %.1f), more than the %zu a map may stack",
                n, key, kStackCell, at.x(), at.y(), kMaxStackedPolygons);
  throw InputError(where + b);
}

}  // namespace

std::vector<Polygon3> polygonsFromJson(const json& j, const std::string& where) {
  const char* key = j.contains("polygons") ? "polygons" : (j.contains("surfaces") ? "surfaces" : nullptr);
  if (!j.is_object() || !key) throw InputError(where + ": expected an object with a \"polygons\" (or \"surfaces\") list");
  const json& list = j[key];
  if (!list.is_array()) throw InputError(where + ": \"" + key + "\" must be a list");
  if (list.size() > kMaxMapPolygons) {
    throw InputError(where + ": " + std::to_string(list.size()) + " polygons, more than the " + std::to_string(kMaxMapPolygons) +
                     " a map may hold");
  }
  std::vector<Polygon3> out;
  std::set<long long> ids;
  for (size_t i = 0; i < list.size(); ++i) {
    const json& e = list[i];
    const std::string w = where + ": " + key + "[" + std::to_string(i) + "]";
    if (!e.is_object()) throw InputError(w + ": expected an object");
    if (e.contains("confirmed") && e["confirmed"].is_boolean() && !e["confirmed"].get<bool>()) continue;  // tentative map polygon
    const json* verts = e.contains("vertices") ? &e["vertices"] : (e.contains("polygon") ? &e["polygon"] : nullptr);
    if (!verts || !verts->is_array()) throw InputError(w + ": missing \"vertices\" list");
    if (verts->size() > kMaxPolygonVertices) {
      throw InputError(w + ": " + std::to_string(verts->size()) + " vertices, more than " + std::to_string(kMaxPolygonVertices));
    }
    Polygon3 p;
    for (size_t k = 0; k < verts->size(); ++k) {
      const std::string wk = w + ".vertices[" + std::to_string(k) + "]";
      p.vertices.push_back(vec3((*verts)[k], wk));
      if (!(p.vertices.back().cwiseAbs().maxCoeff() <= kMaxMapCoordinate)) throw InputError(wk + ": coordinate outside [-1e4, 1e4] m");
    }
    if (p.vertices.size() < 3) throw InputError(w + ": fewer than 3 vertices");
    if (!e.contains("id") || !validId(e["id"])) throw InputError(w + ".id: expected a non-negative integer (unique in the map)");
    if (!ids.insert(e["id"].get<long long>()).second) throw InputError(w + ".id: duplicate id " + e["id"].dump());
    p.id = e["id"].get<int>();
    // Plane: given, or Newell's normal through the centroid.
    Eigen::Vector3d n = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < p.vertices.size(); ++k) {
      const auto& a = p.vertices[k];
      const auto& b = p.vertices[(k + 1) % p.vertices.size()];
      n += Eigen::Vector3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()), (a.x() - b.x()) * (a.y() + b.y()));
      c += a;
    }
    c /= static_cast<double>(p.vertices.size());
    if (e.contains("normal")) n = vec3(e["normal"], w + ".normal");
    if (!(n.norm() > 0)) throw InputError(w + ": degenerate polygon (zero area)");
    n.normalize();
    const bool flipped = n.z() < 0;
    if (flipped) n = -n;
    p.normal = n;
    if (e.contains("offset") && !e["offset"].is_number()) throw InputError(w + ".offset: expected a number");
    p.offset = e.contains("offset") ? (flipped ? -1.0 : 1.0) * e["offset"].get<double>() : n.dot(c);
    double off_plane = 0.0;
    for (const auto& v : p.vertices) off_plane = std::max(off_plane, std::abs(n.dot(v) - p.offset));
    if (!(off_plane <= kMaxPlaneDistance)) {
      char b[160];
      std::snprintf(b, sizeof b, ": a vertex is %.3g m off the polygon's plane (at most %.3g m)", off_plane, kMaxPlaneDistance);
      throw InputError(w + b);
    }
    const mapping::PolygonDefect defect = mapping::checkPolygon(p, M_PI / 2);
    if (defect == mapping::PolygonDefect::SelfIntersecting) throw InputError(w + ": self-intersecting outline (seen from above)");
    if (defect != mapping::PolygonDefect::None) throw InputError(w + ": " + mapping::toString(defect));
    p.area = std::abs(signedAreaXY(p.vertices)) / std::max(1e-9, std::abs(n.z()));
    if (signedAreaXY(p.vertices) < 0) std::reverse(p.vertices.begin(), p.vertices.end());
    out.push_back(std::move(p));
  }
  checkStacking(out, where, key);
  return out;
}

std::vector<Polygon3> readPolygonsJson(const std::string& path) {
  const std::string text = io::readTextFile(path, "map file");
  return polygonsFromJson(io::parseJson(text, path), path);
}

json polygonsToJson(const std::vector<Polygon3>& polygons) {
  json list = json::array();
  for (const auto& p : polygons) {
    json v = json::array();
    for (const auto& q : p.vertices) v.push_back({q.x(), q.y(), q.z()});
    list.push_back({{"id", p.id}, {"normal", {p.normal.x(), p.normal.y(), p.normal.z()}}, {"offset", p.offset}, {"vertices", v}});
  }
  return {{"polygons", list}};
}

void writePolygonsJson(const std::vector<Polygon3>& polygons, const std::string& path) {
  writeFileAtomic(path, polygonsToJson(polygons).dump(1) + "\n");
}

}  // namespace polygmap
