// The whole cycle over a recorded walk: every sensor stream and depth frame of a
// `polygmap sim record` dataset replayed through the Pipeline in the closed loop's arrival order
// (sim::replayDataset), a DS plan every plan_every frames (2 s: the closed loop's cadence on
// stairs_10, one plan per step pair). Per stage the p50 / p90 / max over the walk's frames, ms,
// as counters (the frames.csv columns of sim/frame_timing.hpp: estimation since the previous
// frame, self-filter, perception, map update and its vote and outline parts, footholds and
// planning over the frames a plan followed, the whole cycle); the iteration time is the walk's
// summed cycle. One iteration replays the whole walk from an empty map.
//
//   polygmap sim record --scenario stairs_10 --out /tmp/stairs_10
//   POLYGMAP_CYCLE_DATASET=/tmp/stairs_10 build/bench/sim_cycle_bench --benchmark_repetitions=5
//
// POLYGMAP_CYCLE_SCENARIO names the scenario the dataset was recorded in (default stairs_10: its
// config gives the pipeline's parameters); POLYGMAP_CYCLE_CPU_CLOCK=1 times the stages on this
// thread's CPU clock instead of the wall clock (a machine loaded by other work inflates wall
// time, not CPU time). Without POLYGMAP_CYCLE_DATASET the benchmark reports an error and skips.
#include <cstdlib>
#include <string>

#include <benchmark/benchmark.h>

#include "io/config.hpp"
#include "io/dataset.hpp"
#include "polygmap/core/stage_clock.hpp"
#include "sim/closed_loop.hpp"
#include "sim/frame_timing.hpp"
#include "sim/scenario.hpp"

using namespace polygmap;

namespace {

constexpr int kPlanEvery = 60;

const char* env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

void BM_WholeCycleRecordedWalk(benchmark::State& state) {
  const char* dir = env("POLYGMAP_CYCLE_DATASET");
  if (!dir) {
    state.SkipWithError("set POLYGMAP_CYCLE_DATASET to a `polygmap sim record --scenario stairs_10` folder");
    return;
  }
  const bool cpu = env("POLYGMAP_CYCLE_CPU_CLOCK") && std::string(env("POLYGMAP_CYCLE_CPU_CLOCK")) == "1";
  stageClockThreadCpu() = cpu;
  perception::PlaneExtractor::useThreadCpuClock(cpu);
  const std::string scenario = env("POLYGMAP_CYCLE_SCENARIO") ? env("POLYGMAP_CYCLE_SCENARIO") : "stairs_10";
  io::Dataset data;
  pipeline::PipelineParams params;
  try {
    data = io::readDataset(dir);
    const sim::Scenario sc = sim::loadScenario(scenario, std::string(POLYGMAP_SOURCE_DIR) + "/scenarios");
    params = sim::pipelineParams(sim::scenarioConfig(sc, loadConfig({defaultConfigPath()})));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  if (data.frames.empty() || data.base_groundtruth.empty()) {
    state.SkipWithError("the dataset has no depth frames or no base ground truth");
    return;
  }
  if (data.camera.intrinsics.width != params.intrinsics.width || data.camera.intrinsics.height != params.intrinsics.height) {
    state.SkipWithError("the dataset's camera is not the scenario's (POLYGMAP_CYCLE_SCENARIO)");
    return;
  }
  std::vector<sim::FrameRecord> all;
  for (auto _ : state) {
    pipeline::Pipeline p(params);
    p.setInitialPose(data.base_groundtruth.front().pose);
    std::vector<sim::FrameRecord> records;
    records.reserve(data.frames.size());
    sim::replayDataset(data, p, data.frames.back().t, [&](pipeline::Pipeline& q) {
      if (!q.lastFrame().reason.empty()) return;  // perception refused it
      sim::FrameRecord r = sim::frameRecord(q);
      if ((records.size() + 1) % kPlanEvery == 0) {
        benchmark::DoNotOptimize(q.plan("DS", 2));
        r.plan = q.lastPlanTimings();
        r.plans = 1;
      }
      records.push_back(r);
    });
    double cycle = 0.0;
    for (const sim::FrameRecord& r : records) cycle += sim::cycleMs(r);
    state.SetIterationTime(cycle * 1e-3);
    all.insert(all.end(), records.begin(), records.end());
  }
  const nlohmann::json s = sim::frameTimingSummary(all);
  for (const char* stage : {"estimation", "self_filter", "total", "map", "map_vote", "map_outline", "footholds", "planning", "cycle"}) {
    if (!s.contains(stage)) continue;
    const std::string name = std::string(stage) == "total" ? "perception" : stage;
    for (const char* q : {"p50", "p90", "max"}) state.counters[name + "_" + q] = s[stage][q].get<double>();
  }
  state.counters["frames"] = static_cast<double>(all.size()) / static_cast<double>(state.iterations());
}

}  // namespace

BENCHMARK(BM_WholeCycleRecordedWalk)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
