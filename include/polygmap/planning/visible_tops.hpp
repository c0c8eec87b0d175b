#pragma once
/// @file The map as the world is seen from above, made consistent with the feet (world frame).
///
/// A mapped outline bleeds a few centimetres past its true edge (perception's contour and the
/// union of noisy outlines), so a tread's polygon can reach under the next higher tread's, or
/// over the tread a foot stands on. The true visible tops of a staircase never overlap in XY
/// (what is under a nosing is not a top), and nothing higher can lie inside the footprint of a
/// sole that stands on a surface. visibleTops() restores both:
///  1. a surface higher than a stance sole (by more than `contact_tolerance`) loses the sole's
///     footprint (inflated by `contact_margin`): the sole's contact is measured, the outline
///     is not;
///  2. then, where a surface overlaps a higher one (height difference above `step_tolerance`),
///     the higher one is the top: the lower surface loses the overlap (polygon difference).
/// Results keep each polygon's plane and id; a difference that would leave a hole (a footprint
/// deep inside a higher surface: a gross inconsistency) leaves that polygon unchanged.

#include <vector>

#include "polygmap/core/polygon.hpp"
#include "polygmap/planning/swing.hpp"

namespace polygmap::planning {

/// A stance sole: its footprint and sole height (world).
struct StanceContact {
  RotatingRectangle footprint;
  double z = 0.0;
};

/// Tolerances of visibleTops().
struct VisibleTopsOptions {
  double step_tolerance = 0.02;      ///< overlaps of surfaces closer in height than this are left, m
  /// A surface this much above a sole counts as above it, m. Within it, the surface is the
  /// ground the sole stands on, mapped and estimated a few millimetres apart (not a conflict).
  double contact_tolerance = 0.02;
  double contact_margin = 0.003;     ///< the footprint removed is inflated by this, m
  double min_area = 1e-3;            ///< pieces smaller than this are dropped, m^2
  /// The smallest cell of the spatial index overlapping surfaces are found with (the result
  /// does not depend on it; PlanningParams::index_cell), m.
  double index_cell = 0.5;
};

/// The polygons with overlaps and contact conflicts resolved (see the file comment).
std::vector<Polygon3> visibleTops(const std::vector<Polygon3>& polygons, const std::vector<StanceContact>& stance = {},
                                  const VisibleTopsOptions& options = {});

}  // namespace polygmap::planning
