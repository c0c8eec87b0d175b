// Cost of the physical robot per physics step (physics.timestep, 1 ms by default): one walking
// controller tick (estimate, ZMP preview, inverse kinematics, torques) plus MuJoCo's mj_step
// with the sole contacts, the sensor models and the judge's contact check — what
// PhysicsExecutor::advanceTo does for each millisecond of a climb. Below 1 ms per step the robot
// runs faster than real time (camera rendering and the pipeline come on top: see
// `polygmap climb`'s real-time factor).
#include <benchmark/benchmark.h>

#include <memory>
#include <stdexcept>

#include "io/config.hpp"
#include "polygmap/pipeline/map_planner.hpp"
#include "sim/physics/physics_executor.hpp"
#include "sim/stair_scene.hpp"

using namespace polygmap;
using namespace polygmap::sim;

namespace {

/// The robot on a 12 m floor, standing or walking DS plans from the true floor; a walking robot
/// near the far end starts again at the near end (see BM_PhysicsStepWalking).
struct BenchRobot {
  static constexpr double kStartX = -5.0, kEndX = 4.0;
  Config cfg;
  Scene scene = floorScene(6, 3);
  std::unique_ptr<PhysicsExecutor> ex;
  pipeline::MapPlanner planner{cfg.foothold, cfg.planning, cfg.robot};
  planning::Plan plan;
  size_t step = 0, steps_in_plan = 0;
  StepRecord rec;
  Timestamp next = 0.0;
  bool walking = false;

  BenchRobot() {
    const Pose base0 = Pose::fromXYZYaw(kStartX, 0, cfg.planning.torso_height, 0);
    std::array<Pose, 2> soles{Pose::fromXYZYaw(kStartX, cfg.planning.y_b, 0, 0), Pose::fromXYZYaw(kStartX, -cfg.planning.y_b, 0, 0)};
    ex = std::make_unique<PhysicsExecutor>(scene, cfg, base0, soles);
    ex->advanceTo(1.0);  // settled on its soles
  }
  void newPlan() {
    const RobotState s = ex->state(ex->now());
    plan = planner.plan({scene.surfaces.front().polygon}, {}, s.T_world_base, s.T_world_sole, "DS", 2);
    if (!plan.ok) throw std::runtime_error("no plan on the floor: " + plan.message());
    ex->startPlan(plan, Pose(), s.T_world_base, ex->now());
    steps_in_plan = std::min<size_t>(2, plan.steps.size());
    step = 0;
    rec = StepRecord();
    next = ex->startStep(step, rec);
  }
  /// One physics step; walking: the loop's step bookkeeping. True when the plan is done (the
  /// caller plans anew, outside the timing: planning is the pipeline's cost, not the robot's).
  bool tick() {
    const Timestamp to = ex->now() + cfg.physics.timestep;
    ex->advanceTo(to);
    if (!walking || to + 1e-9 < next) return false;
    if (!ex->stepDone(step, to, rec, next)) return false;
    if (!rec.failure.empty()) throw std::runtime_error("step failed: " + rec.failure);
    if (++step >= steps_in_plan) return true;
    rec = StepRecord();
    next = ex->startStep(step, rec);
    return false;
  }
};

void BM_PhysicsStepStanding(benchmark::State& state) {
  BenchRobot r;
  for (auto _ : state) r.tick();
  state.counters["sim_s"] = r.ex->now();
}
BENCHMARK(BM_PhysicsStepStanding)->Unit(benchmark::kMicrosecond);

void BM_PhysicsStepWalking(benchmark::State& state) {
  auto r = std::make_unique<BenchRobot>();
  r->walking = true;
  r->newPlan();
  double sim_s = 0.0, steps = 0.0;
  for (auto _ : state) {
    if (r->tick()) {
      state.PauseTiming();
      if (r->ex->state(r->ex->now()).T_world_base.translation.x() > BenchRobot::kEndX) {
        sim_s += r->ex->now();
        steps += static_cast<double>(r->ex->stats().touchdowns);
        r = std::make_unique<BenchRobot>();
        r->walking = true;
      }
      r->newPlan();
      state.ResumeTiming();
    }
  }
  state.counters["sim_s"] = sim_s + r->ex->now();
  state.counters["steps"] = steps + static_cast<double>(r->ex->stats().touchdowns);
}
BENCHMARK(BM_PhysicsStepWalking)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
