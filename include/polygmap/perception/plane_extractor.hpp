#pragma once
/// @file The whole perception stage for one depth frame: validity mask -> dropout fill -> anisotropic diffusion
/// -> normal map -> edges and contours -> RANSAC plane per polygon -> world-frame polygons
/// (paper, "Polygon Map").

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "polygmap/core/camera.hpp"
#include "polygmap/core/depth_image.hpp"
#include "polygmap/core/polygon.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/perception/contour_extractor.hpp"
#include "polygmap/perception/depth_filter.hpp"
#include "polygmap/perception/normal_map.hpp"
#include "polygmap/perception/perception_params.hpp"
#include "polygmap/perception/plane_fitter.hpp"
#include "polygmap/perception/polygon_raster.hpp"
#include "polygmap/perception/rect_morphology.hpp"
#include "polygmap/perception/spare_pool.hpp"

namespace polygmap::perception {

/// Wall time of each stage of one frame, ms.
struct StageTimings {
  double validity = 0.0;   ///< validity mask (+ downsampling to the processing scale, + dropout fill)
  double diffusion = 0.0;  ///< anisotropic diffusion
  double normals = 0.0;    ///< normal map and its 8-bit image
  double contours = 0.0;   ///< Canny, closing, contours, approxPolyDP
  double planes = 0.0;     ///< region masks, point gathering, RANSAC + refit, vertex projection
  double world = 0.0;      ///< transform to the world frame, tilt filter
  double total = 0.0;
};

/// What happened to one image region.
struct RegionReport {
  std::vector<cv::Point2f> polygon_px;  ///< approxPolyDP polygon, input-resolution pixels
  double area_px = 0.0;                 ///< region area, input-resolution px^2
  bool kept = false;                    ///< became an output polygon
  const char* status = "";              ///< why it was dropped (static text), "kept" otherwise
  int polygon_index = -1;               ///< index into PerceptionResult::polygons when kept
};

/// The output of one frame.
struct PerceptionResult {
  std::vector<Polygon3> polygons;  ///< world frame, walkable (within max_tilt of up)
  std::string reason;              ///< non-empty when the frame was not processed (bad input)
  StageTimings timings;
  int valid_pixels = 0;
  std::vector<RegionReport> regions;
};

/// Runs the whole stage on frames of one camera. All buffers live in the extractor and are
/// reused frame to frame, so a warm frame allocates nothing (Canny, the morphology, contour
/// tracing, Douglas-Peucker and the polygon fill are the project's own reproductions of the
/// OpenCV calls, on those buffers). Not thread-safe: one extractor per thread.
class PlaneExtractor {
 public:
  /// Throws InputError for invalid parameters or intrinsics.
  PlaneExtractor(const PerceptionParams& params, const CameraIntrinsics& intrinsics);

  /// Extracts world-frame polygons from `frame` (metres) seen from `T_world_cam` (pose of the
  /// camera optical frame in the world, at the frame's stamp). Never throws for bad frames: the
  /// result is empty with `reason` set (size mismatch, no valid depth, non-finite pose...).
  PerceptionResult extract(const DepthImage& frame, const Pose& T_world_cam);
  /// Same, reusing `out`'s storage.
  void extract(const DepthImage& frame, const Pose& T_world_cam, PerceptionResult& out);

  /// Stage timings measure wall time (default) or, when on, the calling thread's CPU time
  /// (robust on a loaded machine; used by the benchmark). Process-wide setting.
  static void useThreadCpuClock(bool on);

  /// The parameters and the input (full-resolution) intrinsics it was built with.
  const PerceptionParams& params() const { return params_; }
  const CameraIntrinsics& intrinsics() const { return K_; }
  /// Processing-scale intrinsics and integer downsampling factor (1 = full resolution).
  const CameraIntrinsics& processingIntrinsics() const { return Kp_; }
  int factor() const { return factor_; }
  /// Intermediate images of the last frame (processing resolution), for overlays and tests.
  const cv::Mat1f& filteredDepth() const { return filtered_; }
  const cv::Mat1b& processingValid() const { return pvalid_; }
  /// Float normals of the last frame (computed on first use: the frame itself only needs the
  /// 8-bit normal image).
  const cv::Mat3f& normals() const;
  const cv::Mat3b& normalColour() const { return colour_; }
  const cv::Mat1b& edges() const { return contours_.edges(); }
  /// Diffusion iterations actually run at the processing scale (num_iter * scale^2, rounded).
  int diffusionIterations() const { return iterations_; }

 private:
  PerceptionParams params_;
  CameraIntrinsics K_, Kp_;
  int factor_ = 1;
  int iterations_ = 0;
  DropoutFiller fill_;
  AnisotropicDiffusion diffusion_;
  ContourExtractor contours_;
  RansacPlaneFitter fitter_;
  cv::Mat1f filtered_;  // processing resolution
  cv::Mat1b pvalid_;
  mutable cv::Mat3f normals_;
  mutable bool normals_stale_ = false;
  cv::Mat1b nvalid_;
  cv::Mat3b colour_;
  cv::Mat1b labels_;
  std::vector<ImageRegion> regions_;
  std::vector<std::vector<Eigen::Vector3f>> points_;
  std::vector<int> region_px_;
  // A polygon vertex (processing pixel p, input-resolution ray, ray-plane parameter t) on the
  // region's plane, camera frame: the ray-plane point, or the measured point snapped onto the plane.
  Eigen::Vector3d vertexOnPlane(const cv::Point2f& p, const Eigen::Vector3d& ray, double t, const PlaneFit& fit) const;
  // Moves each edge of a polygon (input-resolution pixels) outward over the pixels beyond it
  // that lie on the plane (PerceptionParams::edge_growth_px).
  void growEdges(std::vector<cv::Point2f>& poly, const PlaneFit& fit);
  struct GrownEdge {
    float shift0 = 0.0f, shift1 = 0.0f;  // px, outward, at the edge's start and end vertex
    cv::Point2f normal;                  // unit, outward
  };
  std::vector<GrownEdge> grown_;      // per polygon edge (reused across frames)
  std::vector<float> grow_runs_;      // per sample along an edge
  std::vector<float> grow_fit_;       // the runs' pairwise slopes, then intercepts
  std::vector<cv::Point2f> grow_old_; // the polygon before the move
  // Region splitting (a region whose edges did not close around one plane).
  const char* splitRegion(int index, const PlaneFit& fit, ImageRegion& out);
  // Full-resolution points of `depth` where `mask` (processing resolution) == value inside roi,
  // on a grid anchored at roi; only its points inside `within` (processing resolution, default:
  // all of roi) are visited: a small part of a large region is sampled on the region's grid
  // without walking the region's whole box.
  void gatherPoints(const cv::Mat1b& mask, uint8_t value, const cv::Rect& roi, int region_px, const cv::Mat1f& depth,
                    std::vector<Eigen::Vector3f>& out, const cv::Rect* within = nullptr) const;
  std::vector<float> ray_x_, ray_y_;  // (u - cx) / fx and (v - cy) / fy at full resolution
  RectMorphology morphology_;  // the 3x3 opening of a region's on-plane pixels
  SparePool<Polygon3> spare_polygons_;     // for PerceptionResult::polygons
  SparePool<RegionReport> spare_reports_;  // for PerceptionResult::regions
  ContourTracer tracer_;           // the split's external contours
  ContourSet split_contours_;
  std::vector<cv::Point> corners_;  // a contour's corners, for the fill (chainCorners)
  PolygonFiller filler_;
  const cv::Mat1f* last_depth_ = nullptr;
  cv::Mat1b split_mask_;
  cv::Mat1b split_part_;
  ImageRegion split_region_;
  std::vector<Eigen::Vector3f> split_points_;
};

}  // namespace polygmap::perception
