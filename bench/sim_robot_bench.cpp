// Cost of the robot model: closed-form leg IK, one scripted-walk state (base + both legs' IK and
// Jacobian rates), and the proprioceptive streams of one second of walking.
#include <benchmark/benchmark.h>

#include "polygmap/core/humanoid_kinematics.hpp"
#include "sim/sensor_models.hpp"
#include "sim/stair_scene.hpp"

using namespace polygmap;
using namespace polygmap::sim;

static void BM_LegInverseKinematics(benchmark::State& state) {
  const HumanoidKinematics k;
  LegAngles q;
  q << 0.1, 0.05, -0.5, 1.0, -0.5, -0.05;
  const Pose T = k.soleInBase(Side::Left, q);
  for (auto _ : state) {
    LegAngles out;
    benchmark::DoNotOptimize(k.inverse(Side::Left, T, out));
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_LegInverseKinematics);

static void BM_ContactJacobians(benchmark::State& state) {
  const HumanoidKinematics k;
  LegAngles q;
  q << 0.1, 0.05, -0.5, 1.0, -0.5, -0.05;
  for (auto _ : state)
    for (int c = 0; c < 4; ++c) benchmark::DoNotOptimize(k.contactJacobian(Side::Right, static_cast<Corner>(c), q));
}
BENCHMARK(BM_ContactJacobians);

static const ScriptedWalk& walk() {
  static const ScriptedWalk w(buildStairScene(StairSpec()), Pose::fromXYZYaw(-0.8, 0, 0, 0), WalkParams());
  return w;
}

static void BM_ScriptedWalkState(benchmark::State& state) {
  const ScriptedWalk& w = walk();
  double t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(w.at(t));
    t += 0.002;
    if (t > w.duration()) t = 0;
  }
}
BENCHMARK(BM_ScriptedWalkState);

static void BM_SensorStreamsOneSecond(benchmark::State& state) {
  const ScriptedWalk& w = walk();
  const SimParams p;
  for (auto _ : state) benchmark::DoNotOptimize(simulateSensors([&](Timestamp t) { return w.at(t); }, 1.0, p));
}
BENCHMARK(BM_SensorStreamsOneSecond)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
