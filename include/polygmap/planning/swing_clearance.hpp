#pragma once
/// @file Swept-volume edge clearance of the swing foot against the polygon map, and the lowest
/// swing profile that achieves it (beyond the paper: its outdoor trials caught a toe on a nosing).
///
/// Terrain model (world frame): every map polygon is the top of a solid that extends downwards
/// from its plane (conservative: the space under a nosing counts as solid, since the map cannot
/// see it). Its boundary edges are the stair edges — tread front edges (nosings) included.
///
/// Swing foot: the sole rectangle (FootGeometry length x width, toe and heel) extruded upwards by
/// `box_height` (the toe cap / heel counter). While the foot moves horizontally (0 < u < 1 in
/// swingProgress) it must, for every edge e not belonging to a polygon whose top the footprint
/// is wholly over (a foot over a surface cannot catch that surface's own boundary):
///   * keep a 3D distance >= c to e: with d_h the horizontal distance footprint-edge and
///     r = sqrt(c^2 - d_h^2), the sole is at z >= z_e + r (passing over the edge) or the box top
///     at z + box_height <= z_e - r (passing below it, beside a riser);
///   * never be below the top of a polygon its footprint overlaps (no penetration).
/// While it only moves vertically (the lift delay and the landing, u = 0 or 1) only the
/// no-penetration rule applies: the rest placement's distance to the risers is the foothold
/// margin, not the swing clearance.
///
/// Since the profile is affine in the apex (z(t) = alpha(t) + beta(t) z_apex) and the footprint
/// path does not depend on it, each sample and edge gives a forbidden open interval of z_apex;
/// the lowest apex is the smallest value >= the minimum that lies in none of them (exact for
/// the samples; the samples are at most `sample_spacing` apart along the footprint path and the
/// clearance is inflated by `sampling_margin` to cover the gaps). That is done for each lift
/// delay rho in a small set whose horizontal speed stays within max_horizontal_speed, keeping
/// the lowest apex (ties: the smallest rho).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/foot.hpp"
#include "polygmap/core/polygon.hpp"
#include "polygmap/mapping/box_grid.hpp"
#include "polygmap/planning/swing.hpp"

namespace polygmap::planning {

/// The stair edges of a polygon map: each polygon's XY ring, height and boundary segments, and
/// their bounding boxes in a spatial index (mapping::BoxGrid), so that a query's work grows with
/// the surfaces near it rather than with the map. The answers are those of a scan over every
/// surface in index order (tests/planning/terrain_index_test.cpp).
class StairTerrain {
 public:
  /// One walkable polygon of the map and its XY outline.
  struct Surface {
    int index = -1;  ///< into the polygons given
    int id = -1;     ///< Polygon3::id
    std::vector<Eigen::Vector2d> ring;  ///< XY, CCW
    const Polygon3* polygon = nullptr;
    Eigen::Vector2d lo, hi;  ///< XY bounding box
  };
  /// Keeps valid, upward-facing polygons (the references must outlive the terrain), indexed in
  /// cells of at least `min_cell` m (PlanningParams::index_cell).
  explicit StairTerrain(const std::vector<Polygon3>& polygons, double min_cell = 0.5);

  /// The polygons kept.
  const std::vector<Surface>& surfaces() const { return surfaces_; }
  /// Height of surface k's plane at (x, y).
  double height(int k, const Eigen::Vector2d& p) const;
  /// Index of the highest surface containing p (of equally high ones the first), or -1.
  int surfaceAt(const Eigen::Vector2d& p) const;
  /// Indices of surfaces whose bounding box meets [lo, hi] inflated by `margin`, ascending.
  std::vector<int> near(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double margin) const;
  /// The index's cell size, m: min_cell, or larger where the surfaces' boxes would fill too
  /// many cells (mapping::BoxGrid::cellFor: a hostile map's kilometre-long slivers).
  double indexCell() const { return index_.cell(); }

 private:
  std::vector<Surface> surfaces_;
  mapping::BoxGrid index_;
};

/// Parameters of the clearance search.
struct ClearanceParams {
  double clearance = 0.03;        ///< swing_clearance c, m
  double box_height = 0.04;       ///< foot box height above the sole (toe cap / heel counter), m
  double min_lift = 0.02;         ///< apex at least this above the higher end of the swing, m
  double max_lift = 0.30;         ///< ... and at most this (else no plan), m
  double sample_spacing = 0.005;  ///< largest footprint travel between samples, m
  double sampling_margin = 0.002; ///< clearance inflation covering the gaps between samples, m
  double penetration_tolerance = 0.002;  ///< the sole may be this far below a surface it overlaps, m
  /// Horizontal swing speed limit: a lift delay rho is only tried when the horizontal motion
  /// over t_step = (1 - rho) T stays at or below this (rho = 0 is always tried), m/s.
  double max_horizontal_speed = 2.0;
  std::vector<double> rho_candidates{0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};  ///< lift delays tried
};

/// One swing: sole origins (world) and yaws at lift-off and touchdown, phase durations.
struct SwingRequest {
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), end = Eigen::Vector3d::Zero();
  double yaw_start = 0.0, yaw_end = 0.0;
  double t_lift = 0.3, t_land = 0.3;
};

/// The result: the profile, lift delay and the clearance achieved.
struct SwingSolution {
  bool ok = false;
  std::string reason;           ///< why not, when !ok
  SwingProfile profile;         ///< z_apex = the lowest apex found
  double rho = 0.0;             ///< lift delay fraction (swingProgress)
  double min_clearance = 1e9;   ///< smallest 3D distance box-edge while moving (edges within 0.15 m; 1e9: none), m
  int nearest_surface = -1;     ///< Polygon3::id of the polygon owning that edge (-1: none near)
  double lift = 0.0;            ///< z_apex - max(z_start, z_land), m
};

/// Position and yaw of the swing sole at time t (0..T) for a solved swing.
Eigen::Vector3d swingPosition(const SwingRequest& req, const SwingSolution& sol, double t);
double swingYaw(const SwingRequest& req, const SwingSolution& sol, double t);

/// Finds the lowest swing profile whose swept foot box clears every stair edge by c.
class SwingClearanceSolver {
 public:
  /// A solver with `params` for the sole rectangle `foot`.
  SwingClearanceSolver(const ClearanceParams& params, const FootGeometry& foot) : params_(params), foot_(foot) {}
  /// The lowest profile and lift delay whose swept foot box clears every edge of `terrain` by
  /// the clearance (see the file comment); !ok with the reason when no apex within max_lift does.
  SwingSolution solve(const StairTerrain& terrain, const SwingRequest& req) const;
  /// The clearance of a given profile and delay (what solve reports), for checking.
  double clearanceOf(const StairTerrain& terrain, const SwingRequest& req, const SwingSolution& sol, int* nearest = nullptr) const;

 private:
  ClearanceParams params_;
  FootGeometry foot_;
};

}  // namespace polygmap::planning
