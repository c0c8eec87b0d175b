#pragma once
/// @file RANSAC plane fit with a least-squares refit on the inliers (paper, "Polygon Map":
/// "within the extracted polygonal areas, we apply the RANSAC algorithm for plane fitting").

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "polygmap/perception/perception_params.hpp"

namespace polygmap::perception {

/// A plane n . p = d fitted to 3D points (camera optical frame, m), n unit and oriented towards
/// the camera at the origin (d < 0 for a plane in front of it).
struct PlaneFit {
  bool ok = false;
  const char* reason = "";  ///< why the fit was refused (static text), empty when ok
  bool has_plane = false;   ///< a refit plane exists (also when refused for its outlier ratio)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  int num_points = 0;
  int num_inliers = 0;
  double inlier_ratio = 0.0;  ///< inliers / points, for the refit plane
  double rms = 0.0;           ///< RMS point-to-plane distance of the inliers, m
};

/// RANSAC over `max_trials` 3-point hypotheses (scored on an even subset of at most
/// `max_hypothesis_points` points), inliers within `residual_threshold`, then a total least
/// squares refit (centroid + smallest eigenvector of the scatter) on the best hypothesis'
/// inliers over all points, repeated on each refit's own inliers (at most 4 refits, until the
/// inlier count stops changing), then inliers and RMS recounted for the refit plane. Refused when
/// the outlier fraction exceeds `max_outlier_ratio` (an outlier: beyond both the band and
/// `outlier_sigmas` of the sensor's noise at its depth) or there are fewer than `min_points`.
/// Deterministic for a given seed.
class RansacPlaneFitter {
 public:
  /// A fitter with `params`; fit() is deterministic for its seed.
  /// The buffers are sized up front for a region of 2 max_points points (a pooled frame gives
  /// each thread whichever region comes next, so a warm thread may meet its largest one late).
  explicit RansacPlaneFitter(const RansacParams& params);
  /// Not safe to call concurrently on one fitter (it reuses a scratch buffer).
  PlaneFit fit(const std::vector<Eigen::Vector3f>& points, uint32_t seed) const;

 private:
  RansacParams params_;
  mutable std::vector<float> sx_, sy_, sz_;  // the scoring subset, structure of arrays (reused)
  mutable std::vector<float> ax_, ay_, az_;  // every point, structure of arrays (the refits)
};

}  // namespace polygmap::perception
