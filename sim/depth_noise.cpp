#include "sim/depth_noise.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "polygmap/core/error.hpp"

namespace polygmap::sim {
namespace {

/// Turns one user seed into well-separated starting states for the independent streams.
std::uint64_t splitmix64(std::uint64_t x) { return DepthNoiseModel::Rng{x}(); }

void requireRange(double v, double lo, double hi, const char* name) {
  if (!(std::isfinite(v) && v >= lo && v <= hi))
    throw InputError(std::string("DepthNoiseModel: ") + name + " = " + std::to_string(v) + " must be in [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

/// Uniform double in [0, 1) from 53 random bits.
inline double uniform01(DepthNoiseModel::Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// Standard normal samples by Marsaglia's polar method (two per accepted pair), written out so the
/// sequence is the same with any standard library.
class Gaussian {
 public:
  double operator()(DepthNoiseModel::Rng& rng) {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double x, y, r2;
    do {
      x = 2.0 * uniform01(rng) - 1.0;
      y = 2.0 * uniform01(rng) - 1.0;
      r2 = x * x + y * y;
    } while (r2 >= 1.0 || r2 == 0.0);
    const double f = std::sqrt(-2.0 * std::log(r2) / r2);
    spare_ = y * f;
    has_spare_ = true;
    return x * f;
  }

 private:
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace

DepthNoiseModel::DepthNoiseModel(const DepthNoiseParams& p, std::uint64_t seed)
    : params_(p),
      image_rng_{splitmix64(seed ^ 0x1111111111111111ull)},
      jitter_rng_{splitmix64(seed ^ 0x2222222222222222ull)} {
  constexpr double kBig = 1e6;
  requireRange(p.sigma_a, 0.0, kBig, "sigma_a");
  requireRange(p.sigma_b, 0.0, kBig, "sigma_b");
  requireRange(p.quantization, 0.0, kBig, "quantization");
  requireRange(p.flying_pixel_prob, 0.0, 1.0, "flying_pixel_prob");
  requireRange(p.dark_dropout_prob, 0.0, 1.0, "dark_dropout_prob");
  requireRange(p.glossy_dropout_prob, 0.0, 1.0, "glossy_dropout_prob");
  requireRange(p.jitter_rot_deg, 0.0, 180.0, "jitter_rot_deg");
  requireRange(p.jitter_trans, 0.0, kBig, "jitter_trans");
  if (!(std::isfinite(p.discontinuity) && p.discontinuity > 0.0))
    throw InputError("DepthNoiseModel: discontinuity = " + std::to_string(p.discontinuity) + " must be > 0");
}

double DepthNoiseModel::sigmaAt(double z) const {
  return params_.enabled ? params_.sigma_a + params_.sigma_b * z * z : 0.0;
}

void DepthNoiseModel::apply(DepthImage& image, const cv::Mat1i& labels, const std::vector<Surface>& surfaces,
                            float min_range, float max_range) {
  if (!labels.empty() && (labels.rows != image.depth.rows || labels.cols != image.depth.cols))
    throw InputError("DepthNoiseModel: label image " + std::to_string(labels.cols) + "x" + std::to_string(labels.rows) +
                     " does not match the depth image " + std::to_string(image.depth.cols) + "x" +
                     std::to_string(image.depth.rows));
  if (!params_.enabled || image.empty()) return;
  const DepthNoiseParams& p = params_;
  cv::Mat1f& z = image.depth;
  const int H = z.rows, W = z.cols;
  auto valid = [](float v) { return v > 0.0f && std::isfinite(v); };

  // 1. Flying pixels, decided on the exact depth (a copy, so mixed pixels do not propagate).
  if (p.flying_pixel_prob > 0.0) {
    z.copyTo(scratch_);
    const float jump = static_cast<float>(p.discontinuity);
    for (int v = 0; v < H; ++v) {
      const float* c = scratch_.ptr<float>(v);
      const float* up = v > 0 ? scratch_.ptr<float>(v - 1) : nullptr;
      const float* dn = v + 1 < H ? scratch_.ptr<float>(v + 1) : nullptr;
      float* out = z.ptr<float>(v);
      for (int u = 0; u < W; ++u) {
        const float zc = c[u];
        if (!valid(zc)) continue;
        float other = zc, best = 0.0f;
        auto consider = [&](float zn) {
          if (valid(zn) && std::abs(zn - zc) > best) best = std::abs(zn - zc), other = zn;
        };
        if (u > 0) consider(c[u - 1]);
        if (u + 1 < W) consider(c[u + 1]);
        if (up) consider(up[u]);
        if (dn) consider(dn[u]);
        if (best <= jump) continue;
        if (uniform01(image_rng_) >= p.flying_pixel_prob) continue;
        out[u] = static_cast<float>(zc + uniform01(image_rng_) * (other - zc));
      }
    }
  }

  // 2. Dropouts on absorptive / specular walkable surfaces.
  if (!labels.empty() && (p.dark_dropout_prob > 0.0 || p.glossy_dropout_prob > 0.0)) {
    int max_id = 0;
    for (const auto& s : surfaces) max_id = std::max(max_id, s.id);
    std::vector<double> drop(static_cast<size_t>(max_id) + 1, 0.0);
    for (const auto& s : surfaces) {
      if (s.id <= 0) continue;
      if (s.material == SurfaceMaterial::Dark) drop[s.id] = p.dark_dropout_prob;
      if (s.material == SurfaceMaterial::Glossy) drop[s.id] = p.glossy_dropout_prob;
    }
    for (int v = 0; v < H; ++v) {
      const int* l = labels.ptr<int>(v);
      float* out = z.ptr<float>(v);
      for (int u = 0; u < W; ++u) {
        const int id = l[u];
        if (id <= 0 || id > max_id || drop[id] <= 0.0 || !valid(out[u])) continue;
        if (uniform01(image_rng_) < drop[id]) out[u] = 0.0f;
      }
    }
  }

  // 3-5. Axial Gaussian noise, quantisation, range.
  const bool noise = p.sigma_a > 0.0 || p.sigma_b > 0.0;
  const double q = p.quantization;
  Gaussian gauss;
  for (int v = 0; v < H; ++v) {
    float* out = z.ptr<float>(v);
    for (int u = 0; u < W; ++u) {
      double zz = out[u];
      if (!(zz > 0.0 && std::isfinite(zz))) {
        out[u] = 0.0f;
        continue;
      }
      if (noise) zz += (p.sigma_a + p.sigma_b * zz * zz) * gauss(image_rng_);
      if (q > 0.0) zz = q * std::round(zz / q);
      out[u] = (zz > 0.0 && zz >= min_range && zz <= max_range) ? static_cast<float>(zz) : 0.0f;
    }
  }
}

Pose DepthNoiseModel::jitter() {
  if (!params_.enabled || (params_.jitter_rot_deg <= 0.0 && params_.jitter_trans <= 0.0)) return Pose::identity();
  Gaussian gauss;
  const double sr = params_.jitter_rot_deg * M_PI / 180.0, st = params_.jitter_trans;
  Eigen::Vector3d w, t;
  for (int i = 0; i < 3; ++i) w[i] = sr * gauss(jitter_rng_);
  for (int i = 0; i < 3; ++i) t[i] = st * gauss(jitter_rng_);
  return Pose(Eigen::Matrix3d(so3Exp(w)), t);
}

}  // namespace polygmap::sim
