#pragma once
/// @file Parameters of the polygon map (config section "mapping"), header-only so the config
/// loader can register them without linking the mapping library.

#include <string>

#include "polygmap/core/param_registry.hpp"

namespace polygmap::mapping {

/// Parameters of the polygon map (config section "mapping").
struct MapParams {
  // --- association and merging
  /// merge_dis_thresh: largest mean height difference over the XY overlap for a frame polygon to
  /// be the same surface as a map polygon, m. Must exceed the expected height drift per frame
  /// (3 cm) plus noise and stay below half the lowest riser (0.10 m) so two treads never merge.
  double merge_dis_thresh = 0.05;
  double min_overlap_area = 0.002;   ///< smallest XY overlap that associates, m^2
  double min_overlap_ratio = 0.05;   ///< ... and at least this fraction of the smaller polygon
  double max_normal_angle_deg = 10;  ///< largest angle between the two planes' normals, deg
  /// Merged outline: "vote" (consensus of the observations, see below), "union" (true polygon
  /// union: the largest extent of all frames) or "convex_hull" (the reference implementation).
  std::string merge_shape = "vote";
  // --- voted outline ("vote"): per map polygon an occupancy raster at vote_res. Every frame
  // that observes the polygon votes "inside" on the cells its polygon covers (unless the depth
  // image sees through the plane there), "outside" on cells in view that are seen through or lie
  // within vote_margin of its polygon (src/mapping/polygon_map_vote.cpp has the exact rule). The
  // outline is the region of cells inside in at least vote_threshold of their votes, contoured.
  double vote_res = 0.01;            ///< cell size of the vote raster, m
  double vote_threshold = 0.5;       ///< a cell is in the outline when inside in >= this fraction of its votes
  double vote_margin = 0.05;         ///< a frame votes "outside" on cells up to this beyond its polygon, m
  /// ... except cells that project within this many pixels of the image border: there the frame's
  /// polygon ends because the image does (its contour lies a few pixels inside the border), not
  /// the surface. Voted out by every frame from a standing robot, such a strip split a tread in
  /// two map polygons 1 cm apart (suite n200 seed 1 case 171). Input pixels; 0: off.
  int vote_border_px = 8;
  /// A cell's plane point whose measured depth is farther than expected by more than this is
  /// seen through (no surface there), m: ~3 sigma of the depth noise at 1.5 m (3.7 mm) plus
  /// pose jitter. Nearer by more than this: occluded, no vote.
  double vote_depth_margin = 0.012;
  /// A cell inside a frame's polygon whose measured depth is nearer than its plane point by more
  /// than this is hidden (outside vote), m: perception's outline reaches past a tread's back edge
  /// (riser pixels near the corner fit the tread plane); smaller than vote_depth_margin since a
  /// point 5 mm behind the riser is only ~7 mm behind it along the ray. Depth noise on a visible
  /// tread costs votes (1.6 sigma at 1 m), not the outline.
  double vote_occlusion_margin = 0.006;
  /// Both margins above are at least this many sigma of the depth view's noise at the cell's
  /// plane depth (DepthView::noise_sigma_a/b; the pipeline passes the sensor's model,
  /// perception.ransac.noise_sigma_a/b): 12 mm is 3 sigma at 1.5 m, 0.6 sigma at 4 m, where
  /// noise alone made every far cell's vote a coin toss and the far floor's consensus a dither
  /// of thousands of outline vertices. 0: the fixed margins.
  double vote_noise_sigmas = 3.0;
  int vote_max_cells = 1000000;      ///< larger rasters fall back to the union (memory bound)
  /// A cell's votes cover about its last vote_memory..2 vote_memory observations (at vote_memory
  /// votes both counts are halved; 0: every vote counts forever). The odometry drifts in XY
  /// (LIO: a random walk) and the map is not re-registered in XY: an outline voted by the whole
  /// history lies where the older frames saw the tread, up to centimetres from where the current
  /// pose sees it, and the feet are placed by the current pose.
  int vote_memory = 30;
  /// Each outline edge is moved to where the cells' fraction inside crosses vote_threshold
  /// between cell centres (src/mapping/vote_outline.cpp), instead of lying on the cells' outer
  /// edges (up to half a cell off).
  bool vote_subcell = true;
  double simplify_distance = 0.003;  ///< merged outline: drop vertices within this of a straight line, m
  int max_weight_frames = 30;        ///< a map plane weighs at most this many frames' worth of area
  /// Published outlines are shrunk by this, m: the union of many noisy outlines is biased
  /// outward by about the extreme of the boundary noise (0 = publish the union as is).
  double publish_shrink = 0.0;
  // --- input rejection
  double min_area = 0.002;           ///< frame polygons smaller than this are ignored, m^2
  double max_tilt_deg = 20;          ///< frame polygons steeper than this are not walkable, deg
  // --- height drift
  bool correct_drift = true;         ///< estimate and remove each frame's height drift
  double max_drift = 0.08;           ///< larger drift estimates are clamped to this, m
  double drift_min_overlap = 0.01;   ///< total associated overlap needed to estimate drift, m^2
  /// For this long after the map's first frame no drift is removed, s: the odometry has not
  /// drifted yet, so the map's height reference becomes the average of those frames. Removing
  /// each frame's drift from the first on (the reference, 0) corrects every frame to the map, so
  /// the map keeps its first frame's height error for good (camera pose jitter: ~5 mm on the far
  /// floor that dominates the estimate's area weights).
  double drift_settle_time = 1.0;
  /// Time constant of PolygonMap::odometryHeightOffset (a low-pass of the frames' drift
  /// estimates), s: each frame's estimate is off by its camera pose's jitter (sd ~5 mm), the
  /// odometry drifts by ~1-2 mm/s; 0.5 s leaves ~1 mm of either.
  double drift_smoothing_time = 0.5;
  /// PolygonMap::odometryHeightOffset is the frame-minus-map height where the robot stands, not
  /// the pairs' mean: the difference is fitted as a plane, offset + tilt about the robot's XY
  /// (a camera pitch or roll error of 0.2 deg is 3.5-7 mm at the 1-2 m where a descent's flight
  /// is seen, nothing at the feet), minimising sum A_k r_k^2 + (sum A_k) scale^2 |tilt|^2: the
  /// fitted tilt is the pairs' own times var / (var + scale^2) (var: their area-weighted spread
  /// along it, m^2), half of it where their sd is `scale` (m), none for one pair (the mean).
  /// 0: the pairs' area-weighted mean (the reference's constant). The frame's own correction
  /// stays the mean, which is what matching it to the map needs. Suite n200 seed 1 sole height
  /// error max 5.54 mm -> 3.77 (0.4) / 3.43 (0.2), docs/perception.md.
  double drift_tilt_scale = 0.2;
  // --- XY offset of the odometry against the map (edge_registration.hpp): the map is not
  // re-registered in XY (its outlines follow the frames through vote_memory); what the current
  // frame's drop-off edges say about where the map's edges are is low-passed into
  // PolygonMap::odometryXYOffset, which consumers add to the map as they add the height offset.
  bool estimate_xy_offset = true;    ///< estimate PolygonMap::odometryXYOffset (needs the frames' depth view)
  double xy_min_edge = 0.06;         ///< frame polygon edges shorter than this are not sampled, m
  double xy_spacing = 0.02;          ///< distance between edge samples (and from an edge's ends), m
  int xy_edge_samples = 12;          ///< ... at most this many per edge, spread evenly
  /// The plane is probed this far outside the edge, m: past the perception outline's own
  /// boundary error (a few mm) so a nosing's probe lands beyond it, well inside the tread below.
  double xy_probe = 0.03;
  /// A drop-off: the probe's measured depth is farther than its plane point by more than this,
  /// m (and vote_noise_sigmas sigma(z)); a 0.1 m riser puts the tread below >= ~0.1 m farther.
  double xy_drop_margin = 0.03;
  double xy_max_offset = 0.04;       ///< a sample's map edge must lie within this along its normal, m
  double xy_max_angle_deg = 15;      ///< ... on an outline edge facing within this of the sample's normal
  /// An XY direction is observed when the samples' normals give it at least this information
  /// (sum of (n . v)^2: samples' worth); others keep their previous offset.
  double xy_min_information = 6.0;
  /// Samples farther than this from the first estimate are dropped, m: wider than the spread of
  /// the treads' own offsets (the voted outlines lie on the vote_res raster, each tread's edge up
  /// to a cell off; a 1 cm gate dropped whole treads, and which ones changed from frame to frame).
  double xy_gate = 0.02;
  /// Time constant of odometryXYOffset (a low-pass of the frames' estimates), s: one frame's
  /// estimate carries the perception outline's noise and the camera pose's jitter.
  double xy_smoothing_time = 0.5;
  // --- pruning
  int confirm_observations = 2;      ///< frames a polygon must be seen in to be confirmed
  double confirm_timeout = 1.0;      ///< an unconfirmed polygon older than this is removed, s
  double see_through_margin = 0.05;  ///< depth beyond the polygon by more than this = seen through, m
  /// Fraction of the polygon's sample points (its centroid, and 60 % of the way to every
  /// max(1, n/12)-th of its n vertices), visible or not, seen through in one frame to
  /// contradict it.
  double see_through_fraction = 0.6;
  int see_through_frames = 3;        ///< consecutive contradicting frames that remove a polygon
  double drop_radius = 4.0;          ///< polygons farther than this behind the robot are dropped, m
  int sweep_per_frame = 32;          ///< polygons checked for dropping per frame (amortised)
  // --- spatial index
  double index_cell = 0.5;           ///< cell size of the uniform XY grid hash, m
};


/// Binds the "mapping" section's keys (ranges and docs as in config/default.yaml) to `p`.
inline void registerParams(const ParamRegistry::Scope& s, MapParams& p) {
  s.add("merge_dis_thresh", &p.merge_dis_thresh, 0.001, 0.5,
        "largest mean height difference over the XY overlap to associate, m (> drift + noise, < half the lowest riser)");
  s.add("min_overlap_area", &p.min_overlap_area, 0.0, 1.0, "smallest XY overlap that associates, m^2");
  s.add("min_overlap_ratio", &p.min_overlap_ratio, 0.0, 1.0, "smallest XY overlap as a fraction of the smaller polygon");
  s.add("max_normal_angle_deg", &p.max_normal_angle_deg, 0.0, 90.0, "largest angle between associated planes' normals, deg");
  s.add("merge_shape", &p.merge_shape, {"vote", "union", "convex_hull"},
        "merged outline: vote (consensus of the frames), true polygon union (their maximum), or the reference's convex hull");
  const auto vo = s.scope("vote");
  vo.add("res", &p.vote_res, 0.002, 0.1, "vote raster cell size, m");
  vo.add("threshold", &p.vote_threshold, 0.01, 1.0, "a cell is in the outline when inside in >= this fraction of the frames that voted on it");
  vo.add("margin", &p.vote_margin, 0.0, 1.0, "a frame votes outside on cells in view up to this beyond its polygon, m");
  vo.add("border_px", &p.vote_border_px, 0, 1000,
         "no outside vote near a frame's polygon on cells within this of the image border (the image ends there, not the surface), px");
  vo.add("depth_margin", &p.vote_depth_margin, 0.001, 0.5,
         "measured depth farther than a cell's plane point by more than this sees through it (outside vote), m");
  vo.add("occlusion_margin", &p.vote_occlusion_margin, 0.001, 0.5,
         "measured depth nearer than a cell's plane point by more than this hides it (outside vote for the frame's own polygon), m");
  vo.add("noise_sigmas", &p.vote_noise_sigmas, 0.0, 100.0,
         "depth_margin and occlusion_margin are at least this many sigma of the view's depth noise at the cell's depth; 0: fixed");
  vo.add("max_cells", &p.vote_max_cells, 100, 100000000, "vote rasters larger than this fall back to the union");
  vo.add("memory", &p.vote_memory, 0, 30000,
         "a cell's counts are halved when it has this many votes, so the outline follows the latest frames (XY drift); 0: keep all");
  vo.add("subcell", &p.vote_subcell,
         "move each outline edge to where the cells' fraction inside crosses the threshold between cell centres (else the cells' outer edges)");
  vo.check([&p] { return p.vote_memory != 1 ? std::string() : std::string("map.vote.memory must be 0 (keep all) or >= 2"); });
  s.add("simplify_distance", &p.simplify_distance, 0.0, 0.05, "merged outline: vertices this close to a straight line are dropped, m");
  s.add("publish_shrink", &p.publish_shrink, 0.0, 0.1,
        "published outlines are shrunk by this (the union of noisy outlines grows by the noise's extreme), m");
  s.add("max_weight_frames", &p.max_weight_frames, 1, 100000, "a map plane weighs at most this many frames of its area");
  s.add("min_area", &p.min_area, 0.0, 10.0, "frame polygons smaller than this are ignored, m^2");
  s.add("max_tilt_deg", &p.max_tilt_deg, 0.0, 89.0, "frame polygons steeper than this are not walkable, deg");
  s.add("correct_drift", &p.correct_drift, "estimate and remove each frame's height drift (area-weighted least squares)");
  s.add("max_drift", &p.max_drift, 0.0, 1.0, "drift estimates are clamped to +-this, m");
  s.add("drift_min_overlap", &p.drift_min_overlap, 0.0, 10.0, "total associated overlap needed to estimate drift, m^2");
  s.add("drift_settle_time", &p.drift_settle_time, 0.0, 100.0,
        "no drift removed for this long after the map's first frame, so its height is their average, not the first's, s");
  s.add("estimate_xy_offset", &p.estimate_xy_offset,
        "estimate the odometry's XY offset against the map from the frames' drop-off edges (what planning adds to the map)");
  s.add("xy_min_edge", &p.xy_min_edge, 0.0, 10.0, "frame polygon edges shorter than this are not sampled for the XY offset, m");
  s.add("xy_spacing", &p.xy_spacing, 0.001, 1.0, "distance between drop-off edge samples, and from an edge's ends, m");
  s.add("xy_edge_samples", &p.xy_edge_samples, 1, 10000, "at most this many drop-off samples per frame polygon edge, spread evenly");
  s.add("xy_probe", &p.xy_probe, 0.001, 0.5, "the plane is probed this far outside an edge for a drop-off, m");
  s.add("xy_drop_margin", &p.xy_drop_margin, 0.0, 1.0, "a drop-off: the probe's depth is farther than the plane by this (and vote_noise_sigmas sigma), m");
  s.add("xy_max_offset", &p.xy_max_offset, 0.001, 0.5, "a sample's map edge must lie within this along its normal, m");
  s.add("xy_max_angle_deg", &p.xy_max_angle_deg, 0.0, 90.0, "... on a map outline edge facing within this of the sample's normal, deg");
  s.add("xy_min_information", &p.xy_min_information, 0.0, 1e6, "an XY direction is observed with this many samples' worth of normals along it");
  s.add("xy_gate", &p.xy_gate, 0.0, 1.0, "samples farther than this from the first XY estimate are dropped, m");
  s.add("xy_smoothing_time", &p.xy_smoothing_time, 0.0, 100.0, "time constant of the odometry's XY offset against the map, s");
  s.add("drift_smoothing_time", &p.drift_smoothing_time, 0.0, 100.0,
        "time constant of the odometry's height above the map (low-passed drift estimates) that planning adds to the map, s");
  s.add("drift_tilt_scale", &p.drift_tilt_scale, 0.0, 100.0,
        "the odometry's height offset: the pairs' plane fit at the robot, its tilt shrunk by var/(var + this^2) (var: their spread, m^2), m (0: their mean)");
  const auto pr = s.scope("prune");
  pr.add("confirm_observations", &p.confirm_observations, 1, 1000, "frames a polygon must be seen in to be confirmed");
  pr.add("confirm_timeout", &p.confirm_timeout, 0.0, 1000.0, "unconfirmed polygons older than this are removed, s");
  pr.add("see_through_margin", &p.see_through_margin, 0.001, 1.0, "measured depth beyond a polygon by more than this sees through it, m");
  pr.add("see_through_fraction", &p.see_through_fraction, 0.0, 1.0, "fraction of a polygon's sample points, visible or not, seen through that contradicts it");
  pr.add("see_through_frames", &p.see_through_frames, 1, 1000, "consecutive contradicting frames that remove a polygon");
  pr.add("drop_radius", &p.drop_radius, 0.1, 1000.0, "polygons farther than this behind the robot are dropped, m");
  pr.add("sweep_per_frame", &p.sweep_per_frame, 1, 100000, "polygons checked for dropping per frame (amortised sweep)");
  s.add("index_cell", &p.index_cell, 0.05, 10.0, "cell size of the uniform XY grid hash (spatial index), m");
}

}  // namespace polygmap::mapping
