#pragma once
/// @file The step judge's ground truth, shared by both robots the closed loop drives: the
/// scene's solids as point-in-solid and top-surface queries, and where a sole lands and how much
/// of it is supported. World frame (the scene's), metres.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/foot.hpp"
#include "polygmap/core/pose.hpp"
#include "sim/scene.hpp"

namespace polygmap::sim {

/// The scene's solids as point-in-solid tests (how deep a point is inside, and which solid) and
/// top-surface lookups.
class SolidChecker {
 public:
  explicit SolidChecker(const Scene& scene);
  /// Depth of p inside the deepest solid (<= 0: outside); `name` = that solid.
  double depth(const Eigen::Vector3d& p, const std::string** name) const;
  /// Height of the topmost solid surface under (x, y) and its surface id (nullopt: nothing).
  std::optional<std::pair<double, int>> top(const Eigen::Vector2d& xy) const;

 private:
  const Scene& scene_;
  double z_top_ = 0.0;
};

/// Sole-frame sample points of the sole rectangle (nx along, ny across), its edges included.
std::vector<Eigen::Vector3d> soleGrid(const FootGeometry& f, int nx, int ny, double z);

/// The centres of an nx x ny partition of the sole into equal cells: the fraction of them on a
/// surface is the fraction of the sole's area on it (to one cell).
std::vector<Eigen::Vector3d> soleCells(const FootGeometry& f, int nx, int ny);

/// The centre of the sole rectangle (world) for a sole pose.
Eigen::Vector3d soleCentre(const FootGeometry& f, const Pose& sole);

/// Where a sole at `sole_xy` (its x, y and yaw; z ignored) comes to rest coming down: the highest
/// true surface under a 9 x 5 grid of the sole (nullopt: nothing under it).
std::optional<double> landingHeight(const SolidChecker& solids, const FootGeometry& f, const Pose& sole_xy);

/// The judgement of a sole resting at height z_land with `sole_xy`'s x, y and yaw.
struct SoleSupport {
  double support = 0.0;  ///< fraction of the sole area on a surface within `tolerance` below z_land (1 x 1.2 cm cells)
  int surface_id = 0;    ///< true surface under the sole centre (0: none)
};
SoleSupport soleSupport(const SolidChecker& solids, const FootGeometry& f, const Pose& sole_xy, double z_land, double tolerance);

}  // namespace polygmap::sim
