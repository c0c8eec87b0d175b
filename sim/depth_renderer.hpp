#pragma once
/// @file The simulated depth camera: MuJoCo offscreen rendering in a headless EGL context
/// (Mesa surfaceless platform, no GPU or display needed), converted to metric depth, plus a
/// ground-truth label image of the walkable surface each pixel sees.

#include <memory>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "polygmap/core/camera.hpp"
#include "polygmap/core/depth_image.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/core/surface.hpp"
#include "sim/mujoco_world.hpp"

namespace polygmap::sim {

/// Renders what an ideal (noise-free) pinhole depth camera sees in a MujocoWorld.
///
/// Frames: the camera pose is T_world_cam of the camera OPTICAL frame (x right, y down,
/// z forward; REP-103); the output depth is z along the optical axis in metres (not the ray
/// length), row v = image row from the top, column u from the left, pixel centres at integer
/// (u, v) as in CameraIntrinsics. Pixels whose depth lies outside [min_range, max_range]
/// (including "nothing hit") are 0.
///
/// Every geom MuJoCo draws is seen, including the robot's own mocap links (label 0). Sites are
/// not drawn; geom groups 0-2 are drawn (MuJoCo's default visibility).
///
/// Labels: a pixel gets surface id k (> 0) when it sees the TOP face of a geom named
/// `surface_<k>_...` (or `surface_<k>`) and the face of that geom its back-projected point lies on
/// has an upward normal (within 25 deg of +z). The face is the one whose plane the point is
/// closest to (argmax over faces of the signed distance: exact for boxes, cylinders and the
/// convex hulls MuJoCo draws for vertex-only meshes); planes count when seen from above; other
/// geom types never carry labels. See also setSurfaces(). Everything else (risers, sides, the robot, background) and pixels with invalid depth
/// get 0. Segmentation rendering (MuJoCo's mjRND_SEGMENT | mjRND_IDCOLOR) identifies the geom;
/// depth and labels come from the same single render pass.
///
/// Requirements, checked with InputError: fx == fy (MuJoCo's frustum has square pixels; the
/// principal point may be anywhere: it is rendered with an off-centre frustum), and the model's
/// offscreen buffer `<visual><global offwidth=".." offheight=".."/>` at least the image size.
/// The renderer switches the model's offscreen multisampling off (vis.quality.offsamples = 0:
/// anti-aliasing would blend segmentation colours and depths at edges) and its shadow map off.
///
/// Not thread-safe: one renderer per thread. Each renderer owns an EGL context and a MuJoCo GL
/// context for the model last rendered (rebuilt when a different world is passed).
class DepthRenderer {
 public:
  /// Creates the headless EGL context.
  /// @throws std::runtime_error when EGL (Mesa surfaceless) is unavailable, naming the step.
  DepthRenderer();
  ~DepthRenderer();
  DepthRenderer(const DepthRenderer&) = delete;
  DepthRenderer& operator=(const DepthRenderer&) = delete;

  /// Renders `world` (as of its last forward()) from camera pose T_world_cam with intrinsics K.
  /// `depth.depth` is (re)allocated to K.height x K.width; `depth.stamp` is left unchanged.
  /// `labels`, when not null, receives the surface id image (same size, 0 = none).
  /// @throws InputError for invalid intrinsics, fx != fy, a non-finite pose, a bad range or an
  /// image larger than the model's offscreen buffer.
  void render(MujocoWorld& world, const Pose& T_world_cam, const CameraIntrinsics& K, float min_range,
              float max_range, DepthImage& depth, cv::Mat1i* labels = nullptr);

  /// Restricts labels to the ground-truth surface polygons: a pixel keeps surface id k only
  /// where its back-projected point's xy lies inside surface k's polygon or within `margin` (m)
  /// of it, so parts of a top face that are not walkable ground truth (e.g. a tread's back under
  /// the next tread's nosing, seen from a low angle) get 0, as the analytic raycast() gives.
  /// Ids not in the list keep the geom-based label. An empty list switches this off (default).
  void setSurfaces(const std::vector<Surface>& surfaces, double margin = 0.0005);

  /// Near and far clip planes used for a range (m): near = clamp(min_range / 2, 5 mm, 5 cm)
  /// keeps depth resolution (the depth buffer's error grows as z^2 / near) while geometry
  /// between near and min_range is still drawn (and so hides what is behind it, as on a real
  /// sensor); far = 2 max_range + 1.
  static void clipPlanes(float min_range, float max_range, double& znear, double& zfar);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace polygmap::sim
