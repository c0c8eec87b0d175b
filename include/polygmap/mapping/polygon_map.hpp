#pragma once
/// @file The polygon map: world-frame walkable polygons fused across depth frames (the paper's
/// "Polygon Map"), with the reference implementation's weaknesses fixed: true-union merging,
/// height-drift correction, pruning of spurious polygons and a spatial index.

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "polygmap/core/camera.hpp"
#include "polygmap/core/depth_image.hpp"
#include "polygmap/core/param_registry.hpp"
#include "polygmap/core/polygon.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/mapping/box_grid.hpp"
#include "polygmap/mapping/depth_view.hpp"
#include "polygmap/mapping/edge_registration.hpp"
#include "polygmap/mapping/map_params.hpp"
#include "polygmap/mapping/polygon_ops.hpp"

namespace polygmap::mapping {


/// Per-cell votes of the frames that observed a map polygon (merge_shape "vote"): a raster of
/// vote_res cells aligned to the world XY grid, cell (i, j) = [(x0 + i) res, (x0 + i + 1) res) x
/// [(y0 + j) res, ...). `inside` counts frames whose polygon covered the cell (and whose depth
/// agreed), `seen` every frame that voted on it; row-major, `height` rows of `width`.
struct VoteRaster {
  int x0 = 0, y0 = 0, width = 0, height = 0;
  std::vector<uint16_t> inside, seen;
  /// The consensus per cell (255: inside in >= vote_threshold of its votes, else 0), kept up to
  /// date where a frame voted; empty until the first outline.
  std::vector<uint8_t> keep;
  /// A cell well inside the traced region at the last outline (world cell indices), from which
  /// the next frame re-traces it; none when `has_anchor` is false.
  int anchor_x = 0, anchor_y = 0;
  bool has_anchor = false;
  double anchor_area = 0.0;  ///< the region's area then, cells^2 (its outer border's)
  /// The last outline's region border (world cell indices x, y per point, findContours' form)
  /// and that border simplified and grown to the cells' outer edges (world XY, m), before the
  /// sub-cell move: the next frame with the same border reuses it.
  std::vector<int> border;
  Ring2 grown;
  /// True before the first vote (no cells).
  bool empty() const { return width <= 0 || height <= 0; }
};

/// One fused surface of the map, in the world frame.
struct MapPolygon {
  int id = -1;
  /// Outline with vertex z on the fused plane; `stamp` = last seen, `id` = the map id, `area` =
  /// XY area of the outline, `inlier_ratio`/`rms_residual` of the latest observation.
  Polygon3 polygon;
  Ring2 outline;              ///< XY outline, CCW
  int observations = 0;       ///< frames it was seen in
  Timestamp first_seen = 0.0;
  Timestamp last_seen = 0.0;
  double weight = 0.0;        ///< accumulated observed area (plane-averaging weight), m^2
  int contradictions = 0;     ///< consecutive frames that saw through it
  bool confirmed = false;     ///< seen in >= confirm_observations frames
  VoteRaster votes;           ///< merge_shape "vote": the frames' votes (empty otherwise)

  // Book-keeping (XY bounding box, as in the spatial index; frame it was last touched in).
  Eigen::Vector2d bb_min = Eigen::Vector2d::Zero(), bb_max = Eigen::Vector2d::Zero();
  uint64_t last_frame = 0;
};

/// One frame's input: the world polygons perception produced, plus optional context.
struct MapFrame {
  Timestamp stamp = 0.0;
  std::vector<Polygon3> polygons;     ///< world frame, as perception outputs them
  std::optional<Pose> T_world_base;   ///< robot base pose: enables dropping polygons far behind
  std::optional<DepthView> view;      ///< enables the see-through contradiction test
};

/// A frame polygon the map refused (MapUpdateStats::rejections).
struct RejectedPolygon {
  int index = -1;                             ///< into MapFrame::polygons
  PolygonDefect reason = PolygonDefect::None;  ///< why (toString(reason) says it in words)
  double area = 0.0;                          ///< the polygon's area as perception gave it (Polygon3::area), m^2
};

/// Wall time of the parts of one PolygonMap::addFrame, ms (the steps of its doc comment).
struct MapTimings {
  double validate = 0.0;   ///< 1. the frame's polygons validated and normalised
  double associate = 0.0;  ///< 2. association with the map (spatial index, XY overlaps)
  double xy_offset = 0.0;  ///< 2b. the odometry's XY offset from the frame's drop-off edges
  double drift = 0.0;      ///< 3. height drift estimated and removed
  double merge = 0.0;      ///< 4. merge and create, less the two parts below (planes, unions, index)
  double vote = 0.0;       ///< ... the frames' votes into the polygons' rasters (merge_shape "vote")
  double outline = 0.0;    ///< ... the voted outlines: consensus, contour, simplification, sub-cell edges
  double prune = 0.0;      ///< 5. see-through, unconfirmed timeout, far sweep
  double total = 0.0;      ///< the whole addFrame
};

/// What one addFrame did.
struct MapUpdateStats {
  int input = 0, accepted = 0, rejected = 0;
  std::array<int, kPolygonDefects> rejected_by{};  ///< indexed by PolygonDefect (None stays 0)
  /// Every refused polygon of the frame, in input order (not summed in PolygonMap::totals()).
  std::vector<RejectedPolygon> rejections;
  int merged = 0, created = 0;
  int drift_pairs = 0;
  double drift = 0.0;                ///< height drift removed from the frame, m (frame z - map z)
  double drift_estimate = 0.0;       ///< the frame's estimate (removed unless settling), m
  /// The frame's difference where the robot stands (MapParams::drift_tilt_scale; without a base
  /// pose or with scale 0 the estimate above): what odometryHeightOffset low-passes, m
  double drift_at_robot = 0.0;
  int xy_samples = 0;                ///< drop-off edge samples matched to a map edge (XY offset)
  int xy_rank = 0;                   ///< XY directions they observed (0, 1 or 2)
  Eigen::Vector2d xy_estimate = Eigen::Vector2d::Zero();  ///< the frame's XY offset (observed part), m
  int removed_unconfirmed = 0, removed_seen_through = 0, removed_far = 0;
  int candidates_examined = 0;       ///< map polygons looked at (O(nearby) witness)
  int voted_cells = 0;               ///< raster cells the frame voted on (merge_shape "vote")
  /// Raster cells the voted outlines looked at: the consensus where the frame voted, the
  /// regions' borders followed, or whole rasters where one was scanned for its largest region.
  int outline_cells = 0;
  MapTimings timings;                ///< this frame's (totals(): the sums)
};

/// The polygon map (world frame). Each frame: validate, associate by XY overlap and mean height
/// difference, estimate and remove the frame's height drift (area-weighted least squares, closed
/// form: delta = sum(A_k d_k) / sum(A_k); not removed while the map settles, see
/// MapParams::drift_settle_time), merge (union or convex hull; area-weighted plane),
/// create new polygons, then prune (unconfirmed timeout, see-through, far behind).
class PolygonMap {
 public:
  /// An empty map with `params`.
  explicit PolygonMap(const MapParams& params = {});

  /// Adds one frame. Throws InputError for a non-finite or backwards stamp.
  MapUpdateStats addFrame(const MapFrame& frame);

  /// The map's polygons (world frame) sorted by id; confirmed ones only unless `all`.
  std::vector<Polygon3> polygons(bool all = false) const;
  /// Every map polygon, confirmed or not, by id (world frame), and how many there are.
  const std::map<int, MapPolygon>& entries() const { return polys_; }
  size_t size() const { return polys_.size(); }
  /// Map polygons whose bounding box meets the XY box (via the spatial index).
  std::vector<const MapPolygon*> query(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;

  /// Height of the frames' (odometry) frame above the map's where the robot stands, m: the
  /// frames' differences at the robot (MapUpdateStats::drift_at_robot, MapParams::drift_tilt_scale)
  /// low-passed with MapParams::drift_smoothing_time (0 before any). The map keeps its heights
  /// where it first measured them and moves each frame onto them; a planner that works with the
  /// current odometry poses adds this to the map's heights (else a foot targets a tread as high
  /// as the map saw it, off by all the odometry's vertical drift since).
  double odometryHeightOffset() const { return odometry_offset_; }
  /// Where the current odometry sees the map's edges minus where the map has them, world XY, m:
  /// the frames' drop-off edge estimates (edge_registration.hpp) low-passed with
  /// MapParams::xy_smoothing_time, each direction updated only when a frame observes it (a
  /// straight flight's nosings say nothing along themselves). The map's outlines are not moved
  /// (they follow the frames through vote_memory, a second or two behind); a planner working with
  /// the current odometry poses adds this to the map's XY, as it adds the height offset.
  const Eigen::Vector2d& odometryXYOffset() const { return odometry_xy_offset_; }
  /// Both offsets as one translation (x, y: odometryXYOffset, z: odometryHeightOffset): a point
  /// of the map is at map + odometryOffset() in the current odometry frame.
  Eigen::Vector3d odometryOffset() const {
    return {odometry_xy_offset_.x(), odometry_xy_offset_.y(), odometry_offset_};
  }

  /// Totals since construction.
  const MapUpdateStats& totals() const { return totals_; }
  /// The parameters; clear() forgets every polygon, both odometry offsets and the totals.
  const MapParams& params() const { return params_; }
  void clear();

 private:
  struct Obs;
  struct Pair;
  void indexInsert(MapPolygon& m);
  void indexErase(const MapPolygon& m);
  template <class F> void forEachNear(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, F&& f) const;
  bool associate(const Obs& o, const MapPolygon& m, double max_dz, Pair& out) const;
  void mergeInto(const Obs& o, std::vector<int> targets, Timestamp stamp);
  int create(const Obs& o, Timestamp stamp);
  void setOutline(MapPolygon& m, Ring2 outline);
  // merge_shape "vote": grow m's raster to the frame polygon's box, vote, contour. Empty ring:
  // no cell passes, or (`overflow`, votes untouched) the raster would exceed vote_max_cells.
  Ring2 vote(MapPolygon& m, const Obs& o, bool& overflow);
  static void addVotes(VoteRaster& dst, const VoteRaster& src);
  void erase(int id);
  void seeThrough(const DepthView& v, MapUpdateStats& s);
  void sweepFar(const Pose& T_world_base, MapUpdateStats& s);
  void estimateXYOffset(const std::vector<Obs>& obs, const std::vector<std::vector<Pair>>& pairs, const DepthView& v,
                        Timestamp stamp, MapUpdateStats& s);

  MapParams params_;
  std::map<int, MapPolygon> polys_;
  BoxGrid index_;  // the polygons' bounding boxes by id (cells of params_.index_cell)
  std::deque<std::pair<int, Timestamp>> tentative_;  // (id, first seen) in creation order
  std::unordered_map<int, int> redirect_;            // merged-away id -> surviving id (this frame)
  MapUpdateStats totals_;
  int next_id_ = 1;
  uint64_t frame_ = 0;
  int sweep_cursor_ = 0;
  Timestamp last_stamp_ = -1.0;
  // The frame being added (for the votes' visibility test): its depth view (null without an image),
  // and its removed drift.
  const DepthView* frame_view_ = nullptr;
  double frame_drift_ = 0.0;
  MapUpdateStats* frame_stats_ = nullptr;  // the frame's stats (vote() adds its cells and times)
  Timestamp first_stamp_ = -1.0;  // the map's first frame with polygons (drift settling), < 0: none yet
  double odometry_offset_ = 0.0;  // see odometryHeightOffset()
  Timestamp offset_stamp_ = -1.0;  // its latest update (from the first frame with polygons)
  Eigen::Vector2d odometry_xy_offset_ = Eigen::Vector2d::Zero();  // see odometryXYOffset()
  Timestamp xy_stamp_ = -1.0;     // its latest update, < 0: none yet
  // estimateXYOffset's scratch, reused across frames
  std::vector<EdgeSample> xy_samples_;
  std::vector<OutlineEdge> xy_edges_;
  std::vector<EdgeConstraint> xy_constraints_;
};

}  // namespace polygmap::mapping
