// ZMP preview control (Kajita 2003): the servo's gains and its tracking of a ZMP reference.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "polygmap/core/error.hpp"
#include "sim/physics/zmp_preview.hpp"

using namespace polygmap;
using namespace polygmap::sim;

namespace {

/// Runs the servo over a reference known preview_time ahead; returns the worst ZMP error over
/// [t_check, end) and leaves the final state in `a`.
double track(const ZmpPreview& p, double (*ref)(double), double t_end, double t_check, PreviewAxis& a) {
  const int N = p.previewSamples();
  std::vector<double> r(static_cast<size_t>(N + 1));
  double worst = 0.0;
  for (int k = 0; k * p.dt() < t_end; ++k) {
    const double t = k * p.dt();
    for (int j = 0; j <= N; ++j) r[static_cast<size_t>(j)] = ref(t + j * p.dt());
    if (t >= t_check) worst = std::max(worst, std::abs(p.zmp(a) - ref(t)));
    p.step(a, r.data(), N + 1);
  }
  return worst;
}

// The changes come after the 1.6 s horizon, so the servo sees each coming from the start (one
// already inside the horizon at t = 0 makes it jerk the CoM: 2 cm of ZMP error at once).
double stepAt2s(double t) { return t < 2.0 ? 0.0 : 0.1; }
double ramp(double t) { return t < 2.0 ? 0.0 : (t < 2.8 ? 0.1 * (t - 2.0) / 0.8 : 0.1); }
double zero(double) { return 0.0; }

}  // namespace

TEST(ZmpPreview, GainsHaveKajitasShape) {
  const ZmpPreview p(0.005, 0.8, 1.6, 1.0, 1e-6);
  EXPECT_EQ(p.previewSamples(), 320);
  EXPECT_GT(p.integralGain(), 0.0);
  EXPECT_GT(p.stateGain()[0], 0.0);
  // G_p(1) = -G_i; the preview gains are negative and fade to a small fraction over the horizon.
  EXPECT_DOUBLE_EQ(p.previewGains().front(), -p.integralGain());
  double peak = 0.0;
  for (double g : p.previewGains()) {
    EXPECT_LE(g, 0.0);
    peak = std::max(peak, std::abs(g));
  }
  EXPECT_LT(std::abs(p.previewGains().back()), 0.01 * peak);
}

TEST(ZmpPreview, TheZmpFollowsARampAndTheCentreOfMassSettlesOnIt) {
  const ZmpPreview p(0.005, 0.76, 1.6, 1.0, 1e-6);
  PreviewAxis a;
  const double worst = track(p, ramp, 5.0, 0.0, a);
  EXPECT_LT(worst, 0.002);  // the ZMP within 2 mm of the reference all along
  EXPECT_NEAR(a.x[0], 0.1, 0.002);  // the CoM over the new ZMP
  EXPECT_NEAR(a.x[1], 0.0, 0.002);
}

TEST(ZmpPreview, AStepSeenInAdvanceIsTrackedOnceItHappens) {
  const ZmpPreview p(0.005, 0.76, 1.6, 1.0, 1e-6);
  PreviewAxis a;
  // A step is not trackable by a cart-table ZMP at the instant it happens; a tenth of a second
  // after it the ZMP is on it.
  EXPECT_LT(track(p, stepAt2s, 4.0, 2.1, a), 0.005);
  EXPECT_NEAR(a.x[0], 0.1, 0.002);
}

TEST(ZmpPreview, AtRestOnAConstantReferenceItStaysAtRest) {
  const ZmpPreview p(0.005, 0.76, 1.6, 1.0, 1e-6);
  PreviewAxis a;
  track(p, zero, 2.0, 0.0, a);
  EXPECT_NEAR(a.x.norm(), 0.0, 1e-12);
  EXPECT_NEAR(a.error_sum, 0.0, 1e-12);
}

TEST(ZmpPreview, RefusesBadParameters) {
  EXPECT_THROW(ZmpPreview(0.0, 0.76, 1.6, 1.0, 1e-6), InputError);
  EXPECT_THROW(ZmpPreview(0.005, -0.1, 1.6, 1.0, 1e-6), InputError);
  EXPECT_THROW(ZmpPreview(0.005, 0.76, 0.001, 1.0, 1e-6), InputError);
  EXPECT_THROW(ZmpPreview(0.005, 0.76, 1.6, 1.0, 0.0), InputError);
  const ZmpPreview p(0.005, 0.76, 1.6, 1.0, 1e-6);
  PreviewAxis a;
  EXPECT_THROW(p.step(a, nullptr, 0), InputError);
}
