// The deployed loop's timing on the nav simulator with a policy inferring asynchronously:
//   BM_ControlLoop           — the executor for a few seconds at 50 Hz: control period and its
//                               jitter (p50/p99/max), overruns, observation-to-action latency
//                               and ActionSource::infer latency (p50/p99);
//   BM_ObservationToAction   — one synchronous observe (render) + infer, p50/p99.
// The policy is the default flow preset (untrained weights time the same as trained ones) with
// [v, omega] actions, or the checkpoint in $VLA_BENCH_CHECKPOINT.
//
//   build/bench/runtime_bench --benchmark_counters_tabular=true
//
// Links: vla_runtime vla_text benchmark::benchmark (and vla_torch + the torch PCH).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <deque>
#include <thread>
#include <vector>

#include "vla/policy/policy.h"
#include "vla/runtime/executor.h"
#include "vla/runtime/policy_source.h"
#include "vla/runtime/sim_robot.h"
#include "vla/text/bpe_trainer.h"

namespace {

using namespace vla;

std::shared_ptr<runtime::ActionSource> bench_source() {
  if (const char* dir = std::getenv("VLA_BENCH_CHECKPOINT"))
    return runtime::load_policy_source(dir);
  const std::string a = "go to the medical kit";
  const std::string b = "find the red soccer ball and stop in front of it";
  std::vector<std::string> corpus;
  for (int i = 0; i < 50; ++i) {
    corpus.push_back(a);
    corpus.push_back(b);
  }
  text::BpeTrainerConfig tok;
  tok.vocab_size = 400;
  tok.special_tokens = {"<|endoftext|>"};
  policy::PolicyConfig c = policy::PolicyConfig::preset("flow");
  c.action_dim = 2;
  auto p = policy::Policy::create(c, text::train_bpe_tokenizer_json(corpus, tok), 1);
  p->model()->eval();
  return runtime::make_policy_source(p);
}

void put(benchmark::State& state, const std::string& name, const runtime::Percentiles& p,
         double scale = 1e3) {
  state.counters[name + "_p50"] = p.p50 * scale;
  state.counters[name + "_p99"] = p.p99 * scale;
  state.counters[name + "_max"] = p.max * scale;
}

void BM_ControlLoop(benchmark::State& state) {
  auto source = bench_source();
  runtime::SimRobotConfig rc;
  auto robot = std::make_shared<runtime::SimRobot>(rc, 3, "medkit");
  runtime::ExecutorStatus st;
  for (auto _ : state) {
    robot->reset(3, "medkit");
    runtime::Executor ex(robot, source);
    ex.set_instruction("go to the medical kit");
    ex.start();
    std::this_thread::sleep_for(std::chrono::seconds(state.range(0)));
    st = ex.status();
    ex.stop();
  }
  // Milliseconds, except counts.
  put(state, "period_ms", st.control.period_s);
  put(state, "jitter_ms", st.control.jitter_s);
  put(state, "obs_to_action_ms", st.control.latency_s);
  put(state, "infer_ms", st.inference_latency_s);
  state.counters["overruns"] = static_cast<double>(st.control.overruns);
  state.counters["ticks"] = static_cast<double>(st.control.ticks);
  state.counters["chunks"] = static_cast<double>(st.chunks_accepted);
  state.counters["rate_hz"] = st.control.rate_hz;
}
BENCHMARK(BM_ControlLoop)->Arg(5)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_ObservationToAction(benchmark::State& state) {
  auto source = bench_source();
  runtime::SimRobot robot(runtime::SimRobotConfig{}, 3, "medkit");
  std::deque<double> samples;
  std::uint64_t seq = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    runtime::ActionRequest req;
    req.observation = robot.observe();
    req.observation.instruction = "go to the medical kit";
    req.sequence = ++seq;
    const runtime::ActionReply reply = source->infer(req);
    robot.apply(reply.actions.front());
    samples.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  put(state, "latency_ms", runtime::percentiles(samples));
}
BENCHMARK(BM_ObservationToAction)->Iterations(100)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
