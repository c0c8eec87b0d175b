#pragma once
/// @file Edges and closed regions of the normal image (paper, "Polygon Map": Sobel/Canny edges
/// of the normal map, contours, polygons).

#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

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
};

/// The corners of a closed 8-connected chain (findContours with CHAIN_APPROX_NONE): runs of equal
/// steps reduced to their ends. The same polygon — its edges are horizontal, vertical or
/// diagonal, which rasterise exactly — so a polygon fill paints the same pixels, setting up a few
/// dozen edges instead of one per boundary pixel. Chains with fewer than 3 corners are copied.
void chainCorners(PointSpan chain, std::vector<cv::Point>& corners);

/// cv::contourArea (unsigned) of a closed contour given as a span, without copying it.
double chainArea(PointSpan contour);

/// Corner refinement of a Douglas-Peucker polygon against its contour (see ImageRegion::refined).
void refinePolygon(const std::vector<cv::Point>& contour, const std::vector<cv::Point>& polygon, double max_shift,
                   std::vector<cv::Point2f>& refined);

/// A region's polygon from its contour (area `contour_area`): approxPolyDP with epsilon =
/// approx_epsilon x perimeter (the reference's rule), then, while the polygon's area falls short
/// of the contour's by more than approx_area_tolerance, again with epsilon halved (not below 1 px);
/// then the corner refinement when refine_corners is on. Returns false (a degenerate region)
/// when the first simplification has fewer than 3 vertices, as the reference drops those.
bool simplifyContour(const std::vector<cv::Point>& contour, double contour_area, const ContourParams& params,
                     std::vector<cv::Point>& polygon, std::vector<cv::Point2f>& refined);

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
  /// `regions` is cleared and refilled (its capacity reused).
  void extract(const cv::Mat3b& colour, const cv::Mat1b& normal_valid, std::vector<ImageRegion>& regions);

  /// The closed edge image of the last call (255 = edge or border), processing resolution.
  const cv::Mat1b& edges() const { return closed_; }
  /// The closing kernel size and minimum area used for an image of this size.
  int closingKernelFor(cv::Size size) const;
  double minAreaFor(cv::Size size) const;

 private:
  ContourParams params_;
  cv::Mat3b filled_, sharpened_;
  cv::Mat1i valid_integral_;
  CannyEdges canny_;
  std::vector<cv::Point> holes_;  // invalid pixels with no valid normal in their 5x5 window
  cv::Mat1b edges_, closed_;
  RectMorphology morphology_;
  ContourTracer tracer_;
  ContourSet contours_;
  SparePool<ImageRegion> spare_;
  size_t longest_contour_ = 0;  // points of the longest region contour met
};

}  // namespace polygmap::perception
