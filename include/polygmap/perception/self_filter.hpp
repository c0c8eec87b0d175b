#pragma once
/// @file The self-filter: removes the robot's own legs and feet from a depth frame before
/// perception. A downward camera on a humanoid sees its thighs, shanks and feet; their surfaces
/// fit planes (a foot's top is a level 26 x 9.6 cm rectangle 5 cm above the tread) and would enter
/// the map as spurious walkable polygons, and they hide the tread under them from the map's
/// visibility vote. The body's pose comes from the joint encoders and the fixed camera mount
/// only (ᶜT_link = (ᴮT_camera)⁻¹ ᴮT_link), so the filter does not depend on the odometry.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "polygmap/core/camera.hpp"
#include "polygmap/core/humanoid.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/core/sensor_data.hpp"

namespace polygmap::perception {

/// A capsule in the camera optical frame: the points within `radius` of segment a-b, m.
struct BodyCapsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// A box in the camera optical frame: the points p with lo <= ᴾT_camera p <= hi (per axis),
/// where ᶜT_part = `T_cam_part` is the box frame in the camera frame, m.
struct BodyBox {
  Pose T_cam_part;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
};

/// The region of camera space the robot's body occupies (already inflated by any margin).
struct BodyShape {
  std::vector<BodyCapsule> capsules;
  std::vector<BodyBox> boxes;
};

/// The legs of the humanoid in the camera frame, inflated by `margin` (m): per leg a thigh capsule
/// (hip to knee, radius thigh_radius + margin), a shank capsule (knee to ankle, shank_radius +
/// margin) and a foot box over the sole rectangle grown by `margin` forward, back and sideways,
/// from `sole_clearance` above the sole up to foot_top + margin. The foot box is not grown below
/// the sole: the tread the foot stands on stays in the frame right up to the sole's outline.
/// `q` is the 12 joint angles (`kLegJointNames`, left leg first); ᴮT_camera the camera mount.
BodyShape legShapeInCamera(const HumanoidKinematics& kinematics, const LegJointVector& q, const Pose& T_base_camera,
                           double margin, double sole_clearance = 0.01);

/// Removes (sets to 0, "no data") every valid pixel whose back-projected point lies inside the
/// body shape. Only the pixels inside each part's projected bounding rectangle are tested; a part
/// wholly behind the camera is skipped. Pure geometry on the frame, no allocation.
class SelfFilter {
 public:
  /// Throws InputError for invalid intrinsics or an empty range.
  SelfFilter(const CameraIntrinsics& intrinsics, float min_range, float max_range);

  /// Returns the number of pixels removed. `depth` must match the intrinsics (else InputError).
  int apply(cv::Mat1f& depth, const BodyShape& body) const;

 private:
  // The pixel rectangle [u0, u1) x [v0, v1) covering the camera-frame box [lo, hi]; empty when it
  // lies wholly nearer than min_range.
  cv::Rect projectedRect(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const;
  CameraIntrinsics K_;
  float min_range_, max_range_;
};

}  // namespace polygmap::perception
