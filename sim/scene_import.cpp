// Import of user MJCF scenes (sceneFromMjcfFile): MuJoCo compiles the file and places every
// geom (mj_forward); box geoms (and planes, as thin boxes) become SceneBoxes, and the ground
// truth comes from their upward faces.

#include <algorithm>
#include <cctype>
#include <map>
#include <string>

#include <mujoco/mujoco.h>

#include "polygmap/core/error.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/scene.hpp"

namespace polygmap::sim {
namespace {

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

SurfaceMaterial materialFromNames(const std::string& geom, const std::string& material) {
  const std::string n = lower(geom + " " + material);
  if (n.find("dark") != std::string::npos) return SurfaceMaterial::Dark;
  if (n.find("gloss") != std::string::npos) return SurfaceMaterial::Glossy;
  return SurfaceMaterial::Matte;
}

/// Half extent given to an infinite plane (size 0) and the thickness of a plane's box, m.
constexpr double kInfinitePlaneHalf = 25.0;
constexpr double kPlaneHalfThickness = 0.05;
/// Most geoms an imported scene may have (computeSurfaces compares every box with every other).
constexpr int kMaxSceneGeoms = 20000;
/// Largest |coordinate| and half size of an imported box, m.
constexpr double kMaxSceneExtent = 1e4;

}  // namespace

Scene sceneFromMjcfFile(const std::string& path) {
  // MujocoWorld installs MuJoCo's error/warning handlers and reports "<path>: <message>".
  MujocoWorld world = MujocoWorld::fromFile(path);
  const mjModel* m = world.model();
  const mjData* d = world.data();
  Scene scene;
  const size_t slash = path.find_last_of('/');
  scene.name = path.substr(slash == std::string::npos ? 0 : slash + 1);
  if (m->ngeom > kMaxSceneGeoms) {
    throw InputError(path + ": " + std::to_string(m->ngeom) + " geoms, more than the " + std::to_string(kMaxSceneGeoms) +
                     " an imported scene may have");
  }
  int next_id = 1;
  for (int g = 0; g < m->ngeom; ++g) {
    const int type = m->geom_type[g];
    if (type != mjGEOM_BOX && type != mjGEOM_PLANE) continue;
    const char* gname = mj_id2name(m, mjOBJ_GEOM, g);
    const int mat = m->geom_matid[g];
    const char* mname = mat >= 0 ? mj_id2name(m, mjOBJ_MATERIAL, mat) : nullptr;
    SceneBox b;
    b.name = gname && *gname ? gname : "geom_" + std::to_string(g);
    b.material = materialFromNames(b.name, mname ? mname : "");
    const mjtNum* p = d->geom_xpos + 3 * g;
    const mjtNum* R = d->geom_xmat + 9 * g;  // row-major
    Eigen::Matrix3d rot;
    rot << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
    Eigen::Vector3d centre(p[0], p[1], p[2]);
    const mjtNum* s = m->geom_size + 3 * g;
    if (type == mjGEOM_BOX) {
      b.half_size = Eigen::Vector3d(s[0], s[1], s[2]);
    } else {
      // A plane is its local z = 0 face: a thin box below it with the same top face.
      b.half_size = Eigen::Vector3d(s[0] > 0 ? s[0] : kInfinitePlaneHalf, s[1] > 0 ? s[1] : kInfinitePlaneHalf, kPlaneHalfThickness);
      centre -= kPlaneHalfThickness * rot.col(2);
    }
    // A box MuJoCo accepted with a non-finite or absurd size or place is a broken scene, not a
    // geom to drop silently (the climb would then run on a scene without it).
    if (!b.half_size.allFinite() || !centre.allFinite() || !rot.allFinite() || b.half_size.maxCoeff() > kMaxSceneExtent ||
        centre.cwiseAbs().maxCoeff() > kMaxSceneExtent) {
      throw InputError(path + ": geom '" + b.name + "': non-finite or out-of-range size or position (at most 1e4 m)");
    }
    if (!(b.half_size.array() > 0).all()) continue;
    b.pose = Pose(rot, centre);
    b.surface_id = next_id++;  // computeSurfaces() clears it if the top is not walkable or covered
    scene.boxes.push_back(std::move(b));
  }
  for (const auto& b : scene.boxes) scene.route.push_back(b.surface_id);
  computeSurfaces(scene);
  // Boxes without a walkable face were given an id above: computeSurfaces dropped those, and the
  // ids left are renumbered 1.. in box order so they stay dense.
  std::map<int, int> renumber;
  for (auto& b : scene.boxes) {
    if (b.surface_id > 0) {
      const int id = static_cast<int>(renumber.size()) + 1;
      renumber[b.surface_id] = id;
      b.surface_id = id;
    }
  }
  for (auto& s : scene.surfaces) {
    s.id = renumber.at(s.id);
    s.polygon.id = s.id;
  }
  std::sort(scene.surfaces.begin(), scene.surfaces.end(), [](const Surface& a, const Surface& b) { return a.id < b.id; });
  scene.route.clear();
  for (const auto& s : scene.surfaces) scene.route.push_back(s.id);
  std::stable_sort(scene.route.begin(), scene.route.end(), [&](int a, int b) {
    return scene.findSurface(a)->height < scene.findSurface(b)->height;
  });
  return scene;
}

}  // namespace polygmap::sim
