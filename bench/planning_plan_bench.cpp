// A 10-step plan with swing trajectories (lowest-lift edge clearance, sampled at dt) on
// 10 steps of 0.15 x 0.28 m with a 0.03 m nosing: SS climbs 10 treads, DS 5.
#include <benchmark/benchmark.h>

#include "polygmap/planning/footstep_planner.hpp"
#include "../tests/planning/stair_polygons.hpp"

using namespace polygmap;
using namespace polygmap::planning;

static void BM_Plan10Steps(benchmark::State& state) {
  test::Stairs s;
  s.steps = 10;
  s.rise = 0.15;
  s.nosing = 0.03;
  const auto polys = test::stairPolygons(s);
  PlanningParams pp;
  pp.gait = state.range(0) ? "DS" : "SS";
  const FootstepPlanner planner(pp, HumanoidDimensions());
  TorsoPose t;
  t.position = {-0.2, 0.0, 0.72};
  size_t steps = 0;
  for (auto _ : state) {
    const Plan p = planner.plan(polys, t, {}, 10);
    if (!p.ok) state.SkipWithError(p.message().c_str());
    steps = p.steps.size();
    benchmark::DoNotOptimize(p.trajectory.data());
  }
  state.counters["steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_Plan10Steps)->Arg(0)->Arg(1)->ArgNames({"DS"})->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
