#pragma once
/// @file Depth pre-processing: the validity mask and Perona-Malik anisotropic diffusion
/// (paper, "Polygon Map": I^{t+1} = I^t + lambda sum_{i in N(x,y)} c_i grad I_i).

#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "polygmap/core/worker_pool.hpp"
#include "polygmap/perception/perception_params.hpp"

namespace polygmap::perception {

/// The validity mask of a depth image (camera optical frame, metres): 255 where the depth is
/// finite and in [min_range, max_range], 0 elsewhere (0, NaN, inf, out of range). Returns the
/// number of valid pixels. `mask` is (re)allocated only when its size changes.
int computeValidityMask(const cv::Mat1f& depth, const ValidityParams& p, cv::Mat1b& mask);

/// Validity and block-mean downsampling by an integer `factor` in one pass (the processing
/// scale). A block is valid when at least half of its pixels are valid under `p`; its depth is
/// the mean of the valid pixels within `max_spread` (m) of the block's nearest valid pixel, so a
/// block straddling a depth jump takes the near surface instead of a mixed ("flying") depth.
/// Output pixel (u', v') is centred on input pixel (factor u' + (factor-1)/2, ...). Invalid
/// output pixels hold 0. Returns the number of valid input pixels (in the blocks covered).
int downsampleValid(const cv::Mat1f& depth, const ValidityParams& p, int factor, float max_spread, cv::Mat1f& out,
                    cv::Mat1b& out_valid);
/// The same in bands of rows on the pool's threads (the same result).
int downsampleValid(const cv::Mat1f& depth, const ValidityParams& p, int factor, float max_spread, cv::Mat1f& out,
                    cv::Mat1b& out_valid, WorkerPool& pool);

/// Fills isolated dropouts: the pixels a dark (absorptive) or glossy surface returns no depth
/// for, scattered at random over it (the L515 and D4xx drop 30-70 % of the returns on black
/// treads). Without it the normal map, which needs three valid pixels, is almost empty there and
/// no tread region closes.
///
/// An invalid pixel is filled when the (2r+1)^2 window around it holds at least `min_neighbours`
/// valid pixels, with valid pixels in each of its four quarter-windows (so the border or corner
/// of a large hole, which has valid pixels on one side only, does not creep inwards), and the
/// least-squares plane through them fits with an RMS residual <= `max_rms` (so a gap between two
/// surfaces at different depths, an edge, is never bridged). The plane is fitted in inverse
/// depth, 1/z = a + b du + c dv, which is exactly affine in the pixel coordinates for a plane in
/// space; the pixel takes z = 1/a. Each pass reads the previous pass's image (the result does not depend on the
/// scan order). The plane fits downstream (RANSAC) use the unfilled full-resolution depth.
class DropoutFiller {
 public:
  /// Throws InputError for a radius < 1, passes < 1 or min_neighbours < 3.
  explicit DropoutFiller(const DropoutFillParams& params);

  /// Fills `depth` (metres) and sets `valid` to 255 at the filled pixels. Sizes must match (else
  /// InputError). Returns the number of pixels filled; does nothing when disabled.
  int apply(cv::Mat1f& depth, cv::Mat1b& valid);

  /// The parameters it was built with.
  const DropoutFillParams& params() const { return params_; }

  /// Above this fraction of candidate pixels (a dark surface) a pass takes every window's sums
  /// at once, separably (float: moments along the rows, then down the columns at the rows with
  /// candidates) instead of summing each candidate's window
  /// (double); both give the same fills. Exposed for the equivalence test (0: always dense,
  /// 1: never).
  void setDenseFraction(double fraction) { dense_fraction_ = fraction; }

  /// Above this fraction of invalid pixels the candidate test runs on every pixel at once
  /// (vectorised, branch-free) instead of pixel by pixel on the invalid ones; both find the same
  /// candidates. Exposed for the equivalence test (0: always every pixel, 1: never).
  void setScanFraction(double fraction) { scan_fraction_ = fraction; }

  /// After the first pass only the invalid pixels near the last pass's fills are tested again
  /// (the others' windows did not change); on, every pixel is, as in the first pass: the same
  /// fills. Exposed for the equivalence test.
  void setRetestAll(bool on) { retest_all_ = on; }

 private:
  // Valid pixels of the pass's input in the window [u0, u1] x [v0, v1], clipped to the image:
  // four reads of the integral image count_.
  int windowCount(int u0, int u1, int v0, int v1) const;
  // The pass's candidates into candidates_[0, n); returns n.
  size_t collectCandidates();
  // After the first pass: the candidates among the invalid pixels within the radius of the last
  // pass's fills (filled_), the only ones whose verdict can change.
  size_t collectNear();
  // Fill candidates_[0, n) from all window sums at once / from each candidate's window; return
  // the number filled. (No std::span here: the ROS adapter includes this header as C++17.)
  int fillDense(size_t n, double max_rss_per_point, cv::Mat1f& depth, cv::Mat1b& valid);
  int fillSparse(size_t n, double max_rss_per_point, cv::Mat1f& depth, cv::Mat1b& valid);

  DropoutFillParams params_;
  double dense_fraction_ = 0.02;
  double scan_fraction_ = 0.05;
  bool retest_all_ = false;
  cv::Mat1f inv_depth_;  // 1/z of the pass's input (0 where invalid)
  cv::Mat1f moments_[6];  // the dense path's moments along the rows: mask (orders 0-2), w (0-1), w^2 (0)
  std::vector<float> row_in_, row_sums_;  // one row's mask and w^2; its ten window sums
  cv::Mat1b valid_in_, ones_;  // the pass's validity as 255 / 1
  cv::Mat1i count_;      // integral image of the validity (counts per window in 4 reads)
  std::vector<cv::Point> candidates_;
  std::vector<cv::Point> filled_;  // the last pass's fills
  cv::Mat1b near_;                 // pixels collectNear has looked at
  std::vector<uint8_t> flags_;  // one row's candidate flags
  std::vector<float> row_depth_;  // one row's plane depths (dense path)
};

/// Perona-Malik anisotropic diffusion of a depth image in metres, in the paper's explicit form
/// over the 4 neighbours: I <- I + lambda (c_N dN + c_S dS + c_E dE + c_W dW), dX = I(X) - I,
/// c = exp(-(d/kappa)^2) or 1/(1+(d/kappa)^2). All four differences are taken from the same
/// iterate (Jacobi update), the image border has zero flux (as the reference implementation).
///
/// Invalid pixels (mask 0) are neither updated nor used: every difference across an edge touching
/// an invalid pixel is dropped, so holes never smear into valid depth. Because c_N of a pixel
/// equals c_S of its upper neighbour (c depends on d^2), the update is computed as one flux per
/// image edge, f = c(d) d, added to one side and subtracted from the other: the same numbers
/// with half the conductance evaluations. Loops are float and branch-free so the compiler
/// vectorises them; on x86-64 (GCC) the kernel is built for the baseline, x86-64-v3
/// (AVX2+FMA) and x86-64-v4 (AVX-512), chosen at run time by the CPU.
class AnisotropicDiffusion {
 public:
  /// Throws InputError when gamma (lambda) is outside (0, 0.25] (> 0.25 is unstable), kappa is
  /// not positive, or the conductance is unknown.
  explicit AnisotropicDiffusion(const DiffusionParams& params);

  /// Runs `num_iter` iterations in place on `depth` (metres). Pixels with `valid` == 0 are set
  /// to 0 and never change. Sizes must match (else InputError).
  void apply(cv::Mat1f& depth, const cv::Mat1b& valid, int num_iter);
  /// The same, in bands of rows on the pool's threads (each band with num_iter rows of its
  /// neighbours, iterated on its own copy): the same result bit for bit. `depth`'s buffer may be
  /// exchanged for another of the same size.
  void apply(cv::Mat1f& depth, const cv::Mat1b& valid, int num_iter, WorkerPool& pool);

  /// The parameters it was built with.
  const DiffusionParams& params() const { return params_; }

 private:
  DiffusionParams params_;
  bool exp_conductance_ = true;
  cv::Mat1f mask_;              // 1 valid, 0 invalid, as float for branch-free masking
  std::vector<float> flux_e_;   // horizontal fluxes of the current row, W + 1
  std::vector<float> flux_s_;   // vertical fluxes below the current row, W
  std::vector<float> flux_n_;   // vertical fluxes above the current row, W
  struct Band {                  // one band's copy and fluxes (the pooled apply)
    std::vector<float> img, mask, fe, fs, fn;
  };
  std::vector<Band> band_;
  cv::Mat1f out_;                // the pooled apply's result, swapped into depth
};

/// exp(-t) for t >= 0 in float, branch-free and vectorisable (range reduction to 2^n 2^f,
/// |f| <= 1/2, degree-6 polynomial): relative error below 1e-6 against std::exp for
/// t < 10 (1e-5 up to 86, the float rounding of t itself); 2^-125 for
/// t > 86.6 (where std::exp gives ~1e-38 or less). Exposed for the equivalence test.
float fastExpNeg(float t);

/// exp(-s) for 0 <= s <= 0.5 by its degree-8 Taylor series (truncation < 1e-8 relative): what
/// the exp conductance uses on a run of edges that all have (grad / kappa)^2 <= 0.5, the inside of
/// a surface; fastExpNeg elsewhere. Exposed for the equivalence test.
float seriesExpNeg(float s);

}  // namespace polygmap::perception
