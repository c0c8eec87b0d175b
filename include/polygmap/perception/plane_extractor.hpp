#pragma once
/// @file The whole perception stage for one depth frame: validity mask -> dropout fill -> anisotropic diffusion
/// -> normal map -> edges and contours -> RANSAC plane per polygon -> world-frame polygons
/// (paper, "Polygon Map").

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "polygmap/core/camera.hpp"
#include "polygmap/core/depth_image.hpp"
#include "polygmap/core/polygon.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/core/worker_pool.hpp"
#include "polygmap/perception/contour_extractor.hpp"
#include "polygmap/perception/depth_filter.hpp"
#include "polygmap/perception/edge_growth.hpp"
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
  double planes = 0.0;     ///< region labels, point gathering, RANSAC + refit, region splits
  double world = 0.0;      ///< tilt filter, edge growth, vertices on the plane in the world frame, output
  double total = 0.0;
};

/// What happened to one image region.
struct RegionReport {
  std::vector<cv::Point2f> polygon_px;  ///< approxPolyDP polygon, input-resolution pixels
  double area_px = 0.0;                 ///< region area, input-resolution px^2
  bool kept = false;                    ///< became an output polygon
  const char* status = "";              ///< why it was dropped (static text), "kept" otherwise
  int polygon_index = -1;               ///< index into PerceptionResult::polygons when kept
  /// Vertex moves of the outline's refinement (corner refinement, edge growth, vertex snap) put
  /// back because they would have folded it (crossed a neighbouring edge, left the image).
  int moves_undone = 0;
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
/// reused frame to frame: a warm one-thread frame allocates nothing (on the worker pool a thread's
/// scratch may still grow the first time it meets a larger band or region).
///
/// With PerceptionParams::threads > 1 the frame's work is shared with worker threads: the image
/// stages in bands of rows, the plane stage by region. The output is the same, bit for bit, as
/// with one thread (each band and region is computed exactly as in the single-threaded order;
/// the results are put together in the same order). One extractor is used by one thread at a time.
class PlaneExtractor {
 public:
  /// Throws InputError for invalid parameters or intrinsics.
  PlaneExtractor(const PerceptionParams& params, const CameraIntrinsics& intrinsics);
  ~PlaneExtractor();
  PlaneExtractor(PlaneExtractor&&) noexcept;
  PlaneExtractor& operator=(PlaneExtractor&&) noexcept;

  /// Extracts world-frame polygons from `frame` (metres) seen from `T_world_cam` (pose of the
  /// camera optical frame in the world, at the frame's stamp). Never throws for bad frames: the
  /// result is empty with `reason` set (size mismatch, no valid depth, non-finite pose...).
  PerceptionResult extract(const DepthImage& frame, const Pose& T_world_cam);
  /// Same, reusing `out`'s storage.
  void extract(const DepthImage& frame, const Pose& T_world_cam, PerceptionResult& out);

  /// Stage timings measure wall time (default) or, when on, the calling thread's CPU time
  /// (robust on a loaded machine; used by the benchmark for one thread). Process-wide setting.
  static void useThreadCpuClock(bool on);

  /// The parameters and the input (full-resolution) intrinsics it was built with.
  const PerceptionParams& params() const { return params_; }
  const CameraIntrinsics& intrinsics() const { return K_; }
  /// Threads that run a frame (PerceptionParams::threads, 0 resolved to the hardware's).
  int threads() const;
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
  struct Scratch;     // one thread's scratch of the plane stage
  struct Candidate;   // one polygon a region gives (itself, or a part of it), before the output
  struct RegionWork;  // one region's points and candidates
  void planeStage(const DepthImage& frame, const Pose& T, PerceptionResult& out, size_t& n_poly, size_t& n_reg);
  // The region's planes (fit; the split of a region enclosing others or not on one plane) into
  // its candidates, with the thread's scratch.
  void fitRegion(int index, Scratch& w);
  // One candidate's world polygon: tilt test, edge growth, vertices on the plane, fold check,
  // metric area.
  void worldPolygon(Candidate& c, const Pose& T, Scratch& w, Timestamp stamp) const;
  // The largest connected part of region `index`'s pixels not yet in a part (within_part: of
  // the last part's pixels, w.mask) lying within `band` (m) of `fit`'s plane, into w.mask,
  // w.split_region and its points. Returns why there is none, or nullptr.
  const char* splitRegion(int index, const PlaneFit& fit, double band, bool within_part, Scratch& w);
  // w.mask = the pixels of `source` (w.roi-sized) within `band` (m) of `fit`'s plane in the
  // filtered depth; returns their count.
  int onPlane(const PlaneFit& fit, double band, const cv::Mat1b& source, Scratch& w) const;
  // Full-resolution points of `depth` where `mask` == value, on an even grid anchored at `grid`
  // (processing pixels), of about max_points for a region of `region_px` processing pixels; only
  // grid points inside `within` (default: all of `grid`) are visited. `mask` covers the processing
  // pixels from `mask_origin` on. `smoothed` gets the filtered depth's point at each sample.
  void gatherPoints(const cv::Mat1b& mask, cv::Point mask_origin, uint8_t value, const cv::Rect& grid, int region_px,
                    const cv::Mat1f& depth, std::vector<Eigen::Vector3f>& out, std::vector<Eigen::Vector3f>& smoothed,
                    const cv::Rect* within = nullptr) const;
  // Refuses an accepted fit whose region is not planar within residual_threshold in the smoothed
  // (filtered) depth (RansacParams::max_smoothed_outlier_ratio): it goes to the split.
  void checkSmoothed(PlaneFit& fit, const std::vector<Eigen::Vector3f>& smoothed) const;
  // The processing pixel nearest to a full-resolution point, and to a smoothed point (camera frame).
  cv::Point processingPixel(const Eigen::Vector3f& q) const;
  cv::Point smoothedPixel(const Eigen::Vector3f& q) const;
  // A polygon vertex (input-resolution pixel p, its ray, ray-plane parameter t) on the region's
  // plane, camera frame: the ray-plane point, or the measured point snapped onto the plane.
  Eigen::Vector3d vertexOnPlane(const cv::Point2f& p, const Eigen::Vector3d& ray, double t, const PlaneFit& fit) const;

  PerceptionParams params_;
  CameraIntrinsics K_, Kp_;
  int factor_ = 1;
  int iterations_ = 0;
  std::unique_ptr<WorkerPool> pool_;
  DropoutFiller fill_;
  AnisotropicDiffusion diffusion_;
  ContourExtractor contours_;
  cv::Mat1f filtered_;  // processing resolution
  cv::Mat1b pvalid_;
  mutable cv::Mat3f normals_;
  mutable bool normals_stale_ = false;
  cv::Mat1b nvalid_;
  cv::Mat3b colour_;
  cv::Mat1b labels_;
  std::vector<ImageRegion> regions_;
  std::vector<int> region_px_;
  std::vector<int> region_level_;   // per region: pixels whose normal is near level (planeStage)
  std::vector<std::vector<int>> band_prefix_;  // per band of rows: one row's prefix count of near-level normals
  std::vector<int> band_counts_;    // per band: region pixels and near-level pixels
  cv::Mat1b level_;                 // 255: a near-level normal (in a blob), processing resolution
  RectMorphology level_morphology_;
  std::vector<RegionWork> work_;                 // per region (reused across frames)
  std::vector<std::unique_ptr<Scratch>> scratch_;  // per thread
  std::vector<float> ray_x_, ray_y_;  // (u - cx) / fx and (v - cy) / fy at full resolution
  SparePool<Polygon3> spare_polygons_;     // for PerceptionResult::polygons
  SparePool<RegionReport> spare_reports_;  // for PerceptionResult::regions
  std::vector<cv::Point> corners_;  // a contour's corners, for the label fill (chainCorners)
  PolygonFiller filler_;
  const cv::Mat1f* last_depth_ = nullptr;
  Eigen::Matrix3d world_R_ = Eigen::Matrix3d::Identity();  // the frame's camera rotation in the world
  double cos_tilt_ = 0.0;                                   // cos(max_tilt_deg)
};

}  // namespace polygmap::perception
