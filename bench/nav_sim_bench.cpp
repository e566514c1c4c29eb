// The nav world's own micro-benchmarks (bench/<world>_*, next to no other world's): its env's
// steps per second with RGB-D, RGB and no rendering (128×128 front camera; NavConfig knobs that
// sim::World does not expose) and a whole JSON-expert episode.
// One core, as the issue asks:  LP_NUM_THREADS=0 taskset -c 0 build/bench/sim_bench
// (LP_NUM_THREADS=0 makes llvmpipe, the software GL, rasterize in the calling thread). CPU time
// is the process total; on a busy machine compare CPU, not wall, time.
// Expert success rates are measured by `vla sim --task nav --evaluate-expert 200`.
#include <benchmark/benchmark.h>

#include "vla/sim/worlds/nav/nav_env.h"
#include "vla/sim/worlds/nav/nav_expert.h"

namespace {

using vla::sim::Action;
using vla::sim::ActionInterface;
using vla::sim::TaskSpec;
using vla::sim::nav::NavConfig;
using vla::sim::nav::NavEnv;

TaskSpec twist_task() {
  TaskSpec task;
  task.target = "ball";
  task.action_interface = ActionInterface::kTwist;
  task.max_steps = 1 << 30;
  return task;
}

// One control step (0.1 s, 20 physics steps) turning in place, rendering the observation.
void run_twist_steps(benchmark::State& state, const NavConfig& config) {
  NavEnv env(config);
  env.reset(1, twist_task());
  for (auto _ : state) {
    auto result = env.step(Action::twist(0.0, 0.6));
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_NavStepRgbdRender(benchmark::State& state) {
  NavConfig config;
  run_twist_steps(state, config);
}
BENCHMARK(BM_NavStepRgbdRender)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

void BM_NavStepRgbRender(benchmark::State& state) {
  NavConfig config;
  config.render_depth = false;
  run_twist_steps(state, config);
}
BENCHMARK(BM_NavStepRgbRender)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

void BM_NavStepNoRender(benchmark::State& state) {
  NavConfig config;
  config.render = false;
  run_twist_steps(state, config);
}
BENCHMARK(BM_NavStepNoRender)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();

// A whole JSON-command expert episode without rendering (reset + ~8 commands).
void BM_NavJsonExpertEpisode(benchmark::State& state) {
  NavConfig config;
  config.render = false;
  NavEnv env(config);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    TaskSpec task;
    task.target = "medkit";
    env.reset(seed++, task);
    vla::sim::StepResult r;
    do r = env.step(Action::command(vla::sim::nav::json_expert(env).to_json_text()));
    while (!r.done);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_NavJsonExpertEpisode)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();
