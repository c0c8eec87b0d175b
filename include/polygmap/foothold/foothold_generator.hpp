#pragma once
/// @file Foothold generation from the polygon map (the paper's "Optimal Foothold" section), on
/// raster images: rasterise each polygon's convex hull at g_res, keep the cells within g_range
/// of the base, take the highest surface per cell, drop cells above z_foot + g_z, split into
/// height layers, erode every layer by the foot, and pick p* (nearest the base, higher than
/// z_foot + delta_foot) and p** (the next higher one).
///
/// With centring along the heading (the default), p* moves along the heading to the middle of its
/// run of eroded cells, refined to the polygons' exact edges (not the run's cell centres, up to
/// half a cell inside them). A run of eroded cells that the range window
/// |x|, |y| <= g_range cuts is no candidate: the window is not a tread edge, so that run's middle
/// is not the surface's.
///
/// Frames: the raster is the gravity-aligned base frame "base_yaw" — origin at the base, x along
/// the robot heading psi_base, y left, z = world z. It equals the paper's base_link when the
/// base is level and keeps treads horizontal when the torso pitches. Heights are world z.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "polygmap/core/foot.hpp"
#include "polygmap/core/param_registry.hpp"
#include "polygmap/core/polygon.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/foothold/foothold_params.hpp"

namespace polygmap::foothold {


/// One foothold candidate (p* or p**).
struct FootholdCandidate {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< sole-rectangle centre on the surface, world, m
  Eigen::Vector2d position_base = Eigen::Vector2d::Zero();  ///< the same in base_yaw (x fwd, y left), m
  Eigen::Vector3d nearest_cell = Eigen::Vector3d::Zero();   ///< the paper's p*: the eroded cell nearest the base, world
  double yaw = 0.0;            ///< foot heading (world) the erosion assumed: the robot heading, rad
  int layer = -1;              ///< index into FootholdResult::layers
  double edge_distance = 0.0;  ///< from the candidate to the nearest edge of its layer (tread edge), m
  double foot_margin = 0.0;    ///< from the foot rectangle to the nearest tread edge (~ +-g_res/2), m
};

/// One height layer L_k: its height range, cells and the cells left after erosion.
struct FootholdLayer {
  double z_min = 0.0, z_max = 0.0;  ///< world z range of its cells, m
  int cells = 0, eroded_cells = 0;
  /// The margin ahead of the toe and behind the heel its erosion used, m: margin_along_preferred
  /// when a foot with it fits somewhere on the layer, else margin_along (0 for square erosion).
  double margin_along = 0.0;
  cv::Mat1b mask;    ///< 255 = cell in the layer
  cv::Mat1b eroded;  ///< 255 = a foot centred here is fully on the layer
};

/// The result of one foothold generation. Rasters: row = y, column = x of base_yaw, cell (r, c)
/// centred at ((c - half) g_res, (r - half) g_res).
struct FootholdResult {
  std::optional<FootholdCandidate> primary;    ///< p* (empty: "none", see reason)
  std::optional<FootholdCandidate> secondary;  ///< p**: the next higher candidate
  double theta_rel = 0.0;   ///< atan2(y(p*) - y_base, x(p*) - x_base) - psi_base in [-pi, pi], rad
  std::string reason;       ///< empty when p* exists, else why there is no safe foothold
  double z_foot = 0.0;      ///< lowest sole corner, world z, m
  Pose T_world_base_yaw;    ///< the raster frame
  double g_res = 0.01;
  int half = 0;             ///< raster is (2 half + 1) cells square
  int polygons_used = 0, polygons_rejected = 0;
  cv::Mat1f height;         ///< P_max_filtered: highest surface per cell, world z; NaN = none
  std::vector<FootholdLayer> layers;
  cv::Mat1b eroded;             ///< P_eroded: union of the eroded layers
  cv::Mat1b sole_layer;         ///< cells with |z - z_foot| <= Delta_foot
  cv::Mat1b sole_layer_eroded;  ///< ... eroded separately (where the stance foot can stay)

  /// True when p* exists.
  bool found() const { return primary.has_value(); }
  /// Centre of raster cell (row, col) in base_yaw (x forward, y left), m.
  Eigen::Vector2d cellCentre(int row, int col) const { return {(col - half) * g_res, (row - half) * g_res}; }
};

/// Generates footholds from map polygons (world frame) for a robot at T_world_base whose lowest
/// sole corner is at z_foot (world z).
class FootholdGenerator {
 public:
  /// Builds the erosion kernels for the sole rectangle `foot` and the margins of `params`.
  FootholdGenerator(const FootholdParams& params, const FootGeometry& foot);

  /// z_foot given directly (the minimum of the toe and heel heights, world z).
  FootholdResult generate(const std::vector<Polygon3>& polygons, const Pose& T_world_base, double z_foot) const;
  /// z_foot = min over the 8 sole corners of both soles (poses of the sole frames in the world).
  FootholdResult generate(const std::vector<Polygon3>& polygons, const Pose& T_world_base, const Pose& T_world_left_sole,
                          const Pose& T_world_right_sole) const;

  /// The foot-sized (or square) erosion kernel: 255 where a cell must be in the layer; centre =
  /// the foot centre; columns along the heading.
  const cv::Mat1b& kernel() const { return kernel_.mask; }
  /// The same with margin_along_preferred ahead and behind (empty when that is not larger than
  /// margin_along, or for square erosion).
  const cv::Mat1b& preferredKernel() const { return preferred_.mask; }

 private:
  struct Rect { int dr0, dr1, dc0, dc1; };
  /// An erosion kernel and its decomposition into axis-aligned rectangles.
  struct Kernel {
    Kernel() = default;
    explicit Kernel(cv::Mat1b k);
    cv::Mat1b mask;
    std::vector<Rect> rects;
  };
  static cv::Mat1b erode(const cv::Mat1b& mask, const Kernel& kernel);

  FootholdParams params_;
  FootGeometry foot_;
  Kernel kernel_, preferred_;
};

}  // namespace polygmap::foothold
