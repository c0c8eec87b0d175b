#pragma once
/// @file A simulated world made of solids (boxes, convex prisms) with its ground truth: the
/// walkable surfaces, their polygons, heights and ids. Converts to MJCF for MuJoCo, answers
/// analytic ray casts (the reference the rendered depth is checked against) and imports user
/// MJCF scenes (ground truth from the upward faces of their boxes).
///
/// Every coordinate is in the world frame (z up, REP-103), metres.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/pose.hpp"
#include "polygmap/core/surface.hpp"

namespace polygmap::sim {

/// A box solid: centre pose in the world and half extents along its own axes.
struct SceneBox {
  std::string name;
  Pose pose;  ///< centre of the box in the world frame
  Eigen::Vector3d half_size = Eigen::Vector3d::Constant(0.5);  ///< half extents along the box axes, m
  SurfaceMaterial material = SurfaceMaterial::Matte;
  /// > 0 when this box's top face (its most upward-facing face) is (part of) the walkable
  /// surface with this id; 0 otherwise.
  int surface_id = 0;
};

/// A vertical convex prism: a convex footprint in the world xy plane extruded from z_bottom to
/// z_top (spiral-stair wedges, a spiral's central column). Emitted to MJCF as a mesh.
struct ScenePrism {
  std::string name;
  std::vector<Eigen::Vector2d> footprint;  ///< convex, CCW from above, world xy, m
  double z_bottom = 0.0;                   ///< world z of the bottom face, m
  double z_top = 0.0;                      ///< world z of the top face, m
  SurfaceMaterial material = SurfaceMaterial::Matte;
  int surface_id = 0;  ///< > 0 when the top face is (part of) this walkable surface
};

/// A scene: its solids and its ground truth.
///
/// `surfaces` are the walkable surfaces (floor included), ids > 0 and unique; each polygon is the
/// part of its solid's top face that is open to the sky (not under any higher solid, e.g. the
/// back of a tread under the next tread's nosing), CCW from above. For generated scenes every
/// polygon is simple and no two overlap in xy. (Imported user scenes may produce a region with
/// holes or several pieces; it is then joined into one weakly simple polygon by zero-width
/// bridges, so its even-odd area and point-in-polygon are still exact.)
struct Scene {
  std::string name;
  std::vector<SceneBox> boxes;
  std::vector<ScenePrism> prisms;
  std::vector<Surface> surfaces;
  /// Surface ids in the order the robot walks them: the floor first, then tread 1..N (or the
  /// landing at the top), the descending treads, and the floor or last tread at the end.
  std::vector<int> route;

  /// The surface with this id, or nullptr.
  const Surface* findSurface(int id) const;
};

/// Options of the MJCF emitted by toMjcf().
struct MjcfOptions {
  int offwidth = 640;   ///< offscreen buffer width (>= the depth image width), px
  int offheight = 480;  ///< offscreen buffer height, px
  /// Near and far clipping planes, m. The model's statistic extent is fixed to 1, so MuJoCo's
  /// relative <map znear/zfar> are these distances in metres.
  double znear = 0.05;
  double zfar = 15.0;
  /// MJCF `<body>` elements inserted verbatim in `<worldbody>` (the robot's links).
  std::string robot_bodies;
  /// An `<option>` element inserted verbatim (the physics robot's timestep, integrator, contact
  /// softness); empty: MuJoCo's defaults.
  std::string option;
  /// Elements inserted verbatim after `<worldbody>` (the physics robot's `<actuator>`, `<sensor>`).
  std::string sections;
};

/// The scene as an MJCF document that MuJoCo 2.2.2 loads: one material per SurfaceMaterial
/// (`material_matte`, `material_dark` near-black, `material_glossy` specular/shiny), a geom per
/// box (type box) and per prism (type mesh, inline vertices, convex hull). A geom whose top face
/// is walkable surface k is named `surface_<k>_<solid name>`; every other geom's name starts with
/// `solid_`. Geoms are static (in worldbody), emitted boxes first, then prisms, in scene order.
std::string toMjcf(const Scene& scene, const MjcfOptions& options = {});

/// The first solid a ray meets.
struct RayHit {
  double distance = 0.0;  ///< along the normalised direction from the origin, m
  int surface_id = 0;     ///< walkable surface id when the hit point is on a surface polygon, else 0
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< outward normal of the face hit (world)
};

/// Analytic ray cast against the scene's solids (boxes: slab method in the box frame; prisms:
/// clipping against their convex set of planes). `direction` need not be unit. Solids that
/// contain the origin are ignored. surface_id is the id of the solid's walkable top face when
/// that face is hit inside its surface polygon (so a riser, a side face or the part of a tread
/// under the next tread's nosing give 0). Returns nothing when no solid is hit within
/// `max_distance` or the input is not finite / the direction is zero.
std::optional<RayHit> raycast(const Scene& scene, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                              double max_distance = 1e9);

/// Imports a user MJCF file: MuJoCo loads it (mj_loadXML) and computes the world poses
/// (mj_forward); every box geom becomes a SceneBox (planes become thin boxes whose top is the
/// plane; other geom types are ignored). A box whose most upward face has its normal within 25 deg
/// of +z gets a walkable surface from the part of that face open to the sky. The material is
/// taken from the geom's or its material's name: containing "dark" -> Dark, "gloss" -> Glossy,
/// else Matte. The route lists the surfaces by increasing height.
/// @throws InputError "<path>: <MuJoCo's message>" (one line) when MuJoCo refuses the file.
Scene sceneFromMjcfFile(const std::string& path);

/// Rebuilds scene.surfaces from the solids (what the generator and the importer use): one
/// Surface per surface id > 0, named after the first solid with that id (a leading
/// "surface_<k>_" is stripped) with its material, whose polygon is the union of the top faces of
/// the solids with that id (they must be coplanar, e.g. a spiral tread and its nosing piece)
/// minus the xy footprints of every other solid whose top is higher. An id whose top is entirely
/// covered (or not walkable) is cleared from its solids (set to 0), gets no Surface and is
/// removed from the route.
void computeSurfaces(Scene& scene);

/// A flat floor (one matte box, its top at world z = 0, centred on the origin) as a scene with
/// one walkable surface (id 1) and that route: for walking tests and benchmarks.
Scene floorScene(double half_length, double half_width);

}  // namespace polygmap::sim
