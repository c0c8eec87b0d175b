#pragma once
/// @file Parameters of foothold generation (config section "foothold"), header-only so the
/// config loader can register them without linking the foothold library.

#include <string>

#include "polygmap/core/param_registry.hpp"

namespace polygmap::foothold {

/// Parameters of foothold generation (config section "foothold").
///
/// Foot-sized erosion (the default): a foot oriented along the robot heading, centred on any
/// cell of an eroded layer, lies on cells of that layer with at least `margin_along` ahead and
/// behind and `margin_across` on each side. The kernel holds every cell whose centre lies within
/// the rectangle (L/2 + margin_along) x (W/2 + margin_across) (swept over +-yaw_tolerance);
/// half-sizes ceil(a / g_res) cells. For the KUAVO foot (0.26 x 0.096 m) at 1 cm: 13 cells along
/// — exactly the reference's 13 erosions — and 8 across (4.8 cm + 3 cm). The along margin is 0
/// because the paper's 0.28 m tread leaves only 2 cm of play for a 0.26 m sole; the candidate
/// is instead centred along the heading in its eroded region, which splits that play equally
/// between toe and heel (1 cm each on a 0.28 m tread). Where a layer has room for it, the
/// erosion keeps `margin_along_preferred` (1 cm) ahead and behind instead, so that the centring
/// does not depend on the row alone (see FootholdGenerator). The across margin absorbs lateral
/// footstep error (treads are wide).
struct FootholdParams {
  double g_res = 0.01;        ///< grid resolution g_res, m (paper: 0.01)
  double g_range = 0.8;       ///< range filter |x|, |y| <= g_range in the base frame, m (paper: 0.8)
  double g_z = 0.2;           ///< cells above z_foot + g_z are removed, m (paper: 0.2)
  double delta_foot = 0.04;   ///< Delta_foot: p* must be higher than z_foot + Delta_foot, m (paper: 0.04)
  /// h_layer: the thickest height layer, m. 0.05 m: a tread (planar, <= 3 deg error over 0.3 m:
  /// <= 1.6 cm of height spread) always fits in one layer, and it is half the lowest riser
  /// (0.10 m), so in the paper's floor(z / h_layer) binning two treads never share a layer.
  double h_layer = 0.05;
  /// layer_gap: in "gap" layering, a height gap larger than this starts a new layer, m. Any
  /// riser (>= 0.10 m) separates; duplicate polygons of one tread (< 1 cm apart) do not.
  double layer_gap = 0.01;
  /// "gap": layers are height runs cut at gaps > layer_gap (and at h_layer thickness), so one
  /// tread is one layer whatever its height; "floor": the paper's k = floor(z_base / h_layer).
  std::string layering = "gap";
  /// "foot": one erosion by the foot-sized kernel (see above); "square": the reference's
  /// n_erosion 3x3 erosions (a (2 n + 1)^2 square).
  std::string erosion = "foot";
  int n_erosion = 13;              ///< N_erosion for "square" erosion (paper: 13)
  double margin_along = 0.0;       ///< footstep-error margin ahead of the toe and behind the heel, m
  /// The along margin a layer is eroded with when a foot with it fits somewhere on the layer
  /// (else margin_along), m: 1 cm on every tread deeper than the sole + 2 cm, centring alone on
  /// the paper's 0.28 m tread.
  double margin_along_preferred = 0.01;
  double margin_across = 0.03;     ///< footstep-error margin beside the sole, m
  double yaw_tolerance_deg = 0.0;  ///< foot yaw error about the heading the kernel covers, deg
  bool centre_along_heading = true;  ///< move p* / p** to the middle of their eroded run along x (runs the window cuts: no candidate)
};


/// Binds the "foothold" section's keys (ranges and docs as in config/default.yaml) to `p`.
inline void registerParams(const ParamRegistry::Scope& s, FootholdParams& p) {
  s.add("g_res", &p.g_res, 0.002, 0.1, "grid resolution g_res, m (paper: 0.01)");
  s.add("g_range", &p.g_range, 0.1, 5.0, "range filter |x|, |y| <= g_range in the base frame, m (paper: 0.8)");
  s.add("g_z", &p.g_z, 0.01, 2.0, "cells higher than z_foot + g_z are removed, m (paper: 0.2)");
  s.add("delta_foot", &p.delta_foot, 0.0, 0.5, "Delta_foot: p* must be higher than z_foot + Delta_foot, m (paper: 0.04)");
  s.add("h_layer", &p.h_layer, 0.005, 1.0,
        "h_layer: thickest height layer, m (one tread fits one layer; half the lowest 0.10 m riser)");
  s.add("layer_gap", &p.layer_gap, 0.001, 0.5, "gap layering: a height gap above this starts a new layer, m");
  s.add("layering", &p.layering, {"gap", "floor"},
        "gap: layers cut at height gaps (one tread = one layer); floor: the paper's floor(z_base / h_layer)");
  s.add("erosion", &p.erosion, {"foot", "square"},
        "foot: one erosion by the foot rectangle + margins; square: the paper's n_erosion 3x3 erosions");
  s.add("n_erosion", &p.n_erosion, 0, 200, "N_erosion: 3x3 erosions per layer for square erosion (paper: 13)");
  s.add("margin_along", &p.margin_along, 0.0, 0.2, "footstep-error margin ahead of the toe and behind the heel, m");
  s.add("margin_along_preferred", &p.margin_along_preferred, 0.0, 0.2,
        "a layer where the foot fits somewhere with this margin ahead and behind is eroded with it (else margin_along), m");
  s.add("margin_across", &p.margin_across, 0.0, 0.2, "footstep-error margin beside the sole, m");
  s.add("yaw_tolerance_deg", &p.yaw_tolerance_deg, 0.0, 90.0, "foot yaw error about the robot heading covered by the kernel, deg");
  s.add("centre_along_heading", &p.centre_along_heading, "move p* / p** to the middle of their eroded run along the heading (a run the g_range window cuts is then no candidate)");
  s.check([&p] {
    return p.g_range / p.g_res <= 2000.0 ? std::string() : std::string("foothold.g_range / foothold.g_res must be <= 2000");
  });
}

}  // namespace polygmap::foothold
