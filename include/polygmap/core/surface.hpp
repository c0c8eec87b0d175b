#pragma once
/// @file Ground-truth walkable surfaces of a scene (tread tops, landings, floor).

#include <string>
#include <vector>

#include "polygmap/core/polygon.hpp"

namespace polygmap {

/// How a surface looks to a depth sensor: matte (normal returns), dark (absorptive: dropouts),
/// glossy (specular: some dropouts).
enum class SurfaceMaterial { Matte, Dark, Glossy };

/// "matte", "dark" or "glossy".
const char* toString(SurfaceMaterial m);
/// Parses "matte" | "dark" | "glossy"; returns false for anything else.
bool parseSurfaceMaterial(const std::string& s, SurfaceMaterial& out);

/// One walkable surface of the ground truth: its top polygon in the world frame (CCW from
/// above, horizontal for stairs), height, id (> 0; 0 is reserved for "no surface" in label
/// images) and material.
struct Surface {
  int id = 0;
  std::string name;          ///< "floor", "tread_3", "landing_1", ...
  Polygon3 polygon;          ///< world frame; polygon.id == id
  double height = 0.0;       ///< top height, m (world z)
  SurfaceMaterial material = SurfaceMaterial::Matte;
};

}  // namespace polygmap
