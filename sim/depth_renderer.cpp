#include "sim/depth_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <mujoco/mujoco.h>

#include "polygmap/core/error.hpp"

namespace polygmap::sim {
namespace {

std::string eglErrorText() {
  const EGLint e = eglGetError();
  char buf[32];
  std::snprintf(buf, sizeof(buf), "0x%04x", static_cast<unsigned>(e));
  return buf;
}

/// Parses k from a geom name "surface_<k>" or "surface_<k>_<anything>"; 0 if it is not one.
int surfaceIdFromName(const char* name) {
  static constexpr char kPrefix[] = "surface_";
  if (!name || std::strncmp(name, kPrefix, sizeof(kPrefix) - 1) != 0) return 0;
  const char* p = name + sizeof(kPrefix) - 1;
  if (*p < '0' || *p > '9') return 0;
  long k = 0;
  while (*p >= '0' && *p <= '9') {
    k = k * 10 + (*p - '0');
    if (k > 1000000000L) return 0;
    ++p;
  }
  if (*p != '\0' && *p != '_') return 0;
  return static_cast<int>(k);
}

constexpr double kCosUp = 0.906;   // cos(25 deg): a face normal within 25 deg of +z counts as "up"

}  // namespace

struct DepthRenderer::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;

  // MuJoCo visualisation state for the model last rendered.
  std::uint64_t model_uid = 0;
  bool have_mj = false;
  mjrContext con;
  mjvScene scn;
  mjvOption opt;
  mjvCamera cam;
  std::vector<int> geom_surface;  // geom id -> surface id (0 = not a walkable surface geom)

  // Ground-truth polygons (xy) per surface id, when setSurfaces() was called.
  std::vector<std::vector<Eigen::Vector2d>> surface_xy;  // index = surface id; empty = no polygon
  double surface_margin = 0.003;

  std::vector<float> zbuf;
  std::vector<unsigned char> rgb;

  Impl() {
    installMujocoHandlers();
    auto getPlatformDisplay =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!getPlatformDisplay)
      throw std::runtime_error("DepthRenderer: EGL has no eglGetPlatformDisplayEXT (need Mesa's libEGL)");
    display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY)
      throw std::runtime_error("DepthRenderer: no EGL surfaceless display (EGL error " + eglErrorText() + ")");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display, &major, &minor))
      throw std::runtime_error("DepthRenderer: eglInitialize failed (EGL error " + eglErrorText() + ")");
    // A pbuffer-capable config: the surfaceless platform offers no window configs, and asking
    // for EGL_WINDOW_BIT (the default) yields zero configs. MuJoCo renders into its own FBO.
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                                     EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8, EGL_DEPTH_SIZE, 24,
                                     EGL_STENCIL_SIZE, 8, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config;
    EGLint nconfig = 0;
    if (!eglChooseConfig(display, config_attribs, &config, 1, &nconfig) || nconfig < 1)
      throw std::runtime_error("DepthRenderer: no EGL pbuffer config with desktop OpenGL (EGL error " +
                               eglErrorText() + ")");
    // MuJoCo 2.2 draws with the fixed-function (compatibility) OpenGL API.
    if (!eglBindAPI(EGL_OPENGL_API))
      throw std::runtime_error("DepthRenderer: eglBindAPI(OpenGL) failed (EGL error " + eglErrorText() + ")");
    context = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
    if (context == EGL_NO_CONTEXT)
      throw std::runtime_error("DepthRenderer: eglCreateContext failed (EGL error " + eglErrorText() + ")");
    makeCurrent();
    mjv_defaultScene(&scn);
    mjr_defaultContext(&con);
  }

  ~Impl() {
    if (context != EGL_NO_CONTEXT) {
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context);
      freeMujoco();
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
    }
    // The display is shared by every renderer in the process (EGL returns the same handle), so
    // it is not terminated here.
  }

  void makeCurrent() {
    if (eglGetCurrentContext() == context) return;
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context))
      throw std::runtime_error("DepthRenderer: eglMakeCurrent (surfaceless) failed (EGL error " +
                               eglErrorText() + ")");
  }

  void freeMujoco() {
    if (!have_mj) return;
    mjr_freeContext(&con);
    mjv_freeScene(&scn);
    have_mj = false;
    model_uid = 0;
  }

  /// (Re)builds MuJoCo's GL context and abstract scene for the world's model.
  void prepare(MujocoWorld& world) {
    if (have_mj && model_uid == world.uid()) return;
    freeMujoco();
    mjModel* m = world.model();
    // No anti-aliasing (it would blend segmentation colours and depths across edges) and no
    // shadow map (never drawn in segmentation mode; 4096^2 by default).
    m->vis.quality.offsamples = 0;
    m->vis.quality.shadowsize = 0;
    mjr_defaultContext(&con);
    mjv_defaultScene(&scn);
    mjr_makeContext(m, &con, mjFONTSCALE_50);
    mjv_makeScene(m, &scn, m->ngeom + 16);
    have_mj = true;
    model_uid = world.uid();
    mjr_setBuffer(mjFB_OFFSCREEN, &con);
    if (con.currentBuffer != mjFB_OFFSCREEN)
      throw std::runtime_error("DepthRenderer: MuJoCo's offscreen framebuffer is unavailable");

    mjv_defaultOption(&opt);
    // Only geoms, as a depth sensor sees them: no sites, joints, frames, lights or other decor.
    for (int i = 0; i < mjNVISFLAG; ++i) opt.flags[i] = 0;
    opt.flags[mjVIS_STATIC] = 1;  // geoms of bodies welded to the world (the stairs) are drawn
    opt.flags[mjVIS_SKIN] = 1;
    for (int i = 0; i < mjNGROUP; ++i) opt.sitegroup[i] = 0;
    mjv_defaultCamera(&cam);

    // Segmentation: constant colour = scene index + 1, no lighting, textures, fog or blending.
    for (int i = 0; i < mjNRNDFLAG; ++i) scn.flags[i] = 0;
    scn.flags[mjRND_SEGMENT] = 1;
    scn.flags[mjRND_IDCOLOR] = 1;
    scn.flags[mjRND_CULL_FACE] = 1;

    geom_surface.assign(m->ngeom, 0);
    for (int g = 0; g < m->ngeom; ++g) geom_surface[g] = surfaceIdFromName(mj_id2name(m, mjOBJ_GEOM, g));
  }
};

DepthRenderer::DepthRenderer() : impl_(std::make_unique<Impl>()) {}
DepthRenderer::~DepthRenderer() = default;

void DepthRenderer::setSurfaces(const std::vector<Surface>& surfaces, double margin) {
  if (!(std::isfinite(margin) && margin >= 0.0))
    throw InputError("DepthRenderer: surface margin must be finite and >= 0");
  auto& xy = impl_->surface_xy;
  xy.clear();
  impl_->surface_margin = margin;
  for (const auto& s : surfaces) {
    if (s.id <= 0 || s.polygon.vertices.size() < 3) continue;
    if (s.id >= static_cast<int>(xy.size())) xy.resize(s.id + 1);
    xy[s.id].clear();
    for (const auto& v : s.polygon.vertices) xy[s.id].emplace_back(v.x(), v.y());
  }
}

namespace {
/// Inside the polygon, or within `margin` of its boundary.
bool nearPolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p, double margin) {
  if (pointInPolygon(poly, p)) return true;
  const double m2 = margin * margin;
  for (size_t i = 0, n = poly.size(); i < n; ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d ab = poly[(i + 1) % n] - a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    if ((a + s * ab - p).squaredNorm() <= m2) return true;
  }
  return false;
}
}  // namespace

void DepthRenderer::clipPlanes(float min_range, float max_range, double& znear, double& zfar) {
  znear = std::clamp(0.5 * static_cast<double>(min_range), 0.005, 0.05);
  zfar = 2.0 * static_cast<double>(max_range) + 1.0;
}

void DepthRenderer::render(MujocoWorld& world, const Pose& T_world_cam, const CameraIntrinsics& K,
                           float min_range, float max_range, DepthImage& depth, cv::Mat1i* labels) {
  const std::string why = K.validate();
  if (!why.empty()) throw InputError("DepthRenderer: intrinsics: " + why);
  if (std::abs(K.fx - K.fy) > 1e-6 * K.fx)
    throw InputError("DepthRenderer: fx (" + std::to_string(K.fx) + ") != fy (" + std::to_string(K.fy) +
                     "): MuJoCo renders square pixels only");
  if (!T_world_cam.isFinite()) throw InputError("DepthRenderer: non-finite camera pose");
  if (!(std::isfinite(min_range) && std::isfinite(max_range) && min_range > 0.0f && min_range < max_range))
    throw InputError("DepthRenderer: range must satisfy 0 < min_range < max_range (got " +
                     std::to_string(min_range) + ", " + std::to_string(max_range) + ")");

  Impl& s = *impl_;
  s.makeCurrent();
  s.prepare(world);
  const int W = K.width, H = K.height;
  if (W > s.con.offWidth || H > s.con.offHeight)
    throw InputError("DepthRenderer: image " + std::to_string(W) + "x" + std::to_string(H) +
                     " is larger than the model's offscreen buffer " + std::to_string(s.con.offWidth) + "x" +
                     std::to_string(s.con.offHeight) + "; set <visual><global offwidth=\"" + std::to_string(W) +
                     "\" offheight=\"" + std::to_string(H) + "\"/> in the MJCF");

  const mjModel* m = world.model();
  mjData* d = world.data();
  mjv_updateScene(m, d, &s.opt, nullptr, &s.cam, mjCAT_STATIC | mjCAT_DYNAMIC, &s.scn);

  // The GL camera: forward = optical z, up = -optical y (so right = forward x up = optical x).
  // Frustum at the near plane n, chosen so that GL pixel centres (i + 0.5) fall on the rays of
  // CameraIntrinsics' pixel centres (integer u, v): left/right = n (-0.5 - cx) / fx and
  // n (W - 0.5 - cx) / fx (MuJoCo sets the half width from the viewport's aspect ratio, which
  // is why fx must equal fy, and takes the horizontal centre from frustum_center); image rows
  // run down while GL rows run up, so bottom/top = n (cy - H + 0.5) / fy and n (cy + 0.5) / fy.
  double n = 0, f = 0;
  clipPlanes(min_range, max_range, n, f);
  const Eigen::Matrix3d R = T_world_cam.R();
  const Eigen::Vector3d& t = T_world_cam.translation;
  for (int eye = 0; eye < 2; ++eye) {
    mjvGLCamera& c = s.scn.camera[eye];
    for (int i = 0; i < 3; ++i) {
      c.pos[i] = static_cast<float>(t[i]);
      c.forward[i] = static_cast<float>(R(i, 2));
      c.up[i] = static_cast<float>(-R(i, 1));
    }
    c.frustum_near = static_cast<float>(n);
    c.frustum_far = static_cast<float>(f);
    c.frustum_center = static_cast<float>(n * (0.5 * (W - 1) - K.cx) / K.fx);
    c.frustum_bottom = static_cast<float>(n * (K.cy - H + 0.5) / K.fy);
    c.frustum_top = static_cast<float>(n * (K.cy + 0.5) / K.fy);
  }
  s.scn.enabletransform = 0;
  s.scn.stereo = mjSTEREO_NONE;

  const mjrRect viewport{0, 0, W, H};
  mjr_render(viewport, &s.scn, &s.con);
  s.zbuf.resize(static_cast<size_t>(W) * H);
  if (labels) s.rgb.resize(static_cast<size_t>(W) * H * 3);
  mjr_readPixels(labels ? s.rgb.data() : nullptr, s.zbuf.data(), viewport, &s.con);

  // Linearise the (non-linear, bottom-up) depth buffer: for a perspective frustum the buffer
  // holds d = (1/n - 1/z) / (1/n - 1/f), so z = n / (1 - d (1 - n / f)).
  depth.depth.create(H, W);
  const double k = 1.0 - n / f;
  for (int j = 0; j < H; ++j) {
    const float* src = s.zbuf.data() + static_cast<size_t>(j) * W;
    float* dst = depth.depth.ptr<float>(H - 1 - j);
    for (int i = 0; i < W; ++i) {
      const double dv = src[i];
      float z = 0.0f;
      if (dv < 1.0) {
        z = static_cast<float>(n / (1.0 - dv * k));
        if (!(z >= min_range && z <= max_range)) z = 0.0f;
      }
      dst[i] = z;
    }
  }
  if (!labels) return;

  // Labels: decode the scene-geom index from the colour, map the model geom to its surface id,
  // and keep it only where the pixel lies on that geom's top face.
  struct TopFace {
    int type = -1;
    Eigen::Vector3d pos;
    Eigen::Matrix3d R;
    Eigen::Vector3d size;
    bool up = false;
    // Meshes: the face planes n . x = d (world), outward normals, one per triangle.
    std::vector<Eigen::Vector3d> plane_n;
    std::vector<double> plane_d;
  };
  std::vector<TopFace> faces(m->ngeom);
  for (int g = 0; g < m->ngeom; ++g) {
    if (s.geom_surface[g] == 0) continue;
    TopFace& tf = faces[g];
    tf.type = m->geom_type[g];
    const mjtNum* xp = d->geom_xpos + 3 * g;
    const mjtNum* xm = d->geom_xmat + 9 * g;  // row major
    tf.pos = Eigen::Vector3d(xp[0], xp[1], xp[2]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) tf.R(r, c) = xm[3 * r + c];
    tf.size = Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
    if (tf.type == mjGEOM_PLANE) {
      // Seen from above only: the camera must be on the plane's normal side.
      tf.up = tf.R(2, 2) > kCosUp && (t - tf.pos).dot(tf.R.col(2)) > 0.0;
    } else if (tf.type == mjGEOM_MESH && m->geom_dataid[g] >= 0) {
      // MuJoCo draws a vertex-only mesh as its convex hull (mesh_face): the face a surface point
      // lies on is the plane it is closest to, argmax_f (n_f . p - d_f), as for a box.
      const int mesh = m->geom_dataid[g];
      const float* vert = m->mesh_vert + 3 * m->mesh_vertadr[mesh];
      auto world = [&](int i) {
        return Eigen::Vector3d(tf.pos + tf.R * Eigen::Vector3d(vert[3 * i], vert[3 * i + 1], vert[3 * i + 2]));
      };
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (int i = 0; i < m->mesh_vertnum[mesh]; ++i) centre += world(i);
      centre /= std::max(1, m->mesh_vertnum[mesh]);
      for (int f = 0; f < m->mesh_facenum[mesh]; ++f) {
        const int* tri = m->mesh_face + 3 * (m->mesh_faceadr[mesh] + f);
        const Eigen::Vector3d a = world(tri[0]), b = world(tri[1]), c = world(tri[2]);
        Eigen::Vector3d nn = (b - a).cross(c - a);
        if (nn.norm() < 1e-12) continue;
        nn.normalize();
        if (nn.dot(a - centre) < 0) nn = -nn;  // outward (the hull is convex)
        tf.plane_n.push_back(nn);
        tf.plane_d.push_back(nn.dot(a));
      }
      tf.up = !tf.plane_n.empty();
    } else if (tf.type == mjGEOM_BOX || tf.type == mjGEOM_CYLINDER) {
      tf.up = true;
    }
  }

  labels->create(H, W);
  for (int j = 0; j < H; ++j) {
    const unsigned char* px = s.rgb.data() + static_cast<size_t>(j) * W * 3;
    const int v = H - 1 - j;
    int* out = labels->ptr<int>(v);
    const float* zrow = depth.depth.ptr<float>(v);
    for (int u = 0; u < W; ++u) {
      out[u] = 0;
      const int id = px[3 * u] | (px[3 * u + 1] << 8) | (px[3 * u + 2] << 16);
      const float z = zrow[u];
      if (id == 0 || z <= 0.0f) continue;
      const int seg = id - 1;
      if (seg >= s.scn.ngeom) continue;
      const mjvGeom& vg = s.scn.geoms[seg];
      if (vg.objtype != mjOBJ_GEOM || vg.objid < 0 || vg.objid >= m->ngeom) continue;
      const int g = vg.objid;
      const int k_id = s.geom_surface[g];
      if (k_id == 0) continue;
      const TopFace& tf = faces[g];
      if (!tf.up) continue;
      const Eigen::Vector3d p = T_world_cam * K.backProject(u, v, z);
      bool top = false;
      switch (tf.type) {
        case mjGEOM_PLANE:
          top = true;
          break;
        case mjGEOM_BOX: {
          // The face hit is the one the point is closest to, i.e. argmax_i (|l_i| - size_i).
          const Eigen::Vector3d l = tf.R.transpose() * (p - tf.pos);
          int axis = 0;
          double best = -1e300;
          for (int a = 0; a < 3; ++a) {
            const double r = std::abs(l[a]) - tf.size[a];
            if (r > best) best = r, axis = a;
          }
          const double normal_z = (l[axis] >= 0 ? 1.0 : -1.0) * tf.R(2, axis);
          top = normal_z > kCosUp;
          break;
        }
        case mjGEOM_CYLINDER: {
          // Cap (|l_z| - half height) or side (radial distance - radius), whichever is closer.
          const Eigen::Vector3d l = tf.R.transpose() * (p - tf.pos);
          const bool cap = std::abs(l.z()) - tf.size[1] >= std::hypot(l.x(), l.y()) - tf.size[0];
          top = cap && (l.z() >= 0 ? 1.0 : -1.0) * tf.R(2, 2) > kCosUp;
          break;
        }
        case mjGEOM_MESH: {
          size_t best_f = 0;
          double best = -1e300;
          for (size_t f = 0; f < tf.plane_n.size(); ++f) {
            const double r = tf.plane_n[f].dot(p) - tf.plane_d[f];
            if (r > best) best = r, best_f = f;
          }
          top = tf.plane_n[best_f].z() > kCosUp;
          break;
        }
        default:
          break;
      }
      if (top && k_id < static_cast<int>(s.surface_xy.size()) && !s.surface_xy[k_id].empty())
        top = nearPolygon(s.surface_xy[k_id], p.head<2>(), s.surface_margin);
      if (top) out[u] = k_id;
    }
  }
}

}  // namespace polygmap::sim
