#pragma once
/// @file Edges and closed regions of the normal image (paper, "Polygon Map": Sobel/Canny edges
/// of the normal map, contours, polygons).

#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "polygmap/core/worker_pool.hpp"
#include "polygmap/perception/canny.hpp"
#include "polygmap/perception/contour_tracer.hpp"
#include "polygmap/perception/perception_params.hpp"
#include "polygmap/perception/point_span.hpp"
#include "polygmap/perception/rect_morphology.hpp"
#include "polygmap/perception/spare_pool.hpp"

namespace polygmap::perception {

/// A closed region of the image bounded by edges: a candidate planar surface, in the pixel
/// coordinates of the image it was found in (the processing scale).
struct ImageRegion {
  std::vector<cv::Point> contour;  ///< the region's boundary (an inner contour of the edge image)
  std::vector<cv::Point> polygon;  ///< approxPolyDP of the contour (simplifyContour)
  /// The polygon's vertices refined to sub-pixel corners: each vertex is the intersection of
  /// the lines fitted to the contour runs of its two edges (Douglas-Peucker keeps contour points,
  /// which cut rounded corners by up to epsilon); equals `polygon` when refinement is off.
  std::vector<cv::Point2f> refined;
  double area_px = 0.0;            ///< contour area, px^2 of the processing image
  /// `polygon` and `refined` are simple polygons (SimplifyStatus::Ok; false only for an outline
  /// no simplification could make simple).
  bool simple = true;
  int moves_undone = 0;  ///< refined vertices put back to `polygon`'s (their move folded the outline)
};

/// The corners of a closed 8-connected chain (findContours with CHAIN_APPROX_NONE): runs of equal
/// steps reduced to their ends. The same polygon — its edges are horizontal, vertical or
/// diagonal, which rasterise exactly — so a polygon fill paints the same pixels, setting up a few
/// dozen edges instead of one per boundary pixel. Chains with fewer than 3 corners are copied.
void chainCorners(PointSpan chain, std::vector<cv::Point>& corners);

/// cv::contourArea (unsigned) of a closed contour given as a span, without copying it.
double chainArea(PointSpan contour);

/// The corner refinement's moves alone (refinePolygon without its fold check): each vertex of the
/// Douglas-Peucker `polygon` to where the lines fitted to its two contour runs meet (trimmed by
/// 15 % at both ends, total least squares), when that is within `max_shift` px and the runs are
/// not nearly parallel. The result may cross itself.
void refineCorners(const std::vector<cv::Point>& contour, const std::vector<cv::Point>& polygon, double max_shift,
                   std::vector<cv::Point2f>& refined);

/// Corner refinement of a Douglas-Peucker polygon against its contour (see ImageRegion::refined):
/// each vertex moves (by at most `max_shift`, px) to where the lines fitted to its two contour
/// runs meet. A move that would fold the outline is undone for that vertex: while the refined
/// polygon crosses itself, the farthest-moved vertex of the crossing edges goes back
/// (undoFoldingMoves); a corner beyond the image border that folds nothing stays (the surface
/// goes on there). So a simple `polygon` gives a simple `refined`. Returns the number of vertices
/// put back.
int refinePolygon(const std::vector<cv::Point>& contour, const std::vector<cv::Point>& polygon, double max_shift,
                  std::vector<cv::Point2f>& refined);

/// What simplifyContour made of a contour.
enum class SimplifyStatus {
  Ok,           ///< a simple polygon of >= 3 vertices
  Degenerate,   ///< the first simplification has fewer than 3 vertices (the reference drops these)
  SelfCrossing  ///< no simplification down to 1 px is simple, nor of a pinched contour's largest loop
};

/// A region's polygon from its contour (area `contour_area`): approxPolyDP with epsilon =
/// approx_epsilon x perimeter (the reference's rule), then, while the polygon's area falls short
/// of the contour's by more than approx_area_tolerance or the polygon crosses itself (Douglas-
/// Peucker bounds each point's distance, not the outline's shape: a cut across a narrow neck can
/// cross another edge), again with epsilon halved (not below 1 px); then the corner refinement
/// (refinePolygon) when refine_corners is on. A contour that pinches (visits a
/// pixel twice: two lobes of the region meeting at a pixel) has no simple polygon at any epsilon:
/// then its largest loop between the two visits is simplified instead (repeatedly, up to 8
/// pinches).
/// `moves_undone` (optional) gets refinePolygon's count.
SimplifyStatus simplifyContour(const std::vector<cv::Point>& contour, double contour_area, const ContourParams& params,
                               std::vector<cv::Point>& polygon, std::vector<cv::Point2f>& refined,
                               int* moves_undone = nullptr);

/// Normal image (8-bit, 3 channels) -> optional sharpening -> Canny (thresh1, thresh2) ->
/// morphological closing -> frame border -> contours with hierarchy -> inner contours (holes of
/// the edge image: regions enclosed by edges) with area >= min_area -> approxPolyDP.
///
/// Invalid normals: pixels without a normal are filled, for edge detection only, with the mean
/// colour of the valid normals in their 5x5 window (isolated dropouts then do not break a
/// surface into speckle); pixels with no valid normal in that window are marked as edges, so
/// large holes bound regions. A frame of `border` px is drawn on the edge image so a region
/// touching the image border is still closed (the reference's add_border_conditionally).
/// Kernel sizes and areas given at 640x480 are scaled to the processing image's resolution.
/// Regions come sorted by decreasing contour area; a region can enclose others (its contour is
/// its outer boundary), so painting them in this order labels each pixel with its innermost one.
class ContourExtractor {
 public:
  /// An extractor with `params` (kernel sizes and areas given at 640x480, scaled per image).
  explicit ContourExtractor(const ContourParams& params);

  /// Regions of `colour` (CV_8UC3, see NormalMap::toColour) with `normal_valid` (0/255).
  /// `regions` is cleared and refilled (its capacity reused). With a pool, the fill, Canny and
  /// the regions' simplification run in bands / side by side on its threads: the same result.
  void extract(const cv::Mat3b& colour, const cv::Mat1b& normal_valid, std::vector<ImageRegion>& regions,
               WorkerPool* pool = nullptr);

  /// The closed edge image of the last call (255 = edge or border), processing resolution.
  const cv::Mat1b& edges() const { return closed_; }
  /// The normal image of the last call with its invalid normals filled (Canny's input), and the
  /// invalid pixels without a valid normal in their 5x5 window (255; marked as edges).
  const cv::Mat3b& filledColour() const { return filled_; }
  const cv::Mat1b& holes() const { return holes_; }
  /// The closing kernel size and minimum area used for an image of this size.
  int closingKernelFor(cv::Size size) const;
  double minAreaFor(cv::Size size) const;

 private:
  ContourParams params_;
  cv::Mat3b filled_, sharpened_;
  CannyEdges canny_;
  cv::Mat1b holes_;  // 255: invalid pixels with no valid normal in their 5x5 window
  // The fill of invalid normals (step 1) into filled_ and holes_.
  void fillInvalid(const cv::Mat3b& colour, const cv::Mat1b& normal_valid, WorkerPool* pool);
  static constexpr int kMaxBands = 16;
  struct FillBand {  // one band of rows' running window sums
    std::vector<uint16_t> ring_n, ring_s, win_n, win_s;
    std::vector<uint8_t> pad_m, pad_c, fill3;
    std::vector<float> inv3;
  };
  std::vector<FillBand> fill_band_;
  std::vector<SimplifyStatus> status_;  // per region, this frame
  cv::Mat1b edges_, closed_;
  RectMorphology morphology_;
  ContourTracer tracer_;
  ContourSet contours_;
  SparePool<ImageRegion> spare_;
  size_t longest_contour_ = 0;  // points of the longest region contour met
};

}  // namespace polygmap::perception
