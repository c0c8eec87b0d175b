#pragma once
/// @file 2D polygon operations on the XY projection of world polygons (Clipper 1 underneath):
/// validation, intersection, union, convex hull, IoU. Coordinates are metres in the world XY
/// plane; Clipper works on integers, so points are scaled by `kClipperScale` (10 um resolution).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "polygmap/core/polygon.hpp"

namespace polygmap::mapping {

/// Integer units per metre used with Clipper (1e5: 10 um steps, +-9e13 m range).
constexpr double kClipperScale = 1e5;

/// A simple 2D polygon in the world XY plane, counter-clockwise, no repeated closing vertex.
using Ring2 = std::vector<Eigen::Vector2d>;

/// XY projection of a 3D polygon's vertices.
Ring2 projectXY(const Polygon3& p);

/// Why a polygon cannot enter the map (None = usable): fewer than 3 vertices, a non-finite
/// vertex or plane, zero area (collinear), self-intersecting outline, or a vertical/downward plane
/// (checkPolygon); TooSmall: its XY area is below MapParams::min_area (PolygonMap only).
/// `max_tilt_rad` is the largest accepted angle between the plane normal and +z.
enum class PolygonDefect { None, TooFewVertices, NonFinite, Collinear, SelfIntersecting, TooSteep, TooSmall };
/// The number of PolygonDefect values (None included).
constexpr int kPolygonDefects = 7;
/// The defect's name; the first defect of `p` (None when it is usable).
const char* toString(PolygonDefect d);
PolygonDefect checkPolygon(const Polygon3& p, double max_tilt_rad);

/// True when no two non-adjacent edges of the closed ring intersect (touching counts as crossing).
bool isSimpleRing(const Ring2& ring);

/// Area and centroid of the XY intersection of two rings (area 0 when disjoint).
struct Overlap {
  double area = 0.0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
};
/// The overlap of two CCW rings (world XY): area in m^2, centroid in m.
Overlap intersectXY(const Ring2& a, const Ring2& b);

/// The union of rings as its outer boundary: the largest outer ring of the union (holes dropped,
/// since a map polygon has none). Vertices closer than `clean_distance` (m) to their neighbours
/// or to the line through them are removed afterwards (0 = keep all).
Ring2 unionXY(const std::vector<const Ring2*>& rings, double clean_distance);

/// The ring offset by `delta` m (negative = inward, mitred corners); the largest piece, or empty
/// when an inward offset consumes it.
Ring2 offsetXY(const Ring2& ring, double delta);

/// 2D convex hull (Andrew's monotone chain), counter-clockwise, collinear points dropped.
Ring2 convexHull(std::vector<Eigen::Vector2d> points);

/// Area-weighted centroid of a ring (its vertex mean when the area is ~0).
Eigen::Vector2d ringCentroid(const Ring2& ring);

/// Intersection over union of the XY projections of two rings (0 when both are empty).
double iouXY(const Ring2& a, const Ring2& b);

}  // namespace polygmap::mapping
