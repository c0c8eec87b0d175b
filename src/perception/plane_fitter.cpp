#include "polygmap/perception/plane_fitter.hpp"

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
}  // namespace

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
  // reference point keeps the scatter well conditioned).
  const Eigen::Vector3d ref = pts[0].cast<double>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sq = Eigen::Matrix3d::Zero();
  int k = 0;
  for (int i = 0; i < N; ++i) {
    if (std::abs(best_n.dot(pts[i]) - best_d) >= thr) continue;
    const Eigen::Vector3d q = pts[i].cast<double>() - ref;
    sum += q;
    sq.noalias() += q * q.transpose();
    ++k;
  }
  if (k < 3) {
    out.reason = "too few inliers";
    return out;
  }
  const Eigen::Vector3d mean = sum / k;
  const Eigen::Matrix3d cov = sq / k - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0).normalized();
  const Eigen::Vector3d centroid = mean + ref;
  double d = n.dot(centroid);
  if (d > 0.0) {  // towards the camera at the origin: n . p < 0 on the plane
    n = -n;
    d = -d;
  }

  // 3. Inliers and RMS for the refit plane.
  const Eigen::Vector3f nf = n.cast<float>();
  const float df = static_cast<float>(d);
  double r2 = 0.0;
  int inl = 0;
  for (int i = 0; i < N; ++i) {
    const float r = nf.dot(pts[i]) - df;
    if (std::abs(r) < thr) {
      r2 += static_cast<double>(r) * r;
      ++inl;
    }
  }
  out.normal = n;
  out.d = d;
  out.has_plane = true;
  out.num_inliers = inl;
  out.inlier_ratio = static_cast<double>(inl) / N;
  out.rms = inl > 0 ? std::sqrt(r2 / inl) : 0.0;
  if (1.0 - out.inlier_ratio > params_.max_outlier_ratio) {
    out.reason = "outlier ratio above perception.ransac.max_outlier_ratio";
    return out;
  }
  out.ok = true;
  return out;
}

}  // namespace polygmap::perception
