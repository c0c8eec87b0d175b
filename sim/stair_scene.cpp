#include "sim/stair_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "polygmap/core/error.hpp"

namespace polygmap::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kEps = 1e-9;
}  // namespace

std::string StairSpec::validate() const {
  auto finite = [](double v) { return std::isfinite(v); };
  for (double v : {rise, run, width, nosing, tread_thickness, spiral_angle_deg, inner_radius, arc_segment_deg, landing_depth,
                   down_rise, down_run, floor_margin, floor_thickness, x, y, z, yaw_deg}) {
    if (!finite(v)) return "every dimension must be finite";
  }
  if (steps < 1 || steps > 200) return "steps: must be in [1, 200]";
  if (!(rise > 0.0 && rise <= 1.0)) return "rise: must be in (0, 1] m";
  if (!(run > 0.0 && run <= 5.0)) return "run: must be in (0, 5] m";
  if (!(width > 0.0 && width <= 20.0)) return "width: must be in (0, 20] m";
  if (!(nosing >= 0.0 && nosing < run)) return "nosing: must be in [0, run)";
  if (!(tread_thickness > 0.0 && tread_thickness <= rise)) return "tread_thickness: must be in (0, rise]";
  if (!(landing_depth >= 0.0 && landing_depth <= 50.0)) return "landing_depth: must be in [0, 50] m";
  if (down_steps < 0 || down_steps > 200) return "down_steps: must be in [0, 200]";
  if (down_steps > 0) {
    if (!(down_rise > 0.0 && down_rise <= 1.0)) return "down_rise: must be in (0, 1] m";
    if (!(down_run > 0.0 && down_run <= 5.0)) return "down_run: must be in (0, 5] m";
    if (nosing >= down_run) return "nosing: must be < down_run";
    if (tread_thickness > down_rise) return "tread_thickness: must be <= down_rise";
    if (down_steps * down_rise > steps * rise + kEps) return "down_steps * down_rise: the descending flight would go below the floor";
  }
  if (spiral_angle_deg != 0.0) {
    const double a = std::abs(spiral_angle_deg);
    if (a < 1.0 || a > 90.0) return "spiral_angle_deg: |angle| must be in [1, 90] deg (0 = straight)";
    if (!(inner_radius > 0.0 && inner_radius <= 10.0)) return "inner_radius: must be in (0, 10] m";
    if (!(arc_segment_deg >= 0.5 && arc_segment_deg <= 45.0)) return "arc_segment_deg: must be in [0.5, 45] deg";
    const double r_mid = inner_radius + 0.5 * width;
    const double nosing_deg = nosing / r_mid / kDeg;
    if (nosing_deg >= a) return "nosing: on a spiral, nosing / (inner_radius + width / 2) must be < the angle per step";
    if (a + nosing_deg >= 179.0) return "spiral_angle_deg: a tread (with its nosing) must span < 179 deg";
    if (steps * a + nosing_deg >= 360.0 - 1e-6) return "spiral: steps * |spiral_angle_deg| (+ nosing) must be < 360 deg (no overlapping turns)";
    if (landing_depth > 0.0 || down_steps > 0) return "spiral: landings and descending flights are supported on straight stairs only";
  }
  if (!(floor_margin >= 0.1 && floor_margin <= 100.0)) return "floor_margin: must be in [0.1, 100] m";
  if (!(floor_thickness > 0.0 && floor_thickness <= 5.0)) return "floor_thickness: must be in (0, 5] m";
  if (tread_materials.size() > 1000) return "tread_materials: too many entries";
  return {};
}

void registerParams(const ParamRegistry::Scope& s, StairSpec& p, StairSpecMaterialNames& m) {
  s.add("steps", &p.steps, 1, 200, "risers of the ascending flight");
  s.add("rise", &p.rise, 0.005, 1.0, "riser height, m");
  s.add("run", &p.run, 0.05, 5.0, "tread depth (going), m");
  s.add("width", &p.width, 0.2, 20.0, "stair width, m");
  s.add("nosing", &p.nosing, 0.0, 0.5, "tread overhang in front of its riser, m");
  s.add("open_risers", &p.open_risers, "only thin tread slabs, nothing under them");
  s.add("tread_thickness", &p.tread_thickness, 0.005, 1.0, "tread slab thickness, m");
  s.add("spiral_angle_deg", &p.spiral_angle_deg, -90.0, 90.0, "spiral: angle per step, deg (0 = straight, > 0 turns left)");
  s.add("inner_radius", &p.inner_radius, 0.02, 10.0, "spiral: central column radius, m");
  s.add("arc_segment_deg", &p.arc_segment_deg, 0.5, 45.0, "spiral: longest outer-arc segment, deg");
  s.add("landing_depth", &p.landing_depth, 0.0, 50.0, "top landing depth (replaces the top tread), m; 0 = none");
  s.add("down_steps", &p.down_steps, 0, 200, "risers of the descending flight after the landing");
  s.add("down_rise", &p.down_rise, 0.005, 1.0, "descending riser height, m");
  s.add("down_run", &p.down_run, 0.05, 5.0, "descending tread depth, m");
  s.add("tread_material", &m.tread, {"matte", "dark", "glossy"}, "default material of the step surfaces");
  s.add("riser_material", &m.riser, {"matte", "dark", "glossy"}, "material of risers and columns");
  s.add("floor_material", &m.floor, {"matte", "dark", "glossy"}, "material of the floor");
  s.add("floor", &p.floor, "emit the floor");
  s.add("floor_margin", &p.floor_margin, 0.1, 100.0, "floor extent beyond the staircase footprint, m");
  s.add("floor_thickness", &p.floor_thickness, 0.001, 5.0, "floor slab thickness, m");
  s.add("x", &p.x, -1000.0, 1000.0, "first riser (bottom-edge centre) x in the world, m");
  s.add("y", &p.y, -1000.0, 1000.0, "first riser y in the world, m");
  s.add("z", &p.z, -1000.0, 1000.0, "floor height in the world, m");
  s.add("yaw_deg", &p.yaw_deg, -360.0, 360.0, "climbing direction in the world, deg");
  s.check([&p] { return p.validate(); });
}

namespace {

/// Builds the solids in the stair frame and places them in the world.
class Builder {
 public:
  explicit Builder(const StairSpec& s) : s_(s), T_(Pose::fromXYZYaw(s.x, s.y, s.z, s.yaw_deg * kDeg)) {}

  /// An axis-aligned (stair frame) box; records the staircase footprint when above the floor.
  void box(const std::string& name, double x0, double x1, double y0, double y1, double z0, double z1, SurfaceMaterial mat,
           int surface_id, bool stair = true) {
    SceneBox b;
    b.name = name;
    b.pose = T_ * Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)));
    b.half_size = Eigen::Vector3d(0.5 * (x1 - x0), 0.5 * (y1 - y0), 0.5 * (z1 - z0));
    b.material = mat;
    b.surface_id = surface_id;
    scene.boxes.push_back(std::move(b));
    if (stair) {
      extend(x0, y0);
      extend(x1, y1);
    }
  }

  /// A vertical prism over a convex stair-frame footprint.
  void prism(const std::string& name, std::vector<Eigen::Vector2d> fp, double z0, double z1, SurfaceMaterial mat, int surface_id) {
    if (signedArea(fp) < 0) std::reverse(fp.begin(), fp.end());
    ScenePrism p;
    p.name = name;
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(s_.yaw_deg * kDeg).toRotationMatrix();
    for (const auto& q : fp) {
      extend(q.x(), q.y());
      p.footprint.push_back(R * q + Eigen::Vector2d(s_.x, s_.y));
    }
    p.z_bottom = s_.z + z0;
    p.z_top = s_.z + z1;
    p.material = mat;
    p.surface_id = surface_id;
    scene.prisms.push_back(std::move(p));
  }

  void extend(double x, double y) {
    lo_ = lo_.cwiseMin(Eigen::Vector2d(x, y));
    hi_ = hi_.cwiseMax(Eigen::Vector2d(x, y));
  }

  SurfaceMaterial stepMaterial(size_t index) const {
    return index < s_.tread_materials.size() ? s_.tread_materials[index] : s_.tread_material;
  }

  Scene scene;
  Eigen::Vector2d lo_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi_ = -lo_;

 private:
  const StairSpec& s_;
  Pose T_;
};

/// One walkable step of a straight flight: tread slab from x_front - nosing_front to
/// x_back + nosing_back at top height h; closed risers add the column under it.
void straightStep(Builder& b, const StairSpec& s, const std::string& name, int id, size_t index, double x_front, double x_back,
                  double nosing_front, double nosing_back, double h) {
  const double hw = 0.5 * s.width;
  const SurfaceMaterial mat = b.stepMaterial(index);
  const bool overhang = nosing_front > 0.0 || nosing_back > 0.0;
  if (s.open_risers) {
    b.box(name, x_front - nosing_front, x_back + nosing_back, -hw, hw, h - s.tread_thickness, h, mat, id);
  } else if (!overhang || h - s.tread_thickness <= kEps) {
    b.box(name, x_front, x_back, -hw, hw, 0.0, h, mat, id);
  } else {
    // The column under the slab; the slab protrudes over the lower neighbours (the nosing).
    b.box(name + "_column", x_front, x_back, -hw, hw, 0.0, h - s.tread_thickness, s.riser_material, 0);
    b.box(name, x_front - nosing_front, x_back + nosing_back, -hw, hw, h - s.tread_thickness, h, mat, id);
  }
}

void buildStraight(Builder& b, const StairSpec& s, int& next_id) {
  const int N = s.steps;
  const bool landing = s.landing_depth > 0.0;
  const double H = N * s.rise;
  const double x_top_back = (N - 1) * s.run + (landing ? s.landing_depth : s.run);
  // Whether the top step has a lower neighbour behind it (the descending flight or the floor).
  const bool descent = s.down_steps > 0;
  size_t index = 0;
  for (int k = 1; k <= N; ++k) {
    const bool top = k == N;
    const double x_front = (k - 1) * s.run;
    const double x_back = top ? x_top_back : k * s.run;
    const std::string name = top && landing ? "landing" : "tread_" + std::to_string(k);
    straightStep(b, s, name, next_id++, index++, x_front, x_back, s.nosing, top && descent ? s.nosing : 0.0, k * s.rise);
    b.scene.route.push_back(next_id - 1);
  }
  for (int j = 1; j <= s.down_steps; ++j) {
    const double h = H - j * s.down_rise;
    if (h <= kEps) break;  // the last riser lands on the floor
    const double x_front = x_top_back + (j - 1) * s.down_run;
    const double x_back = x_top_back + j * s.down_run;
    // Every descending tread but a last one left in the air overhangs its lower neighbour.
    const bool lower_neighbour = j < s.down_steps;
    straightStep(b, s, "down_" + std::to_string(j), next_id++, index++, x_front, x_back, 0.0, lower_neighbour ? s.nosing : 0.0, h);
    b.scene.route.push_back(next_id - 1);
  }
}

/// Point at `angle` (rad, stair-frame direction from the centre) and radius r about centre c.
Eigen::Vector2d polar(const Eigen::Vector2d& c, double r, double angle) { return c + r * Eigen::Vector2d(std::cos(angle), std::sin(angle)); }

/// Angles from a0 to a1 (both included) in equal steps of at most `seg`. Every solid calls it
/// with the same arguments for a shared arc, so neighbouring wedges share their vertices exactly
/// and clipping leaves no slivers.
std::vector<double> arcAngles(double a0, double a1, double seg) {
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(a1 - a0) / seg - 1e-9)));
  std::vector<double> out;
  for (int i = 0; i <= n; ++i) out.push_back(i == n ? a1 : a0 + (a1 - a0) * i / n);
  return out;
}

/// Convex wedge over the angles `outer` (in order): the outer arc through them, the inner side
/// the chord between the first and last angle.
std::vector<Eigen::Vector2d> wedge(const Eigen::Vector2d& c, double r_in, double r_out, const std::vector<double>& outer) {
  std::vector<Eigen::Vector2d> fp;
  for (double a : outer) fp.push_back(polar(c, r_out, a));
  fp.push_back(polar(c, r_in, outer.back()));
  fp.push_back(polar(c, r_in, outer.front()));
  return fp;
}

/// Spiral: tread k is the wedge between its riser angle a_{k-1} and a_k (outer-arc vertices also
/// at a_k - nosing, where the next tread's nosing begins) plus, with a nosing, a thin nosing
/// wedge from a_{k-1} - nosing to a_{k-1} over the tread below (same surface id: the two tops
/// form one surface). The central column's polygon has a vertex at every a_k and a_k - nosing,
/// so it meets every wedge's inner chord.
void buildSpiral(Builder& b, const StairSpec& s, int& next_id) {
  const double sgn = s.spiral_angle_deg > 0 ? 1.0 : -1.0;
  const double a = std::abs(s.spiral_angle_deg) * kDeg;
  const double r_in = s.inner_radius, r_out = s.inner_radius + s.width, r_mid = s.inner_radius + 0.5 * s.width;
  const Eigen::Vector2d c(0.0, sgn * r_mid);
  const double phi0 = -sgn * M_PI / 2;  // direction from the centre to the first riser's middle
  const double nos = s.nosing / r_mid;   // nosing as an angle at the walking line
  const double seg = s.arc_segment_deg * kDeg;
  const double t = s.tread_thickness;
  auto riser = [&](int k) { return phi0 + sgn * k * a; };           // angle of riser k+1
  auto nose = [&](int k) { return phi0 + sgn * (k * a - nos); };    // where tread k+1's nosing starts
  for (int k = 1; k <= s.steps; ++k) {
    const double h = k * s.rise;
    const std::string name = "tread_" + std::to_string(k);
    const SurfaceMaterial mat = b.stepMaterial(k - 1);
    const int id = next_id++;
    std::vector<double> outer;
    if (nos > 0.0 && k < s.steps) {
      outer = arcAngles(riser(k - 1), nose(k), seg);
      const auto rest = arcAngles(nose(k), riser(k), seg);
      outer.insert(outer.end(), rest.begin() + 1, rest.end());
    } else {
      outer = arcAngles(riser(k - 1), riser(k), seg);
    }
    const double z0 = s.open_risers ? h - t : 0.0;
    b.prism(name, wedge(c, r_in, r_out, outer), z0, h, mat, id);
    if (nos > 0.0) b.prism(name + "_nosing", wedge(c, r_in, r_out, arcAngles(nose(k - 1), riser(k - 1), seg)), h - t, h, mat, id);
    b.scene.route.push_back(id);
  }
  // The central column up to the top tread; not walkable.
  std::vector<Eigen::Vector2d> col;
  for (int k = 0; k <= s.steps; ++k) {
    if (nos > 0.0 && k < s.steps) col.push_back(polar(c, r_in, nose(k)));
    col.push_back(polar(c, r_in, riser(k)));
  }
  const auto gap = arcAngles(riser(s.steps), nos > 0.0 ? nose(0) + sgn * 2 * M_PI : riser(0) + sgn * 2 * M_PI, seg);
  for (size_t i = 1; i + 1 < gap.size(); ++i) col.push_back(polar(c, r_in, gap[i]));
  b.prism("column", col, 0.0, s.steps * s.rise, s.riser_material, 0);
}

}  // namespace

Scene buildStairScene(const StairSpec& spec) {
  if (const std::string why = spec.validate(); !why.empty()) throw InputError("stairs: " + why);
  Builder b(spec);
  b.scene.name = "stairs";
  int next_id = spec.floor ? 2 : 1;  // 1 = the floor in front
  if (spec.spiral_angle_deg != 0.0) {
    buildSpiral(b, spec, next_id);
  } else {
    buildStraight(b, spec, next_id);
  }
  if (spec.floor) {
    // Two floor boxes split across the staircase, so that each one's open part (the footprint
    // cut out) is a simple polygon. The spiral is split through its axis.
    const Eigen::Vector2d lo = b.lo_ - Eigen::Vector2d::Constant(spec.floor_margin);
    const Eigen::Vector2d hi = b.hi_ + Eigen::Vector2d::Constant(spec.floor_margin);
    const double x_cut = spec.spiral_angle_deg != 0.0 ? 0.0 : 0.5 * (b.lo_.x() + b.hi_.x());
    b.box("floor", lo.x(), x_cut, lo.y(), hi.y(), -spec.floor_thickness, 0.0, spec.floor_material, 1, false);
    const int end_id = next_id++;
    b.box("floor_end", x_cut, hi.x(), lo.y(), hi.y(), -spec.floor_thickness, 0.0, spec.floor_material, end_id, false);
    b.scene.route.insert(b.scene.route.begin(), 1);
    // The descending flight's last riser lands on the floor behind the stairs.
    if (spec.down_steps > 0 && spec.down_steps * spec.down_rise >= spec.steps * spec.rise - kEps) b.scene.route.push_back(end_id);
  }
  computeSurfaces(b.scene);
  std::sort(b.scene.surfaces.begin(), b.scene.surfaces.end(), [](const Surface& x, const Surface& y) { return x.id < y.id; });
  return std::move(b.scene);
}

}  // namespace polygmap::sim
