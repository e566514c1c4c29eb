// Policy::act latency at batch 1 for every head on the default (preset) configs, with 1 and 2
// intra-op threads (json included), p50/p99 over 200 calls; parameter counts; and for the flow
// head the shares of act() spent encoding the prefix and running the action expert's Euler steps.
//
//   taskset -c 0 build/bench/policy_bench --benchmark_filter=/1/      (one thread)
//   taskset -c 0,1 build/bench/policy_bench --benchmark_filter=/2/    (two threads)
// --benchmark_counters_tabular=true prints one column per counter.
//
// Links: vla_policy vla_text benchmark::benchmark (and vla_torch + the torch PCH).
#include <ATen/CPUGeneratorImpl.h>
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <vector>

#include "vla/core/json_command.h"
#include "vla/policy/heads/flow_head.h"
#include "vla/policy/policy.h"
#include "vla/text/bpe_trainer.h"

namespace {

using vla::policy::Policy;
using vla::policy::PolicyConfig;

const std::string& tokenizer_json() {
  static const std::string json = [] {
    std::vector<std::string> corpus;
    for (int i = 0; i < 50; ++i) {
      corpus.push_back(
          vla::JsonCommand{vla::JsonCommand::Kind::kMove, 0.1 * i, 0, false}.to_json_text());
      corpus.push_back(
          vla::JsonCommand{vla::JsonCommand::Kind::kRotate, 0, 10.0 * (i % 3 + 1), i % 2 == 0}
              .to_json_text());
      corpus.push_back("pick up the red cube and place it in the bowl");
      corpus.push_back("go to the medical kit");
    }
    vla::text::BpeTrainerConfig cfg;
    cfg.vocab_size = 512;
    cfg.special_tokens = {"<|endoftext|>"};
    return vla::text::train_bpe_tokenizer_json(corpus, cfg);
  }();
  return json;
}

std::shared_ptr<Policy> make_policy(const std::string& head) {
  PolicyConfig c = PolicyConfig::preset(head);
  if (head != "json") c.state_dim = 8;
  auto p = Policy::create(c, tokenizer_json(), 1);
  p->model()->eval();
  return p;
}

vla::Observation observation(const PolicyConfig& c) {
  vla::Observation obs;
  vla::Image img(static_cast<int>(c.image_size), static_cast<int>(c.image_size), 3);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = static_cast<std::uint8_t>(i * 31);
  for (const auto& cam : c.cameras) obs.images[cam] = img;
  obs.state.assign(static_cast<std::size_t>(c.state_dim), 0.1);
  obs.instruction = "pick up the red cube and place it in the bowl";
  return obs;
}

void report_percentiles(benchmark::State& state, std::vector<double>& ms) {
  std::sort(ms.begin(), ms.end());
  auto at = [&](double q) { return ms[static_cast<std::size_t>(q * (ms.size() - 1))]; };
  state.counters["p50_ms"] = at(0.50);
  state.counters["p99_ms"] = at(0.99);
}

void BM_PolicyAct(benchmark::State& state, const std::string& head) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  auto policy = make_policy(head);
  auto obs = observation(policy->config());
  auto episode = policy->new_episode(0);
  for (int i = 0; i < 5; ++i) policy->act(obs, episode);  // warm-up
  std::vector<double> ms;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(policy->act(obs, episode));
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  report_percentiles(state, ms);
  auto report = policy->parameters();
  state.counters["params_M"] = static_cast<double>(report.total) / 1e6;
}

// Flow head: where act() spends its time. Each iteration runs one full act() and then, on the
// same observation, the two parts act() is made of: the prefix encoding (once per chunk) and the
// action expert's Euler steps; shares are of the mean act() time, and what neither covers
// (tokenizing, image resize, unnormalizing) is left as other_share.
void BM_FlowActSplit(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  auto policy = make_policy("flow");
  auto obs = observation(policy->config());
  auto* flow = dynamic_cast<vla::policy::FlowMatchingHead*>(policy->model()->head.get());
  if (flow == nullptr) {
    state.SkipWithError("the flow preset did not build a FlowMatchingHead");
    return;
  }
  auto episode = policy->new_episode(0);
  for (int i = 0; i < 5; ++i) policy->act(obs, episode);  // warm-up
  torch::NoGradGuard g;
  auto gen = at::detail::createCPUGenerator(0);
  std::vector<double> act_ms, prefix_ms, expert_ms;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(policy->act(obs, episode));
    auto t1 = std::chrono::steady_clock::now();
    auto batch = policy->make_batch({obs});
    auto t2 = std::chrono::steady_clock::now();
    auto ctx = policy->encode_prefix(batch);
    auto t3 = std::chrono::steady_clock::now();
    auto noise = torch::randn({1, flow->horizon(), flow->action_dim()}, gen, torch::kFloat);
    benchmark::DoNotOptimize(flow->integrate(ctx, noise));
    auto t4 = std::chrono::steady_clock::now();
    using ms = std::chrono::duration<double, std::milli>;
    act_ms.push_back(ms(t1 - t0).count());
    prefix_ms.push_back(ms(t3 - t2).count());
    expert_ms.push_back(ms(t4 - t3).count());
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  const double act = mean(act_ms), prefix = mean(prefix_ms), expert = mean(expert_ms);
  const double steps = static_cast<double>(policy->config().flow.steps);
  report_percentiles(state, act_ms);  // p50_ms / p99_ms of act()
  state.counters["prefix_ms"] = prefix;
  state.counters["expert_ms"] = expert;
  state.counters["step_ms"] = expert / steps;
  state.counters["prefix_share"] = prefix / act;
  state.counters["expert_share"] = expert / act;
  state.counters["other_share"] = 1.0 - (prefix + expert) / act;
}

void register_all() {
  for (const char* head : {"flow", "diffusion", "token", "json"}) {
    benchmark::RegisterBenchmark(
        (std::string("PolicyAct/") + head).c_str(),
        [h = std::string(head)](benchmark::State& s) { BM_PolicyAct(s, h); })
        ->Arg(1)
        ->Arg(2)
        ->Iterations(200)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::RegisterBenchmark("FlowActSplit", BM_FlowActSplit)
      ->Arg(1)
      ->Arg(2)
      ->Iterations(200)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
