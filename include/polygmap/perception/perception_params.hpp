#pragma once
/// @file Parameters of the perception stage (config section "perception"): depth frame ->
/// world-frame stair polygons, the paper's section "Polygon Map". Header-only plain structs so the
/// config loader can include them without linking the stage.
///
/// Units. The reference implementation runs its anisotropic diffusion on the RealSense L515's raw
/// uint16 depth, whose unit is 0.25 mm (it converts with z = 0.00025 * raw). Its conduction
/// coefficient kappa = 134 is therefore 134 * 0.25 mm = 33.5 mm of depth difference between
/// neighbouring pixels. Perona-Malik depends on the gradient only through grad / kappa, so
/// diffusing depth in metres with kappa * kappa_unit (m) computes exactly the same filter; we keep
/// the reference number (134) and its unit (`kappa_unit` = 0.00025 m) explicit in the config.

#include <cmath>
#include <string>

#include "polygmap/core/param_registry.hpp"

namespace polygmap::perception {

/// Which depth values count as measurements (the validity mask).
struct ValidityParams {
  double min_range = 0.25;  ///< nearest valid depth, m (L515: 0.25)
  double max_range = 4.0;   ///< farthest valid depth, m
};

/// Filling of isolated dropouts (absorptive or specular surfaces return no depth on a random
/// fraction of their pixels) before the diffusion: an invalid pixel surrounded by valid ones on
/// one plane takes that plane's depth. Holes larger than the window, and gaps across a depth
/// discontinuity, stay invalid (see DropoutFiller).
struct DropoutFillParams {
  bool enabled = true;       ///< run the fill
  int radius = 2;            ///< window half-size, px at the processing resolution (5x5 at 2)
  int passes = 2;            ///< fill passes; a pass may use pixels the previous one filled
  int min_neighbours = 6;    ///< fewest valid pixels in the window (besides the centre)
  double max_rms = 0.01;     ///< largest RMS residual of the window's plane fit, m
};

/// Perona-Malik anisotropic diffusion, I <- I + lambda sum_i c_i grad I_i over the 4 neighbours.
struct DiffusionParams {
  int num_iter = 60;                ///< iterations t (reference: 60), counted at full resolution
  double kappa = 134.0;             ///< conduction coefficient kappa, in units of `kappa_unit`
  double kappa_unit = 0.00025;      ///< metres per kappa unit (L515 raw depth unit, 0.25 mm)
  double gamma = 0.2;               ///< integration step lambda (stable for <= 0.25)
  std::string conductance = "exp";  ///< exp: c = exp(-(g/kappa)^2); rational: c = 1/(1+(g/kappa)^2)

  /// kappa in metres of depth difference.
  double kappaMetres() const { return kappa * kappa_unit; }
};

/// Normal image -> edges -> closed regions -> polygons.
struct ContourParams {
  bool sharpen = false;            ///< sharpen the normal image (3x3 Laplacian kernel) before Canny
  int thresh1 = 50;                ///< Canny hysteresis low threshold (thresh1)
  int thresh2 = 100;               ///< Canny hysteresis high threshold (thresh2)
  int closing_kernel = 13;         ///< morphological closing kernel size, px at 640x480
  /// Smallest region considered, px at 640x480 (scaled with resolution): only against noise;
  /// what is walkable is decided in metres, by min_area_m2.
  double min_area = 1000.0;
  /// Smallest kept polygon, m^2 on its plane (its outline's vertices by ray-plane intersection,
  /// i.e. from the region's depth and the intrinsics): the same surface counts at any distance.
  /// 0: off (only the pixel floor).
  double min_area_m2 = 0.04;
  double approx_epsilon = 0.02;    ///< approxPolyDP epsilon as a fraction of the contour perimeter
  /// A polygon whose area falls short of its contour's by more than this fraction is simplified
  /// again with epsilon halved (down to 1 px) until it does not: 2 % of the perimeter is about the
  /// height of a thin strip (a tread cut by the image border), which it turns into a triangle.
  double approx_area_tolerance = 0.25;
  bool refine_corners = true;      ///< move each polygon vertex to the intersection of its edges' fitted lines
  int border = 1;                  ///< width of the frame drawn on the edge image so border regions close, px
  /// A region whose own pixels (edges and enclosed regions removed) cover less than this
  /// fraction of its contour's area encloses other surfaces and is not output.
  double min_region_fill = 0.8;
  /// A region that encloses others or whose edges did not close around one plane (RANSAC
  /// outliers above the limit) is split: up to this many of its largest connected parts lying
  /// on its dominant planes are output instead (0: drop such regions).
  int max_planes_per_region = 8;
};

/// RANSAC plane fit per polygon, then least-squares refit on the inliers.
struct RansacParams {
  int max_trials = 20;              ///< RANSAC hypotheses (max_trials)
  double residual_threshold = 0.01; ///< inlier distance to the plane, m (residual_threshold)
  double max_outlier_ratio = 0.05;  ///< reject the polygon when more of its pixels are outliers
  /// The depth sensor's axial noise, sigma(z) = noise_sigma_a + noise_sigma_b z^2 (m, z in m; the
  /// camera's datasheet). The inliers (fit, refit, inlier ratio, RMS) stay within
  /// residual_threshold; for max_outlier_ratio a point is an outlier only beyond
  /// max(residual_threshold, outlier_sigmas sigma(z) |n . ray|) of the plane, so that a far floor
  /// whose noise alone spills out of the 1 cm band is not refused, while another surface a rise
  /// away still is. outlier_sigmas 0: the band alone (the reference's test).
  double noise_sigma_a = 0.001;
  double noise_sigma_b = 0.0012;
  double outlier_sigmas = 4.0;
  int point_stride = 2;             ///< use every k-th pixel in u and v inside the polygon
  int max_hypothesis_points = 1024; ///< hypotheses are scored on at most this many of the points
  /// At most about this many points per polygon: the stride in u and v grows (an even,
  /// deterministic grid over the polygon) until the sample fits. Bounds the plane stage's cost
  /// per polygon; the fitted height and normal barely move (see docs/perception.md).
  int max_points = 3000;
  int min_points = 50;              ///< fewer valid pixels inside the polygon: no fit
  /// An accepted plane whose region's smoothed (diffused, processing-scale) depth lies farther
  /// than residual_threshold from it on more than this fraction of the region's samples is not
  /// one plane (a sagging landing, a warped plate: far away the raw noise's band hides the sag)
  /// and the region is split into planar parts. 1: off.
  double max_smoothed_outlier_ratio = 0.05;
  int seed = 7;                     ///< random seed (the fit is deterministic per frame)
};

/// The self-filter (SelfFilter): the robot's legs and feet, posed from the joint encoders, are
/// cut out of each frame before perception (the pipeline applies it; PlaneExtractor does not).
struct SelfFilterParams {
  bool enabled = true;
  /// The body envelope (robot.body) grows by this, m: the joint sample interpolated at the
  /// frame's stamp, encoder and link-shape error, and the silhouette's mixed pixels.
  double margin = 0.03;
};

/// The whole perception stage.
struct PerceptionParams {
  SelfFilterParams self_filter;
  ValidityParams validity;
  DropoutFillParams fill;
  DiffusionParams diffusion;
  ContourParams contours;
  RansacParams ransac;
  double max_tilt_deg = 25.0;  ///< keep polygons whose normal is within this angle of world up, deg
  /// A polygon vertex whose measured depth (median of the 3x3 full-resolution pixels around it)
  /// lies in front of the fitted plane by at most this
  /// (the riser rising from a tread's back edge) is its measured point projected onto the plane,
  /// not the ray-plane intersection (which lands beyond the edge); 0: always the ray, m.
  double vertex_snap = 0.05;
  /// A region's contour runs 2-3 processing pixels inside its surface's edge (the normals next
  /// to an edge are blurred across it, and the edge pixels themselves are no region's): each
  /// polygon edge is moved outward by a robust straight-line fit (Theil-Sen), over samples along
  /// it, of the run of full-resolution pixels beyond it whose measured depth still lies on the
  /// fitted plane (within edge_growth_tolerance), each end at most this many pixels; 0: off.
  int edge_growth_px = 8;
  double edge_growth_tolerance = 0.005;  ///< plane distance of a pixel that continues the surface, m
  /// The run steps over pixels without depth (dropouts: a dark tread returns ~40% of its pixels),
  /// at most this many in a row; it ends at the last on-plane pixel before a longer gap or an
  /// off-plane one. 0: it ends at the first pixel without depth. At 60% dropouts 4 in a row
  /// start at 8% of the pixels, so a gap of 3 ended most runs within the first few pixels.
  int edge_growth_max_gap = 8;
  /// Filter, normals and contours run at this fraction of the input resolution (1 = full). The
  /// diffusion's iterations are scaled by scale^2 (same diffusion time in input pixels), kernel
  /// sizes and areas by scale and scale^2; RANSAC always uses the full-resolution depth.
  double processing_scale = 0.5;
  /// Threads that run a frame: the image stages in bands of rows, the plane stage by region
  /// (the same output as one thread, bit for bit). 1: the calling thread alone; 0: chosen by the
  /// program (the ROS node: 1; the offline commands: every core).
  int threads = 0;
};

/// Binds the perception parameters to keys under `s` ("perception").
inline void registerParams(const ParamRegistry::Scope& s, PerceptionParams& p) {
  {
    const auto v = s.scope("validity");
    v.add("min_range", &p.validity.min_range, 0.0, 20.0, "nearest valid depth, m (L515: 0.25)");
    v.add("max_range", &p.validity.max_range, 0.01, 100.0, "farthest valid depth, m");
    v.check([&p] {
      return p.validity.min_range < p.validity.max_range ? std::string()
                                                         : std::string("perception.validity.min_range must be < max_range");
    });
  }
  {
    const auto f = s.scope("self_filter");
    f.add("enabled", &p.self_filter.enabled, "cut the robot's legs and feet (joint encoders + robot.body) out of each frame");
    f.add("margin", &p.self_filter.margin, 0.0, 0.3, "the body envelope grows by this before the cut, m");
  }
  {
    const auto f = s.scope("fill");
    f.add("enabled", &p.fill.enabled, "fill isolated depth dropouts (dark/glossy surfaces) before the diffusion");
    f.add("radius", &p.fill.radius, 1, 8, "dropout-fill window half-size, px at the processing resolution");
    f.add("passes", &p.fill.passes, 1, 8, "dropout-fill passes");
    f.add("min_neighbours", &p.fill.min_neighbours, 3, 288, "fewest valid pixels in the window to fill its centre");
    f.add("max_rms", &p.fill.max_rms, 0.0, 1.0, "largest RMS residual of the window's local plane, m (else: an edge, left unfilled)");
  }
  {
    const auto d = s.scope("diffusion");
    d.add("num_iter", &p.diffusion.num_iter, 0, 1000, "anisotropic diffusion iterations at full resolution (reference: 60)");
    d.add("kappa", &p.diffusion.kappa, 1e-6, 1e9, "conduction coefficient kappa, in kappa_unit (reference: 134)");
    d.add("kappa_unit", &p.diffusion.kappa_unit, 1e-9, 1.0,
          "metres per kappa unit (0.00025: the L515 raw depth unit the reference's kappa is in)");
    // The registry accepts up to 1 so that the stability rule below gives the explanation.
    d.add("gamma", &p.diffusion.gamma, 0.0, 1.0, "integration step lambda; > 0.25 is unstable and refused");
    d.add("conductance", &p.diffusion.conductance, {"exp", "rational"},
          "conductance c(g): exp = exp(-(g/kappa)^2), rational = 1/(1+(g/kappa)^2)");
    d.check([&p] {
      return p.diffusion.gamma <= 0.25
                 ? std::string()
                 : "perception.diffusion.gamma: " + std::to_string(p.diffusion.gamma) +
                       " > 0.25 makes the 4-neighbour explicit scheme unstable (allowed (0, 0.25])";
    });
  }
  {
    const auto c = s.scope("contours");
    c.add("sharpen", &p.contours.sharpen, "sharpen the normal image before Canny");
    c.add("thresh1", &p.contours.thresh1, 0, 2000, "Canny low threshold thresh1");
    c.add("thresh2", &p.contours.thresh2, 0, 2000, "Canny high threshold thresh2");
    c.add("closing_kernel", &p.contours.closing_kernel, 1, 101, "morphological closing kernel size, px at 640x480");
    c.add("min_area", &p.contours.min_area, 0.0, 1e7,
          "smallest region considered, px at 640x480 (scaled with resolution): a floor against noise (see min_area_m2)");
    c.add("min_area_m2", &p.contours.min_area_m2, 0.0, 100.0,
          "smallest kept polygon, m^2 on its plane (the same at any distance); 0: off");
    c.add("approx_epsilon", &p.contours.approx_epsilon, 0.0, 0.5, "approxPolyDP epsilon / contour perimeter");
    c.add("approx_area_tolerance", &p.contours.approx_area_tolerance, 0.0, 1.0,
          "re-simplify with half the epsilon while the polygon's area falls short of the contour's by more than this fraction");
    c.add("refine_corners", &p.contours.refine_corners,
          "move each approxPolyDP vertex to the intersection of lines fitted to its two contour runs");
    c.add("min_region_fill", &p.contours.min_region_fill, 0.0, 1.0,
          "drop a region whose own pixels cover less than this fraction of its contour area (it encloses others)");
    c.add("max_planes_per_region", &p.contours.max_planes_per_region, 0, 16,
          "a region enclosing others or not on one plane yields up to this many connected single-plane parts");
    c.add("border", &p.contours.border, 0, 16, "frame drawn on the edge image so regions at the image border close, px");
    c.check([&p] {
      return p.contours.thresh1 <= p.contours.thresh2 ? std::string()
                                                      : std::string("perception.contours.thresh1 must be <= thresh2");
    });
  }
  {
    const auto r = s.scope("ransac");
    r.add("max_trials", &p.ransac.max_trials, 1, 100000, "RANSAC hypotheses per polygon");
    r.add("residual_threshold", &p.ransac.residual_threshold, 1e-6, 1.0, "inlier distance to the plane, m");
    r.add("max_outlier_ratio", &p.ransac.max_outlier_ratio, 0.0, 1.0, "polygons with a larger outlier fraction are dropped");
    r.add("noise_sigma_a", &p.ransac.noise_sigma_a, 0.0, 0.1, "the depth sensor's axial noise sigma = a + b z^2: a, m");
    r.add("noise_sigma_b", &p.ransac.noise_sigma_b, 0.0, 0.1, "the depth sensor's axial noise sigma = a + b z^2: b, 1/m");
    r.add("outlier_sigmas", &p.ransac.outlier_sigmas, 0.0, 100.0,
          "an outlier (max_outlier_ratio) is beyond max(residual_threshold, this many sigma(z)) of the plane; 0: the band only");
    r.add("point_stride", &p.ransac.point_stride, 1, 16, "use every k-th pixel (u and v) inside the polygon");
    r.add("max_hypothesis_points", &p.ransac.max_hypothesis_points, 16, 10000000, "points used to score each hypothesis");
    r.add("max_points", &p.ransac.max_points, 16, 100000000,
          "at most about this many points per polygon (the stride grows: an even grid subsample)");
    r.add("min_points", &p.ransac.min_points, 3, 10000000, "fewest valid pixels for a fit");
    r.add("max_smoothed_outlier_ratio", &p.ransac.max_smoothed_outlier_ratio, 0.0, 1.0,
          "a plane whose region's smoothed depth is beyond residual_threshold on more than this fraction is split; 1: off");
    r.add("seed", &p.ransac.seed, 0, 2147483647, "random seed of the hypotheses");
  }
  s.add("max_tilt_deg", &p.max_tilt_deg, 0.0, 90.0, "largest angle between a kept polygon's normal and world up, deg");
  s.add("vertex_snap", &p.vertex_snap, 0.0, 0.5,
        "a vertex whose depth is in front of its plane by at most this is snapped orthogonally onto it (riser at a back edge), m");
  s.add("edge_growth_px", &p.edge_growth_px, 0, 64,
        "polygon edges move outward over the full-resolution pixels beyond them that lie on the plane, at most this many; 0: off");
  s.add("edge_growth_tolerance", &p.edge_growth_tolerance, 0.0005, 0.1,
        "largest plane distance of a pixel beyond a polygon edge that continues the surface, m");
  s.add("edge_growth_max_gap", &p.edge_growth_max_gap, 0, 64,
        "the edge growth steps over at most this many pixels without depth in a row (dropouts), px");
  s.add("threads", &p.threads, 0, 64,
        "threads per frame (image bands, regions; same output as 1); 0: the program's choice (ROS node 1, offline commands all cores)");
  s.add("processing_scale", &p.processing_scale, 0.1, 1.0,
        "filter/normals/contours at this fraction of the input resolution (1 = full; RANSAC uses full-res depth)");
}

}  // namespace polygmap::perception
