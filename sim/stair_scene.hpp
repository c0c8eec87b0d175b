#pragma once
/// @file Parametric staircases (straight or spiral, closed or open risers, nosing, a landing and a
/// descending flight) and the scene + exact ground truth generated from them.
///
/// Stair frame: origin at the centre of the bottom edge of the first riser (on the floor), x along
/// the climbing direction, y to the left, z up. `StairSpec::x, y, z, yaw` place it in the world.
///
/// Geometry of a straight flight of N steps (k = 1..N): tread k's top is at z = k * rise and its
/// going spans x in [(k-1) run, k run]; its slab protrudes `nosing` in front of its riser (over
/// tread k-1), so the part of tread k open to the sky is x in [(k-1) run - nosing, k run - nosing]
/// (the top tread keeps its back edge). Closed risers: each step is a solid column from the floor
/// up to its tread slab; open risers: only the tread slabs (thickness tread_thickness) exist.
/// With landing_depth > 0 the N-th step is a landing of that depth instead of a tread; a
/// descending flight (down_steps risers of down_rise, treads down_run deep, nosing over the next
/// lower tread) then starts at the landing's back edge; when it reaches the floor its last riser
/// lands on the floor behind the stairs ("floor_end").
///
/// Spiral flight (spiral_angle_deg != 0): steps turn about a vertical axis at y = +-(inner_radius
/// + width / 2) (left for a positive angle); tread k is an annular-sector wedge from riser angle
/// (k-1) a to k a (measured from the first riser), its outer arc discretised into segments of at
/// most arc_segment_deg and its inner side the chord, making it a convex prism. A nosing adds a
/// thin convex wedge slab from (k-1) a - nosing / r_mid to (k-1) a (r_mid = inner_radius +
/// width / 2) over the tread below, with the same surface id (so a Surface may come from two
/// solids). A central column (radius inner_radius, up to the top tread, not walkable) fills the
/// inside. `run` is unused (the walking line's going is a * r_mid).
///
/// The floor (top at z = 0 in the stair frame) extends floor_margin beyond the staircase's
/// footprint on every side, and is two boxes split across the staircase, so that each floor
/// surface (the stair footprint cut out) is a simple polygon: "floor" (in front) and "floor_end".

#include <string>
#include <vector>

#include "polygmap/core/param_registry.hpp"
#include "polygmap/core/surface.hpp"
#include "sim/scene.hpp"

namespace polygmap::sim {

/// A parametric staircase. Units: m, deg.
struct StairSpec {
  int steps = 4;                 ///< risers of the ascending flight N (the paper's indoor stairs: 4)
  double rise = 0.13;            ///< riser height, m
  double run = 0.28;             ///< tread depth (going), m
  double width = 1.0;            ///< stair width, m
  double nosing = 0.0;           ///< tread overhang in front of its riser, m (0 <= nosing < run)
  bool open_risers = false;      ///< true: only thin tread slabs, nothing under them (see-through)
  double tread_thickness = 0.04; ///< tread slab thickness, m (open risers, nosing slabs)

  double spiral_angle_deg = 0.0; ///< angle per step, deg (0 = straight; > 0 turns left)
  double inner_radius = 0.15;    ///< spiral: radius of the central column (inner tread edge), m
  double arc_segment_deg = 5.0;  ///< spiral: longest outer-arc segment, deg

  double landing_depth = 0.0;    ///< depth of the top landing (replaces tread N), m; 0 = none
  int down_steps = 0;            ///< risers of the descending flight after the landing
  double down_rise = 0.13;       ///< descending riser height, m
  double down_run = 0.28;        ///< descending tread depth, m

  /// Material of each walkable step surface in route order (tread 1.., landing, descending
  /// treads); steps beyond the list use tread_material.
  std::vector<SurfaceMaterial> tread_materials;
  SurfaceMaterial tread_material = SurfaceMaterial::Matte;
  SurfaceMaterial riser_material = SurfaceMaterial::Matte;  ///< risers, columns, floor-level sides
  SurfaceMaterial floor_material = SurfaceMaterial::Matte;

  bool floor = true;             ///< emit the floor (walkable)
  double floor_margin = 2.5;     ///< floor extends this far beyond the staircase footprint, m
  double floor_thickness = 0.1;  ///< floor slab thickness (below z = 0), m

  /// Pose of the stair frame (first riser's bottom-edge centre) in the world: position, m, and
  /// heading of the climbing direction, deg.
  double x = 0.0, y = 0.0, z = 0.0, yaw_deg = 0.0;

  /// Empty when the spec is buildable, else the first reason (e.g. "nosing: must be < run").
  std::string validate() const;
};

/// The material names of a StairSpec as text, for the scenario parser ("matte"|"dark"|"glossy").
struct StairSpecMaterialNames {
  std::string tread = "matte", riser = "matte", floor = "matte";
};
/// Binds the scalar fields of `spec` to keys (steps, rise, run, ..., yaw_deg, and the materials
/// through `materials`) with their allowed ranges, for the scenario file's `scene:` section.
/// tread_materials (a list) is parsed separately.
void registerParams(const ParamRegistry::Scope& s, StairSpec& spec, StairSpecMaterialNames& materials);

/// Builds the scene and its exact ground truth. Surface ids: 1 = floor (in front), then the steps
/// in route order (treads "tread_<k>", "landing", "down_<j>"), then "floor_end" (without a floor
/// the steps start at id 1).
/// @throws InputError "stairs: <reason>" when spec.validate() fails.
Scene buildStairScene(const StairSpec& spec);

}  // namespace polygmap::sim
