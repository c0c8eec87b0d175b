#pragma once
// The voted outline's edges placed between cell centres (merge_shape "vote"). The consensus is a
// set of whole vote cells, so a traced outline lies on cell edges, up to half a cell from where
// the frames put the surface's edge: on a 0.28 m tread whose nosing falls mid-cell, 5 mm of the
// 1 cm a centred 0.26 m sole has to spare. But each cell's votes are a fraction, not a bit: a
// cell centre the frames' edges (jittering by their noise) pass on either side is inside in the
// fraction of frames whose edge lay beyond it. Where that fraction crosses the vote threshold
// between the last cell in and the first out is where the median frame put the edge.
#include "polygmap/mapping/polygon_map.hpp"
#include "polygmap/mapping/polygon_ops.hpp"

namespace polygmap::mapping {

/// `ring` (world XY, m, counter-clockwise: the consensus region of raster `votes` at cell size
/// `res` traced along its cells' outer edges) with every edge at least two cells long moved along
/// its normal to where the cells' fraction inside / seen, bilinear between cell centres (0 where
/// no vote), crosses `threshold`: per edge the median crossing of up to `max_samples` points
/// spread along it, one per 5 cells (each searched within one cell inward and outward; a point
/// whose profile does not cross there is not counted), at most 3/4 of a cell. Vertices move to
/// where their edges' moved lines meet (at most two cells; the mean of the two shifts where the
/// edges are within 30 deg of parallel or of folding back). Returns the ring unchanged when the
/// moved one is not simple, and for rings of more than kSubCellMaxVertices (a far floor's
/// outline, hundreds of vertices: the simplicity check is quadratic; treads have up to ~40).
constexpr size_t kSubCellMaxVertices = 64;
Ring2 subCellOutline(const Ring2& ring, const VoteRaster& votes, double res, double threshold, int max_samples);

}  // namespace polygmap::mapping
