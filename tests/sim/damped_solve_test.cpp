// The damped leg inverse (sim/physics/damped_solve.hpp) against its closed form on diagonal and
// rotated Jacobians.
#include <gtest/gtest.h>

#include "sim/physics/damped_solve.hpp"

using polygmap::sim::dampedSolve;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

namespace {

/// A 6×6 with singular values `s` between two fixed random rotations.
Mat6 withSingularValues(const Vec6& s) {
  std::srand(7);
  const Mat6 U = Mat6::Random().householderQr().householderQ();
  const Mat6 V = Mat6::Random().householderQr().householderQ();
  return U * s.asDiagonal() * V.transpose();
}

}  // namespace

TEST(DampedSolve, ExactAboveTheThreshold) {
  Vec6 s;
  s << 2.0, 1.5, 1.0, 0.5, 0.2, 0.05;
  const Mat6 J = withSingularValues(s);
  const Vec6 b = Vec6::LinSpaced(6, -1.0, 1.0);
  const Vec6 x = dampedSolve(J, b, 0.03);
  EXPECT_LT((J * x - b).norm(), 1e-12);
  const Mat6 X = dampedSolve(J, Mat6(Mat6::Identity()), 0.03);
  EXPECT_LT((J * X - Mat6::Identity()).norm(), 1e-10);
}

TEST(DampedSolve, BoundedAtTheSingularityAndContinuousAtTheThreshold) {
  // Along the singular direction the gain is σ / (σ² + λ²) = σ / t² with λ² = t² − σ²: it falls
  // to zero at σ = 0 (where the exact inverse is unbounded) and equals 1/σ at σ = t.
  const double t = 0.03;
  for (const double smin : {0.0, 1e-4, 0.003, 0.015, 0.0299999}) {
    Vec6 s;
    s << 2.0, 1.5, 1.0, 0.5, 0.2, smin;
    const Mat6 J = withSingularValues(s);
    const Eigen::JacobiSVD<Mat6> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Vec6 u_weak = svd.matrixU().col(5), u_strong = svd.matrixU().col(0);
    const Vec6 x = dampedSolve(J, u_weak, t);
    EXPECT_NEAR(x.norm(), smin / (t * t), 1e-6) << smin;
    EXPECT_LE(x.norm(), 1.0 / t + 1e-9);  // never more than the exact inverse gives at the threshold
    // The well-conditioned directions are inverted with the same damping λ: 2 / (4 + λ²).
    const Vec6 y = dampedSolve(J, u_strong, t);
    EXPECT_NEAR(y.norm(), 2.0 / (4.0 + t * t - smin * smin), 1e-9) << smin;
  }
  Vec6 s;
  s << 2.0, 1.5, 1.0, 0.5, 0.2, t;
  const Mat6 J = withSingularValues(s);
  const Eigen::JacobiSVD<Mat6> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  EXPECT_NEAR(dampedSolve(J, Vec6(svd.matrixU().col(5)), t).norm(), 1.0 / t, 1e-6);  // exact at σ = t
  EXPECT_NEAR(dampedSolve(J, Vec6(svd.matrixU().col(5)), t * (1 + 1e-9)).norm(), 1.0 / t, 1e-3);  // damped just below
}
