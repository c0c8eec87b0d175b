#pragma once
// Internal to the mapping library: the validated frame polygon PolygonMap works on.
#include "polygmap/mapping/polygon_map.hpp"

namespace polygmap::mapping {

// A validated frame polygon (plane normalised with n_z > 0, outline CCW), drift removed.
struct PolygonMap::Obs {
  Ring2 ring;
  Eigen::Vector3d n;
  double d = 0.0;
  double area = 0.0;
  Eigen::Vector2d lo, hi;
  const Polygon3* src = nullptr;
};

}  // namespace polygmap::mapping
