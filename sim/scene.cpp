#include "sim/scene.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <polyclipping/clipper.hpp>

#include "polygmap/core/error.hpp"

namespace polygmap::sim {

const Surface* Scene::findSurface(int id) const {
  for (const auto& s : surfaces) {
    if (s.id == id) return &s;
  }
  return nullptr;
}

namespace {

// ---------------------------------------------------------------------------------------------
// Solid geometry shared by the surface computation and the ray caster.

/// The face of a box that points most upwards: local axis index and sign.
struct BoxFace {
  int axis = 2;
  double sign = 1.0;
};

BoxFace topFace(const SceneBox& b) {
  const Eigen::Matrix3d R = b.pose.R();
  BoxFace best;
  double best_z = -2.0;
  for (int a = 0; a < 3; ++a) {
    for (double s : {1.0, -1.0}) {
      const double z = s * R(2, a);
      // Ties (a box on its side) go to the first axis; the walkability test is on the normal.
      if (z > best_z + 1e-12) {
        best_z = z;
        best = {a, s};
      }
    }
  }
  return best;
}

std::vector<Eigen::Vector3d> boxCorners(const SceneBox& b) {
  const Eigen::Matrix3d R = b.pose.R();
  std::vector<Eigen::Vector3d> c;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d l((i & 1 ? 1 : -1) * b.half_size.x(), (i & 2 ? 1 : -1) * b.half_size.y(),
                            (i & 4 ? 1 : -1) * b.half_size.z());
    c.push_back(b.pose.translation + R * l);
  }
  return c;
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Convex hull (CCW, Andrew's monotone chain) of points in the plane.
std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross2(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 1e-15) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross2(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 1e-15) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

/// What the surface computation needs of any solid.
struct SolidInfo {
  std::string name;
  std::vector<Eigen::Vector2d> footprint;  ///< xy projection (convex, CCW)
  double z_max = 0.0;                      ///< highest point
  int surface_id = 0;
  SurfaceMaterial material = SurfaceMaterial::Matte;
  std::vector<Eigen::Vector3d> top;        ///< top face corners (CCW from above)
  Eigen::Vector3d top_normal = Eigen::Vector3d::UnitZ();
  bool walkable_top = false;               ///< top normal within 25 deg of +z
};

const double kCosWalkable = std::cos(25.0 * M_PI / 180.0);

/// Throws InputError naming the first solid with a non-finite or degenerate shape.
void checkSolids(const Scene& scene, const char* where) {
  for (const auto& b : scene.boxes) {
    if (!b.pose.isFinite() || !b.half_size.allFinite() || !(b.half_size.array() > 0).all())
      throw InputError(std::string(where) + ": box '" + b.name + "' has a non-finite pose or a non-positive half size");
  }
  for (const auto& p : scene.prisms) {
    bool ok = p.footprint.size() >= 3 && std::isfinite(p.z_bottom) && std::isfinite(p.z_top) && p.z_top > p.z_bottom;
    for (const auto& q : p.footprint) ok = ok && q.allFinite();
    if (!ok) throw InputError(std::string(where) + ": prism '" + p.name + "' needs >= 3 finite footprint vertices and z_top > z_bottom");
  }
}

SolidInfo infoOf(const SceneBox& b) {
  SolidInfo s;
  s.name = b.name;
  s.surface_id = b.surface_id;
  s.material = b.material;
  std::vector<Eigen::Vector2d> xy;
  s.z_max = -std::numeric_limits<double>::infinity();
  for (const auto& c : boxCorners(b)) {
    xy.emplace_back(c.x(), c.y());
    s.z_max = std::max(s.z_max, c.z());
  }
  s.footprint = convexHull(xy);
  const BoxFace f = topFace(b);
  const Eigen::Matrix3d R = b.pose.R();
  const int u = (f.axis + 1) % 3, v = (f.axis + 2) % 3;
  const Eigen::Vector3d centre = b.pose.translation + f.sign * b.half_size[f.axis] * R.col(f.axis);
  const Eigen::Vector3d du = b.half_size[u] * R.col(u), dv = b.half_size[v] * R.col(v);
  s.top = {centre + du + dv, centre - du + dv, centre - du - dv, centre + du - dv};
  if (signedAreaXY(s.top) < 0) std::reverse(s.top.begin(), s.top.end());
  s.top_normal = f.sign * R.col(f.axis);
  s.walkable_top = s.top_normal.z() >= kCosWalkable;
  return s;
}

SolidInfo infoOf(const ScenePrism& p) {
  SolidInfo s;
  s.name = p.name;
  s.surface_id = p.surface_id;
  s.material = p.material;
  s.footprint = p.footprint;
  if (signedArea(s.footprint) < 0) std::reverse(s.footprint.begin(), s.footprint.end());
  s.z_max = p.z_top;
  for (const auto& q : s.footprint) s.top.emplace_back(q.x(), q.y(), p.z_top);
  s.walkable_top = true;
  return s;
}

// ---------------------------------------------------------------------------------------------
// Polygon clipping (Clipper 1, integer coordinates in nanometres).

constexpr double kClipScale = 1e9;

ClipperLib::Path toPath(const std::vector<Eigen::Vector2d>& poly) {
  ClipperLib::Path p;
  for (const auto& q : poly) {
    p.emplace_back(static_cast<ClipperLib::cInt>(std::llround(q.x() * kClipScale)),
                   static_cast<ClipperLib::cInt>(std::llround(q.y() * kClipScale)));
  }
  return p;
}

std::vector<Eigen::Vector2d> fromPath(const ClipperLib::Path& p) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& q : p) out.emplace_back(static_cast<double>(q.X) / kClipScale, static_cast<double>(q.Y) / kClipScale);
  return out;
}

void collectRings(const ClipperLib::PolyNode& node, std::vector<ClipperLib::Path>& outers, std::vector<ClipperLib::Path>& holes) {
  for (const ClipperLib::PolyNode* c : node.Childs) {
    ClipperLib::Path ring = c->Contour;
    ClipperLib::CleanPolygon(ring);
    if (ring.size() >= 3) {
      // Outer rings CCW, holes CW, whatever Clipper returned.
      const bool ccw = ClipperLib::Orientation(ring);
      if (c->IsHole() == ccw) ClipperLib::ReversePath(ring);
      (c->IsHole() ? holes : outers).push_back(ring);
    }
    collectRings(*c, outers, holes);
  }
}

/// The union of `subjects` minus the union of `covers`, as one polygon: simple when the region
/// is; otherwise the rings (largest outer first) are joined by zero-width bridges to the first
/// vertex, which keeps the even-odd region and the signed area exact.
std::vector<Eigen::Vector2d> clipOpen(const std::vector<std::vector<Eigen::Vector2d>>& subjects,
                                      const std::vector<std::vector<Eigen::Vector2d>>& covers) {
  if (covers.empty() && subjects.size() == 1) return subjects[0];
  ClipperLib::Clipper c;
  for (const auto& sj : subjects) {
    if (sj.size() >= 3) c.AddPath(toPath(sj), ClipperLib::ptSubject, true);
  }
  for (const auto& cv : covers) {
    if (cv.size() >= 3) c.AddPath(toPath(cv), ClipperLib::ptClip, true);
  }
  ClipperLib::PolyTree tree;
  c.Execute(ClipperLib::ctDifference, tree, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  std::vector<ClipperLib::Path> outers, holes;
  collectRings(tree, outers, holes);
  if (outers.empty()) return {};
  std::sort(outers.begin(), outers.end(), [](const auto& a, const auto& b) { return ClipperLib::Area(a) > ClipperLib::Area(b); });
  std::vector<Eigen::Vector2d> out = fromPath(outers[0]);
  const Eigen::Vector2d anchor = out[0];
  auto bridge = [&](const ClipperLib::Path& ring) {
    const auto r = fromPath(ring);
    out.push_back(anchor);
    out.insert(out.end(), r.begin(), r.end());
    out.push_back(r[0]);
  };
  for (size_t i = 1; i < outers.size(); ++i) bridge(outers[i]);
  for (const auto& h : holes) bridge(h);
  return out;
}

/// Height of the plane through `p0` with normal `n` at (x, y).
double planeZ(const Eigen::Vector3d& p0, const Eigen::Vector3d& n, double x, double y) {
  return p0.z() - (n.x() * (x - p0.x()) + n.y() * (y - p0.y())) / n.z();
}

std::string stripSurfacePrefix(const std::string& name) {
  if (name.rfind("surface_", 0) != 0) return name;
  size_t i = 8;
  while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) ++i;
  if (i > 8 && i < name.size() && name[i] == '_') return name.substr(i + 1);
  return name;
}

}  // namespace

void computeSurfaces(Scene& scene) {
  checkSolids(scene, "computeSurfaces");
  std::vector<SolidInfo> solids;
  for (const auto& b : scene.boxes) solids.push_back(infoOf(b));
  for (const auto& p : scene.prisms) solids.push_back(infoOf(p));
  // Solids sharing an id form one surface (e.g. a spiral tread and its nosing piece).
  std::map<int, std::vector<size_t>> groups;
  std::vector<int> order;
  for (size_t i = 0; i < solids.size(); ++i) {
    const int id = solids[i].surface_id;
    if (id <= 0) continue;
    if (!groups.count(id)) order.push_back(id);
    groups[id].push_back(i);
  }
  scene.surfaces.clear();
  std::set<int> dropped;
  for (int id : order) {
    const auto& members = groups[id];
    const SolidInfo& s = solids[members.front()];
    std::vector<Eigen::Vector2d> open;
    bool walkable = true;
    double face_top = -std::numeric_limits<double>::infinity();
    std::vector<std::vector<Eigen::Vector2d>> faces;
    for (size_t m : members) {
      walkable = walkable && solids[m].walkable_top;
      std::vector<Eigen::Vector2d> face;
      for (const auto& q : solids[m].top) {
        face_top = std::max(face_top, q.z());
        face.emplace_back(q.x(), q.y());
      }
      faces.push_back(std::move(face));
    }
    if (walkable) {
      std::vector<std::vector<Eigen::Vector2d>> covers;
      for (size_t j = 0; j < solids.size(); ++j) {
        if (solids[j].surface_id != id && solids[j].z_max > face_top + 1e-9) covers.push_back(solids[j].footprint);
      }
      open = clipOpen(faces, covers);
    }
    if (open.size() < 3 || std::abs(signedArea(open)) < 1e-12) {
      dropped.insert(id);
      continue;
    }
    Surface surf;
    surf.id = id;
    surf.name = stripSurfacePrefix(s.name);
    surf.material = s.material;
    Polygon3& poly = surf.polygon;
    poly.id = id;
    poly.normal = s.top_normal.normalized();
    poly.offset = poly.normal.dot(s.top[0]);
    for (const auto& q : open) poly.vertices.emplace_back(q.x(), q.y(), planeZ(s.top[0], poly.normal, q.x(), q.y()));
    poly.area = std::abs(signedArea(open)) / poly.normal.z();
    poly.inlier_ratio = 1.0;
    surf.height = poly.meanHeight();
    scene.surfaces.push_back(std::move(surf));
  }
  if (!dropped.empty()) {
    for (auto& b : scene.boxes) {
      if (dropped.count(b.surface_id)) b.surface_id = 0;
    }
    for (auto& p : scene.prisms) {
      if (dropped.count(p.surface_id)) p.surface_id = 0;
    }
    scene.route.erase(std::remove_if(scene.route.begin(), scene.route.end(), [&](int id) { return dropped.count(id) > 0; }),
                      scene.route.end());
  }
}

// ---------------------------------------------------------------------------------------------
// MJCF

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", std::abs(v) < 1e-15 ? 0.0 : v);
  return buf;
}

const char* materialName(SurfaceMaterial m) {
  switch (m) {
    case SurfaceMaterial::Dark: return "material_dark";
    case SurfaceMaterial::Glossy: return "material_glossy";
    case SurfaceMaterial::Matte: break;
  }
  return "material_matte";
}

/// MJCF names: letters, digits, '_', '-', '.'; anything else becomes '_'.
std::string sanitize(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') ? c : '_';
  return out.empty() ? std::string("unnamed") : out;
}

std::string geomName(const std::string& name, int surface_id, std::set<std::string>& used) {
  const std::string base = sanitize(stripSurfacePrefix(name));
  std::string n = surface_id > 0 ? "surface_" + std::to_string(surface_id) + "_" + base : "solid_" + base;
  for (int k = 2; !used.insert(n).second; ++k) n = (surface_id > 0 ? "surface_" + std::to_string(surface_id) + "_" : "solid_") + base + "_" + std::to_string(k);
  return n;
}

}  // namespace

std::string toMjcf(const Scene& scene, const MjcfOptions& o) {
  if (o.offwidth < 1 || o.offheight < 1) throw InputError("toMjcf: offwidth and offheight must be positive");
  if (!(o.znear > 0.0) || !(o.zfar > o.znear) || !std::isfinite(o.zfar)) throw InputError("toMjcf: need 0 < znear < zfar");
  checkSolids(scene, "toMjcf");
  // Centre of the scene, for MuJoCo's free camera (rendering itself ignores it).
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& b : scene.boxes) {
    for (const auto& c : boxCorners(b)) {
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
  }
  for (const auto& p : scene.prisms) {
    for (const auto& q : p.footprint) {
      lo = lo.cwiseMin(Eigen::Vector3d(q.x(), q.y(), p.z_bottom));
      hi = hi.cwiseMax(Eigen::Vector3d(q.x(), q.y(), p.z_top));
    }
  }
  const Eigen::Vector3d centre = lo.allFinite() && hi.allFinite() ? Eigen::Vector3d(0.5 * (lo + hi)) : Eigen::Vector3d::Zero();

  std::ostringstream x;
  x << "<mujoco model=\"" << sanitize(scene.name.empty() ? std::string("polygmap_scene") : scene.name) << "\">\n";
  x << "  <compiler angle=\"radian\"/>\n";
  if (!o.option.empty()) x << o.option << "\n";
  // extent = 1 makes the relative znear/zfar absolute distances in metres.
  x << "  <statistic extent=\"1\" center=\"" << num(centre.x()) << " " << num(centre.y()) << " " << num(centre.z()) << "\"/>\n";
  x << "  <visual>\n";
  x << "    <global offwidth=\"" << o.offwidth << "\" offheight=\"" << o.offheight << "\"/>\n";
  x << "    <map znear=\"" << num(o.znear) << "\" zfar=\"" << num(o.zfar) << "\"/>\n";
  x << "    <quality shadowsize=\"0\"/>\n";
  x << "  </visual>\n";
  x << "  <asset>\n";
  x << "    <material name=\"material_matte\" rgba=\"0.62 0.6 0.56 1\" specular=\"0.05\" shininess=\"0.05\" reflectance=\"0\"/>\n";
  x << "    <material name=\"material_dark\" rgba=\"0.02 0.02 0.02 1\" specular=\"0\" shininess=\"0\" reflectance=\"0\"/>\n";
  x << "    <material name=\"material_glossy\" rgba=\"0.75 0.75 0.8 1\" specular=\"1\" shininess=\"1\" reflectance=\"0.4\"/>\n";
  for (size_t i = 0; i < scene.prisms.size(); ++i) {
    const auto& p = scene.prisms[i];
    if (p.footprint.size() < 3 || !(p.z_top > p.z_bottom)) throw InputError("toMjcf: prism '" + p.name + "' is degenerate");
    x << "    <mesh name=\"prism_mesh_" << i << "\" vertex=\"";
    for (double z : {p.z_bottom, p.z_top}) {
      for (const auto& q : p.footprint) x << num(q.x()) << " " << num(q.y()) << " " << num(z) << " ";
    }
    x << "\"/>\n";
  }
  x << "  </asset>\n";
  x << "  <worldbody>\n";
  x << "    <light name=\"sun\" directional=\"true\" pos=\"" << num(centre.x()) << " " << num(centre.y()) << " " << num(centre.z() + 10)
    << "\" dir=\"0.3 0.2 -1\" castshadow=\"false\"/>\n";
  std::set<std::string> used;
  for (const auto& b : scene.boxes) {
    if (!(b.half_size.array() > 0).all()) throw InputError("toMjcf: box '" + b.name + "' has a non-positive half size");
    const auto& q = b.pose.rotation;
    const auto& t = b.pose.translation;
    x << "    <geom name=\"" << geomName(b.name, b.surface_id, used) << "\" type=\"box\" pos=\"" << num(t.x()) << " " << num(t.y())
      << " " << num(t.z()) << "\" quat=\"" << num(q.w()) << " " << num(q.x()) << " " << num(q.y()) << " " << num(q.z())
      << "\" size=\"" << num(b.half_size.x()) << " " << num(b.half_size.y()) << " " << num(b.half_size.z()) << "\" material=\""
      << materialName(b.material) << "\"/>\n";
  }
  for (size_t i = 0; i < scene.prisms.size(); ++i) {
    const auto& p = scene.prisms[i];
    x << "    <geom name=\"" << geomName(p.name, p.surface_id, used) << "\" type=\"mesh\" mesh=\"prism_mesh_" << i
      << "\" material=\"" << materialName(p.material) << "\"/>\n";
  }
  if (!o.robot_bodies.empty()) x << o.robot_bodies << "\n";
  x << "  </worldbody>\n";
  if (!o.sections.empty()) x << o.sections << "\n";
  x << "</mujoco>\n";
  return x.str();
}

// ---------------------------------------------------------------------------------------------
// Ray casting

namespace {

struct Candidate {
  double t = std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  bool top = false;  ///< the hit face is the solid's top face
  int surface_id = 0;
};

/// Slab method in the box frame. Misses when the origin is inside the box.
bool hitBox(const SceneBox& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d, Candidate& c) {
  const Eigen::Matrix3d R = b.pose.R();
  const Eigen::Vector3d lo = R.transpose() * (o - b.pose.translation), ld = R.transpose() * d;
  double t_in = -std::numeric_limits<double>::infinity(), t_out = std::numeric_limits<double>::infinity();
  int axis = -1;
  double sign = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double h = b.half_size[a];
    if (std::abs(ld[a]) < 1e-300) {
      if (std::abs(lo[a]) > h) return false;
      continue;
    }
    double t1 = (-h - lo[a]) / ld[a], t2 = (h - lo[a]) / ld[a];
    double s = -1.0;  // face entered at t1 is the -h face
    if (t1 > t2) {
      std::swap(t1, t2);
      s = 1.0;
    }
    if (t1 > t_in) {
      t_in = t1;
      axis = a;
      sign = s;
    }
    t_out = std::min(t_out, t2);
    if (t_in > t_out) return false;
  }
  if (axis < 0 || t_in <= 0.0) return false;
  c.t = t_in;
  c.normal = sign * R.col(axis);
  const BoxFace f = topFace(b);
  c.top = f.axis == axis && f.sign == sign && c.normal.z() >= kCosWalkable;
  c.surface_id = b.surface_id;
  return true;
}

/// Cyrus-Beck clipping of the ray against the prism's planes (top, bottom, one per edge).
bool hitPrism(const ScenePrism& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, Candidate& c) {
  const size_t n = p.footprint.size();
  if (n < 3) return false;
  const bool ccw = signedArea(p.footprint) > 0;
  double t_in = -std::numeric_limits<double>::infinity(), t_out = std::numeric_limits<double>::infinity();
  Eigen::Vector3d n_in = Eigen::Vector3d::Zero();
  bool top = false;
  // Plane n . x <= off.
  auto clip = [&](const Eigen::Vector3d& nrm, double off, bool is_top) {
    const double den = nrm.dot(d), numr = off - nrm.dot(o);
    if (std::abs(den) < 1e-300) return numr >= 0.0;
    const double t = numr / den;
    if (den < 0) {
      if (t > t_in) {
        t_in = t;
        n_in = nrm;
        top = is_top;
      }
    } else {
      t_out = std::min(t_out, t);
    }
    return t_in <= t_out;
  };
  if (!clip(Eigen::Vector3d::UnitZ(), p.z_top, true) || !clip(-Eigen::Vector3d::UnitZ(), -p.z_bottom, false)) return false;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = p.footprint[i], b = p.footprint[(i + 1) % n];
    Eigen::Vector2d e = b - a;
    Eigen::Vector3d nrm = ccw ? Eigen::Vector3d(e.y(), -e.x(), 0.0) : Eigen::Vector3d(-e.y(), e.x(), 0.0);
    const double len = nrm.norm();
    if (len < 1e-15) continue;
    nrm /= len;
    if (!clip(nrm, nrm.x() * a.x() + nrm.y() * a.y(), false)) return false;
  }
  if (t_in <= 0.0 || !std::isfinite(t_in)) return false;
  c.t = t_in;
  c.normal = n_in;
  c.top = top;
  c.surface_id = p.surface_id;
  return true;
}

}  // namespace

std::optional<RayHit> raycast(const Scene& scene, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                              double max_distance) {
  if (!origin.allFinite() || !direction.allFinite()) return std::nullopt;
  const double len = direction.norm();
  if (!(len > 0.0)) return std::nullopt;
  const Eigen::Vector3d d = direction / len;
  Candidate best;
  best.t = max_distance;
  bool any = false;
  Candidate c;
  for (const auto& b : scene.boxes) {
    if (hitBox(b, origin, d, c) && c.t < best.t) {
      best = c;
      any = true;
    }
  }
  for (const auto& p : scene.prisms) {
    if (hitPrism(p, origin, d, c) && c.t < best.t) {
      best = c;
      any = true;
    }
  }
  if (!any) return std::nullopt;
  RayHit hit;
  hit.distance = best.t;
  hit.normal = best.normal;
  if (best.top && best.surface_id > 0) {
    if (const Surface* s = scene.findSurface(best.surface_id)) {
      const Eigen::Vector3d p = origin + best.t * d;
      std::vector<Eigen::Vector2d> xy;
      xy.reserve(s->polygon.vertices.size());
      for (const auto& v : s->polygon.vertices) xy.emplace_back(v.x(), v.y());
      if (pointInPolygon(xy, Eigen::Vector2d(p.x(), p.y()))) hit.surface_id = best.surface_id;
    }
  }
  return hit;
}

Scene floorScene(double half_length, double half_width) {
  Scene s;
  s.name = "floor";
  SceneBox b;
  b.name = "floor";
  b.pose = Pose::fromXYZYaw(0, 0, -0.05, 0);
  b.half_size = Eigen::Vector3d(half_length, half_width, 0.05);
  b.surface_id = 1;
  s.boxes.push_back(b);
  computeSurfaces(s);
  s.route = {1};
  return s;
}

}  // namespace polygmap::sim
