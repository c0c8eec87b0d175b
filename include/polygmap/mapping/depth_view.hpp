#pragma once
/// @file What the camera saw in a frame, as the polygon map uses it (see-through test, voted
/// outlines, drop-off edges).

#include "polygmap/core/camera.hpp"
#include "polygmap/core/depth_image.hpp"
#include "polygmap/core/pose.hpp"

namespace polygmap::mapping {

/// What the camera saw in a frame: for the see-through test (a map polygon whose interior is seen
/// *beyond* its plane was not really there), the voted outlines' depth tests and the drop-off
/// edges of the XY offset (edge_registration.hpp).
struct DepthView {
  Pose T_world_cam;              ///< camera optical frame in the world
  CameraIntrinsics intrinsics;
  const DepthImage* depth = nullptr;  ///< must outlive the addFrame call
  float min_range = 0.25f, max_range = 4.0f;
  /// The depth's axial noise, sigma(z) = noise_sigma_a + noise_sigma_b z^2 (m, z in m): the
  /// voted outline's depth tests allow MapParams::vote_noise_sigmas of it (0, 0: fixed margins).
  double noise_sigma_a = 0.0, noise_sigma_b = 0.0;
};

}  // namespace polygmap::mapping
