// A 10-step plan with swing trajectories (lowest-lift edge clearance, sampled at dt) on
// 10 steps of 0.15 x 0.28 m with a 0.03 m nosing: SS climbs 10 treads, DS 5.
// And `polygmap plan`'s work (the torso path along the map's treads, then the plan) on large
// maps: a staircase amid spread clutter, and a spiral whose treads stack turn over turn.
#include <benchmark/benchmark.h>

#include "polygmap/planning/footstep_planner.hpp"
#include "polygmap/planning/torso_path.hpp"
#include "../tests/planning/large_maps.hpp"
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

// What `polygmap plan --map` does: stairTorsoPath, then the DS plan (40 steps at most), from
// the floor 0.3 m before the first riser. range(0): polygons in the map; range(1): 0 = the
// staircase amid spread clutter (test::clutteredStairs), 1 = the stacked spiral.
static void BM_PlanLargeMap(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto polys = state.range(1) ? test::stackedSpiral(n) : test::clutteredStairs(n);
  const PlanningParams pp;
  const FootstepPlanner planner(pp, HumanoidDimensions());
  TorsoPose t;
  t.position = {-0.3, 0.0, 0.72};
  size_t steps = 0;
  for (auto _ : state) {
    const std::vector<TorsoPose> path = stairTorsoPath(polys, t, pp);
    const Plan p = planner.plan(polys, t, path);
    steps = p.steps.size();
    benchmark::DoNotOptimize(p.trajectory.data());
  }
  state.counters["steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_PlanLargeMap)
    ->ArgsProduct({{250, 1000, 2000}, {0, 1}})
    ->Args({10000, 0})  // the map reader's kMaxMapPolygons, spread
    ->ArgNames({"polygons", "stacked"})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
