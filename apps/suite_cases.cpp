// The suite's cases: the randomised staircases and the classes of their failures (apps/suite.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "apps/suite.hpp"

namespace polygmap::apps {
namespace {

std::string fmtNum(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", v);
  return b;
}

}  // namespace

std::string failureClass(const nlohmann::json& j) {
  const std::string why = j.value("reason", std::string());
  auto has = [&why](const char* s) { return why.find(s) != std::string::npos; };
  if (j.value("fall", false) || has("fall:")) return "fall";
  if (j.value("safe_stop", false) || has("no plan")) return "refused plan";
  if (has("collision") || has(" hit ")) return "edge contact";
  if (has("planned tread height")) return "estimator divergence";
  if (has("of the sole on surface") || has("no support under") || has("did not complete") || has("no ground under")) {
    return "missed or short step";
  }
  // Safe all along but never there: the step or time budget ran out (stepping in place).
  if (why.rfind("no progress", 0) == 0 || why.rfind("time limit", 0) == 0) return "no progress";
  return "other";
}

SuiteCase makeCase(int base_seed, int i) {
  SuiteCase c;
  c.index = i;
  c.seed = base_seed * 100003 + i;
  std::mt19937_64 g(static_cast<uint64_t>(c.seed));
  auto U = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); };
  // Values rounded as they are written (the descending flight must match the ascending one).
  auto R = [](double v, double q) { return std::round(v / q) * q; };
  const double rise = R(U(0.08, 0.18), 1e-4), run = R(U(0.24, 0.36), 1e-4), width = R(U(0.8, 2.0), 1e-3);
  const double nosing = U(0.0, 1.0) < 0.5 ? 0.0 : R(U(0.0, 0.04), 1e-4);
  double spiral = U(0.0, 1.0) < 0.7 ? 0.0 : R(U(1.0, 15.0), 0.01);  // the scene allows 0 or [1, 90] deg
  // A spiral's treads are wedges about its axis: the run is their depth on the walking line
  // (the middle of the width, where the robot starts), so the axis lies run / angle from it.
  // (A fixed 0.25 m column made a 4 deg spiral of 1.6 m width 7 cm deep on the walking line.)
  // The scene allows an inner radius of 0.25-10 m: a gentler turn is raised to fit, a sharper
  // one keeps the 0.25 m column and a deeper tread.
  double inner_radius = 0.0;
  if (spiral > 0.0) {
    const double half = 0.5 * width;
    if (run / (spiral * M_PI / 180.0) - half > 10.0) spiral = std::ceil(run / (10.0 + half) * 180.0 / M_PI * 100.0) / 100.0;
    inner_radius = std::clamp(R(run / (spiral * M_PI / 180.0) - half, 1e-3), 0.25, 10.0);
  }
  const bool dark = U(0.0, 1.0) < 0.2;
  const bool updown = U(0.0, 1.0) < 0.3 && spiral == 0.0;
  const int steps = 3 + static_cast<int>(U(0.0, 4.0));
  const double noise = U(0.5, 1.5), drift = U(0.0, 2.0);
  c.gait = U(0.0, 1.0) < 0.5 ? "DS" : "SS";
  char b[2048];
  std::snprintf(b, sizeof b,
                "name: suite_%d\ndescription: suite case %d\nscene:\n  steps: %d\n  rise: %.4f\n  run: %.4f\n  width: %.3f\n"
                "  nosing: %.4f\n  spiral_angle_deg: %.2f\n%s%s%s"
                "start: {x: -0.8, y: 0.0, yaw_deg: 0.0}\nseed: %d\nconfig:\n  sim:\n    depth_noise:\n      sigma_a: %.5f\n"
                "      sigma_b: %.5f\n    lio:\n      drift_rate: [%.5f, %.5f, %.5f]\n",
                i, i, steps, rise, run, width, nosing, spiral,
                spiral > 0 ? ("  inner_radius: " + fmtNum(inner_radius) + "\n").c_str() : "",
                dark ? "  tread_material: dark\n" : "",
                updown ? (std::string("  landing_depth: 1.0\n  down_steps: ") + std::to_string(steps) + "\n  down_rise: " +
                          fmtNum(rise) + "\n  down_run: " + fmtNum(run) + "\n").c_str()
                       : "",
                c.seed % 1000000, 0.001 * noise, 0.0012 * noise, 0.002 * drift, 0.002 * drift, 0.001 * drift);
  c.yaml = b;
  snprintf(b, sizeof b, "rise %.3f run %.3f width %.2f nosing %.3f spiral %.1f%s%s steps %d noise x%.2f drift x%.2f %s", rise,
           run, width, nosing, spiral, dark ? " dark" : "", updown ? " up+down" : "", steps, noise, drift, c.gait.c_str());
  c.desc = b;
  return c;
}

std::string caseId(int index) {
  char b[16];
  std::snprintf(b, sizeof b, "%04d", index);
  return b;
}

}  // namespace polygmap::apps
