#include "polygmap/perception/plane_fitter.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "simd.hpp"

namespace polygmap::perception {

namespace {
// Small, fast, seedable generator (SplitMix64): the fit must be reproducible frame to frame.
struct SplitMix {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  int below(int n) { return static_cast<int>((next() >> 33) % static_cast<uint64_t>(n)); }
};

// Points of (x, y, z)[0, n) within thr of the plane n . p = d (vectorised: SoA, integer count).
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES int countWithin(const float* __restrict x, const float* __restrict y,
                                                         const float* __restrict z, int n, float nx, float ny, float nz,
                                                         float d, float thr) {
  int c = 0;
  for (int i = 0; i < n; ++i) c += std::abs(nx * x[i] + ny * y[i] + nz * z[i] - d) < thr ? 1 : 0;
  return c;
}
constexpr int kMaxRefits = 4;  // least-squares refits on the inliers (step 2)

// Moments of the points within thr of the plane n . p = d, about the reference point r, in
// double: m = [count, sum q, sum of the 6 products q_i q_j (xx xy xz yy yz zz)], q = p - r.
// Eight independent partial sums per moment (the lane loop vectorises without reassociating a
// single sum, which GCC will not do for floating point), added at the end.
POLYGMAP_NOINLINE POLYGMAP_KERNEL_CLONES void inlierMoments(const float* __restrict x, const float* __restrict y,
                                                            const float* __restrict z, int n, float nx, float ny,
                                                            float nz, float d, float thr, double rx, double ry,
                                                            double rz, double* __restrict m) {
  constexpr int L = 8;
  double a[10][L] = {};
  auto add = [&](int i, int l) {
    const double w = std::abs(nx * x[i] + ny * y[i] + nz * z[i] - d) < thr ? 1.0 : 0.0;
    const double qx = x[i] - rx, qy = y[i] - ry, qz = z[i] - rz;
    const double wx = w * qx, wy = w * qy, wz = w * qz;
    a[0][l] += w, a[1][l] += wx, a[2][l] += wy, a[3][l] += wz;
    a[4][l] += wx * qx, a[5][l] += wx * qy, a[6][l] += wx * qz, a[7][l] += wy * qy, a[8][l] += wy * qz, a[9][l] += wz * qz;
  };
  int i = 0;
  for (; i + L <= n; i += L)
    for (int l = 0; l < L; ++l) add(i + l, l);
  for (int l = 0; i < n; ++i, ++l) add(i, l);
  for (int k = 0; k < 10; ++k) {
    m[k] = 0.0;
    for (int l = 0; l < L; ++l) m[k] += a[k][l];
  }
}
}  // namespace

RansacPlaneFitter::RansacPlaneFitter(const RansacParams& params) : params_(params) {
  const size_t n = 2 * static_cast<size_t>(std::clamp(params_.max_points, 16, 1 << 20));
  const size_t m = 2 * static_cast<size_t>(std::clamp(params_.max_hypothesis_points, 16, 1 << 20)) + 1;
  sx_.reserve(m), sy_.reserve(m), sz_.reserve(m);
  ax_.reserve(n), ay_.reserve(n), az_.reserve(n);
}

PlaneFit RansacPlaneFitter::fit(const std::vector<Eigen::Vector3f>& pts, uint32_t seed) const {
  PlaneFit out;
  const int N = static_cast<int>(pts.size());
  out.num_points = N;
  if (N < std::max(3, params_.min_points)) {
    out.reason = "too few valid pixels in the polygon";
    return out;
  }
  const float thr = static_cast<float>(params_.residual_threshold);
  const int step = std::max(1, N / std::max(16, params_.max_hypothesis_points));
  SplitMix rng{seed * 0x2545F4914F6CDD1Dull + 1};

  // 1. Hypotheses from 3 random points, scored on the subset.
  // The scoring subset (every step-th point) in structure-of-arrays form.
  const int M = (N + step - 1) / step;
  sx_.resize(M), sy_.resize(M), sz_.resize(M);
  for (int i = 0, j = 0; i < N; i += step, ++j) sx_[j] = pts[i].x(), sy_[j] = pts[i].y(), sz_[j] = pts[i].z();
  int best_score = -1;
  Eigen::Vector3f best_n = Eigen::Vector3f::UnitZ();
  float best_d = 0.0f;
  for (int t = 0; t < params_.max_trials; ++t) {
    const Eigen::Vector3f& a = pts[rng.below(N)];
    const Eigen::Vector3f& b = pts[rng.below(N)];
    const Eigen::Vector3f& c = pts[rng.below(N)];
    Eigen::Vector3f n = (b - a).cross(c - a);
    const float len = n.norm();
    if (!(len > 1e-9f)) continue;  // repeated or collinear sample
    n /= len;
    const float d = n.dot(a);
    const int score = countWithin(sx_.data(), sy_.data(), sz_.data(), M, n.x(), n.y(), n.z(), d, thr);
    if (score > best_score) {
      best_score = score;
      best_n = n;
      best_d = d;
    }
  }
  if (best_score <= 0) {
    out.reason = "no plane hypothesis (degenerate samples)";
    return out;
  }

  // 2. Least-squares refit on all inliers of the best hypothesis (double accumulation about a
  // reference point keeps the scatter well conditioned), repeated on the refit plane's own
  // inliers: where the noise is comparable to the band, the band about a hypothesis a few mm off
  // truncates the noise unevenly and one refit keeps part of that offset (the unit test's far
  // floor at 1.8-2.5 m: more than 2 mm off after one refit, within 1.6 mm after them);
  // each refit moves the band towards the densest layer, the plane.
  const Eigen::Vector3d ref = pts[0].cast<double>();
  ax_.resize(N), ay_.resize(N), az_.resize(N);
  for (int i = 0; i < N; ++i) ax_[i] = pts[i].x(), ay_[i] = pts[i].y(), az_[i] = pts[i].z();
  Eigen::Vector3f cur_n = best_n;
  float cur_d = best_d;
  Eigen::Vector3d n = best_n.cast<double>();
  double d = best_d;
  int prev_k = -1;
  for (int pass = 0; pass < kMaxRefits; ++pass) {
    double mom[10];
    inlierMoments(ax_.data(), ay_.data(), az_.data(), N, cur_n.x(), cur_n.y(), cur_n.z(), cur_d, thr, ref.x(), ref.y(),
                  ref.z(), mom);
    const int k = static_cast<int>(mom[0]);
    const Eigen::Vector3d sum(mom[1], mom[2], mom[3]);
    Eigen::Matrix3d sq;
    sq << mom[4], mom[5], mom[6], mom[5], mom[7], mom[8], mom[6], mom[8], mom[9];
    if (k < 3) {
      if (pass > 0) break;  // keep the previous refit
      out.reason = "too few inliers";
      return out;
    }
    const Eigen::Vector3d mean = sum / k;
    const Eigen::Matrix3d cov = sq / k - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    n = es.eigenvectors().col(0).normalized();
    d = n.dot(mean + ref);
    if (d > 0.0) {  // towards the camera at the origin: n . p < 0 on the plane
      n = -n;
      d = -d;
    }
    if (k == prev_k) break;  // the same inliers again: converged
    prev_k = k;
    cur_n = n.cast<float>();
    cur_d = static_cast<float>(d);
  }

  // 3. Inliers and RMS for the refit plane; outliers beyond what the sensor's noise explains.
  // A point p = z r (r the ray with unit z) moved by axial noise dz moves (n . r) dz off the plane.
  const Eigen::Vector3f nf = n.cast<float>();
  const float df = static_cast<float>(d);
  const float ks = static_cast<float>(params_.outlier_sigmas);
  const float na = static_cast<float>(params_.noise_sigma_a), nb = static_cast<float>(params_.noise_sigma_b);
  double r2 = 0.0;
  int inl = 0, outl = 0;
  for (int i = 0; i < N; ++i) {
    const float r = std::abs(nf.dot(pts[i]) - df);
    if (r < thr) {
      r2 += static_cast<double>(r) * r;
      ++inl;
      continue;
    }
    const float z = pts[i].z();
    const float along = z > 0.0f ? std::abs(nf.dot(pts[i])) / z : 1.0f;  // |n . r|
    if (!(r < ks * (na + nb * z * z) * along)) ++outl;
  }
  out.normal = n;
  out.d = d;
  out.has_plane = true;
  out.num_inliers = inl;
  out.inlier_ratio = static_cast<double>(inl) / N;
  out.rms = inl > 0 ? std::sqrt(r2 / inl) : 0.0;
  if (static_cast<double>(outl) / N > params_.max_outlier_ratio) {
    out.reason = "outlier ratio above perception.ransac.max_outlier_ratio";
    return out;
  }
  out.ok = true;
  return out;
}

}  // namespace polygmap::perception
