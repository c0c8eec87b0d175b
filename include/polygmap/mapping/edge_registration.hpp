#pragma once
/// @file XY offset of a frame's polygons against the map, from the edges where a surface really
/// ends. The map follows the odometry's XY drift only through its vote memory, so the outline it
/// holds lies where the last ~1-2 s of frames saw a tread; a foot is placed with the current pose.
/// This estimates t = (where the current frame sees the map's edges) - (where the map has them),
/// in the world XY plane, m, so that a consumer working with the current odometry can add it.
///
/// Only drop-off edges are used: the frame polygon's plane, continued a few cm past the edge,
/// is seen *through* (the ray reaches a lower surface: a tread's nosing, an open side). Such an
/// edge lies where the surface ends from any viewpoint. An occlusion edge (the back of a lower
/// tread hidden by the nosing above it), the foot of a riser and the image border move with
/// the camera and would bias the estimate; they are not used.

#include <vector>

#include <Eigen/Core>

#include "polygmap/mapping/depth_view.hpp"
#include "polygmap/mapping/map_params.hpp"
#include "polygmap/mapping/polygon_ops.hpp"

namespace polygmap::mapping {

/// A point on a frame polygon's drop-off edge (world XY, m) and the edge's outward unit normal.
struct EdgeSample {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  Eigen::Vector2d n = Eigen::Vector2d::UnitX();
  int edge = 0;  ///< index of the ring edge it lies on (the edge ending at ring[edge])
};

/// Appends the drop-off samples of the frame polygon `ring` (CCW, world XY) on the plane
/// n . x = d (unit n, n_z > 0): every xy_spacing along each edge of at least xy_min_edge, at
/// least xy_spacing from its ends (at most xy_edge_samples per edge, spread evenly), where the edge point and its probe (xy_probe outward, on the
/// plane) project inside the image clear of vote_border_px, and the probe's measured depth is
/// farther than the plane there by max(xy_drop_margin, vote_noise_sigmas sigma(z)). Returns the
/// number appended.
int dropEdgeSamples(const Ring2& ring, const Eigen::Vector3d& n, double d, const DepthView& view, const MapParams& p,
                    std::vector<EdgeSample>& out);

/// A map outline edge a -> b (world XY, m).
struct OutlineEdge {
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
};

/// Appends the edges of `outline` (CCW) that face the same way as the unit normal n (their
/// outward normal within acos(min_cos) of it) and whose box meets [lo, hi]: the candidates for
/// the samples of one frame edge with normal n, [lo, hi] the box of those samples grown by the
/// largest offset sought.
void facingEdges(const Ring2& outline, const Eigen::Vector2d& n, double min_cos, const Eigen::Vector2d& lo,
                 const Eigen::Vector2d& hi, std::vector<OutlineEdge>& out);

/// Signed distance s along the sample's normal from its point to the nearest crossing of the
/// line p + s n with one of `edges`, |s| <= max_dist; false when there is none. The frame's edge
/// lies -s n from the map's: the sample's constraint is n . t = -s.
bool offsetAlongNormal(const EdgeSample& e, const std::vector<OutlineEdge>& edges, double max_dist, double& s);

/// One constraint n . t = c on the XY offset t.
struct EdgeConstraint {
  Eigen::Vector2d n = Eigen::Vector2d::UnitX();
  double c = 0.0;
};

/// The least-squares XY offset: minimises sum_k (n_k . t - c_k)^2, closed form
/// t = A^+ b with A = sum n_k n_k^T, b = sum c_k n_k, restricted to the directions the edges
/// observe: an eigen-direction of A with eigenvalue < min_information (in samples: parallel
/// edges tell nothing along themselves) gets 0 and is reported unobserved. One re-estimate
/// without constraints whose residual exceeds `gate` (m; <= 0: none).
struct XYOffsetEstimate {
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
  /// Orthonormal basis of the observed directions: the first `rank` columns (0, 1 or 2).
  Eigen::Matrix2d observed = Eigen::Matrix2d::Identity();
  int rank = 0;
  int used = 0;  ///< constraints in the final solve
};
/// The solve above: constraints (c in m), min_information (in samples' worth), gate (m).
XYOffsetEstimate solveXYOffset(const std::vector<EdgeConstraint>& constraints, double min_information, double gate);

}  // namespace polygmap::mapping
