#pragma once
/// @file The depth sensor model: what turns the renderer's exact depth into an L515-like frame.

#include <cstdint>
#include <limits>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "polygmap/core/depth_image.hpp"
#include "polygmap/core/pose.hpp"
#include "polygmap/core/surface.hpp"
#include "sim/sim_params.hpp"

namespace polygmap::sim {

/// Sensor model applied on top of a rendered (exact) depth image, in this order, each term off
/// when its parameter is 0 (and all off when `enabled` is false):
///  1. flying pixels: a valid pixel whose largest depth jump to a valid 4-neighbour exceeds
///     `discontinuity` takes, with probability `flying_pixel_prob`, a mixed depth
///     z + alpha (z_n - z), alpha ~ U(0, 1), between its own side (z) and the other side (z_n),
///     as a time-of-flight pixel straddling an edge does;
///  2. dropouts: a pixel seeing a Dark (absorptive) or Glossy (specular) walkable surface (from
///     the label image and the surfaces' materials) returns 0 with probability
///     `dark_dropout_prob` / `glossy_dropout_prob`;
///  3. Gaussian noise along the optical axis, sigma(z) = sigma_a + sigma_b z^2 (z in m);
///  4. quantisation to multiples of `quantization` (round to nearest);
///  5. range: a result outside [min_range, max_range] (or not positive) becomes 0 (invalid).
/// Invalid input pixels (0, NaN) stay 0.
///
/// jitter() draws the body-vibration perturbation of the camera pose, white per frame:
/// rotation vector and translation with independent zero-mean Gaussian components of sigma
/// `jitter_rot_deg` (deg) and `jitter_trans` (m) per axis, expressed in the camera optical frame,
/// so the pose the frame was really taken from is T_world_cam * jitter().
///
/// Deterministic: the same seed and the same sequence of calls give bit-identical results
/// (no standard-library distributions are used, so on any platform). Image terms and jitter draw from separate streams, so enabling one
/// does not change the other's samples.
class DepthNoiseModel {
 public:
  /// The random bit generator: SplitMix64 (Steele, Lea, Flood 2014), a 64-bit counter through a
  /// bijective mixer. Statistically strong for simulation, and ~1 ns per draw, which matters at
  /// 300k draws per frame.
  struct Rng {
    std::uint64_t state;
    std::uint64_t operator()() {
      std::uint64_t x = (state += 0x9E3779B97F4A7C15ull);
      x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
      x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
      return x ^ (x >> 31);
    }
  };

  /// @throws InputError for negative sigmas/steps, probabilities outside [0, 1], a
  /// non-positive discontinuity threshold or non-finite values.
  DepthNoiseModel(const DepthNoiseParams& params, std::uint64_t seed);

  /// Applies the image terms in place. `labels` holds the surface id per pixel (0 = none) as
  /// DepthRenderer produces it; it may be empty (no dropouts then), else it must have the
  /// depth's size. `surfaces` gives each id's material (ids not listed count as Matte).
  /// @throws InputError when `labels` is non-empty and its size differs from the depth's.
  void apply(DepthImage& depth, const cv::Mat1i& labels, const std::vector<Surface>& surfaces,
             float min_range = 0.0f, float max_range = std::numeric_limits<float>::infinity());

  /// A camera-pose perturbation T_cam_cam' (identity when disabled).
  Pose jitter();

  /// sigma(z) = sigma_a + sigma_b z^2 of term 3 (0 when disabled).
  double sigmaAt(double z) const;

  const DepthNoiseParams& params() const { return params_; }

 private:
  DepthNoiseParams params_;
  Rng image_rng_;
  Rng jitter_rng_;
  cv::Mat1f scratch_;  // copy of the exact depth for the flying-pixel neighbourhood test
};

}  // namespace polygmap::sim
