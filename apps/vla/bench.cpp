// `vla bench [--quick] [--json FILE]`: one run that measures what docs/performance.md reports —
// sgemm peak, Policy::act latency per head (prefix vs per-step split, achieved GFLOP/s against
// that peak), KV-cached vs recomputing decoding, training-step throughput, simulator steps/s,
// thread settings — and runs the PyTorch-eager reference side by side (parity first, then the
// same timings at the same thread count). Every comparison carries a `ratio`.
// --quick uses tiny random-weight configs and a few iterations (CI); the default uses the
// built-in configs (configs/nav_*.yaml; the flow policy is models/nav_demo when present).
// The policy half lives in bench/harness/suite.h. Exit 1 if the reference disagrees with
// libvla (parity failure).
// --family smolvla|qwen2vl runs only the published-size family benchmark instead
// (bench/harness/family_bench.h; opt-in: it writes a multi-GB checkpoint on first use).
#include <torch/torch.h>

#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "commands.h"
#include "harness/family_bench.h"
#include "harness/fixtures.h"
#include "harness/stats.h"
#include "harness/suite.h"
#include "vla/core/blas_info.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/sim/registry.h"
#include "vla/sim/rl_task.h"
#include "vla/sim/world.h"

namespace vla::app {
namespace {

using bench::Stopwatch;
using nlohmann::json;

struct BenchOptions {
  bool quick = false;
  std::string json_path;
  int threads = 1;
  std::string configs = bench::source_dir() + "/configs";
  std::string demo = bench::source_dir() + "/models/nav_demo";
  bool no_python = false;
  int iters = 0;           // 0 = 5 (quick) or 50
  std::string family;      // --family: the published-size family benchmark alone
  std::string family_dir;  // its checkpoint cache (default /tmp/vla_family_<family>)
  std::vector<std::string> family_dtypes = {"fp32", "bf16", "int8"};
  bool threads_given = false;
  int family_torch_threads = 0;
};

int run_family(const BenchOptions& o) {
  bench::FamilyBenchOptions fo;
  fo.family = o.family;
  fo.dir = o.family_dir;
  fo.dtypes = o.family_dtypes;
  fo.threads = o.threads_given ? o.threads : 2;  // the targets are on 2 cores
  fo.torch_threads = o.family_torch_threads;
  fo.iters = o.iters > 0 ? o.iters : 3;
  fo.python = !o.no_python;
  const json j = bench::run_family_bench(fo);
  bench::print_family_table(j);
  if (!o.json_path.empty()) write_file_atomic(o.json_path, j.dump(2) + "\n");
  return 0;
}

double safe_ratio(double a, double b) {
  return b > 0 ? a / b : 0.0;
}

// One world's steps/s with rendering (its default options) and without (EnvOptions::render),
// holding the robot in place (World::hold_action) in the world's first interface.
struct SimCase {
  std::unique_ptr<sim::Env> rendered, plain;
  sim::TaskSpec task;
  sim::Action hold;
};

SimCase sim_case(const std::string& name) {
  const sim::World& world = sim::find_world(name);
  SimCase c;
  c.task.max_steps = 1 << 30;
  c.task.target = world.default_target();
  sim::EnvOptions plain;
  plain.render = false;
  c.plain = world.make_env(plain);
  c.rendered = world.make_env(sim::EnvOptions{});
  // The first interface this env can run without more input (loco's first needs a trained
  // controller file; its joint interface runs as is).
  const auto& spaces = world.features().actions;
  for (std::size_t k = 0; k < spaces.size(); ++k) {
    c.task.action_interface = spaces[k].interface;
    try {
      c.plain->reset(1, c.task);
      break;
    } catch (const Error& e) {
      if (e.category() != ErrorCategory::kUnsupported || k + 1 == spaces.size()) throw;
    }
  }
  c.hold = sim::Action::vector(world.hold_action(*c.plain));
  return c;
}

json bench_sim(bool quick) {
  json out = json::object();
  const int render_steps = quick ? 5 : 50, plain_steps = quick ? 20 : 300;
  for (const auto& world : sim::world_names()) {
    try {
      SimCase c = sim_case(world);
      auto rate = [&](sim::Env& env, int n) {
        env.reset(1, c.task);
        Stopwatch w;
        int rejected = 0;
        for (int i = 0; i < n; ++i) {
          auto r = env.step(c.hold);
          rejected += r.rejected ? 1 : 0;
          if (r.done) env.reset(static_cast<std::uint64_t>(i + 2), c.task);
        }
        return std::make_pair(n * 1e3 / w.ms(), rejected);
      };
      json w;
      const auto [render, rejected] = rate(*c.rendered, render_steps);
      w["render_steps_per_s"] = render;
      w["rejected_steps"] = rejected;
      w["control_hz"] = c.rendered->control_hz();
      w["no_render_steps_per_s"] = rate(*c.plain, plain_steps).first;
      w["ratio"] = safe_ratio(w["no_render_steps_per_s"].get<double>(), render);
      out[world] = w;
    } catch (const Error& e) {
      // A world that cannot run here is reported, not fatal.
      out[world] = {
          {"error", e.what()}, {"render_steps_per_s", nullptr}, {"no_render_steps_per_s", nullptr}};
    }
  }
  return out;
}

// Reinforcement-learning tasks (loco's controller training): control steps per second over a
// batch of environments, on one thread and on two, side by side.
json bench_rl(bool quick) {
  json out = json::object();
  const int envs = quick ? 8 : 64, steps = quick ? 5 : 50;
  for (const auto& name : sim::world_names()) {
    const sim::World& world = sim::find_world(name);
    for (const auto& task_name : world.rl_tasks()) {
      json t;
      for (int threads : {1, 2}) {
        sim::RlOptions options;
        options.num_envs = envs;
        options.threads = threads;
        auto task = world.make_rl_task(task_name, options);
        task->reset(1);
        const std::vector<float> zero(static_cast<std::size_t>(envs) * task->spec().action_dim,
                                      0.0f);
        sim::RlStepResult r;
        task->step(zero, r);  // first-touch allocations out of the timing
        Stopwatch w;
        for (int i = 0; i < steps; ++i) task->step(zero, r);
        t["env_steps_per_s_threads_" + std::to_string(threads)] = envs * steps * 1e3 / w.ms();
      }
      t["envs"] = envs;
      t["ratio"] = safe_ratio(t["env_steps_per_s_threads_2"].get<double>(),
                              t["env_steps_per_s_threads_1"].get<double>());
      out[name + "/" + task_name] = t;
    }
  }
  return out;
}

void print_table(const json& j) {
  std::printf("%-34s %12s %12s %12s\n", "measurement", "value", "reference", "ratio");
  auto row = [](const std::string& name, const json& v, const json& ref, const json& ratio) {
    const std::string value = v.is_number() ? std::to_string(v.get<double>()).substr(0, 10) : "-";
    std::printf("%-34s %12s %12s %12s\n", name.c_str(), value.c_str(),
                ref.is_number() ? std::to_string(ref.get<double>()).substr(0, 10).c_str() : "",
                ratio.is_number() ? std::to_string(ratio.get<double>()).substr(0, 6).c_str() : "");
  };
  row("sgemm peak GFLOP/s", j["sgemm"]["gflops"], nullptr, nullptr);
  for (auto it = j["policies"].begin(); it != j["policies"].end(); ++it) {
    const auto& p = it.value();
    const std::string h = it.key();
    const json& py = j["python"].contains(h) ? j["python"][h] : json();
    row(h + " act p50 ms", p["act"]["p50_ms"], py.is_null() ? json() : py["python_act_p50_ms"],
        py.is_null() ? json() : py["ratio"]);
    row(h + " act p99 ms", p["act"]["p99_ms"], nullptr, nullptr);
    row(h + " prefix p50 ms", p["prefix"]["p50_ms"],
        py.is_null() ? json() : py["python_prefix_p50_ms"],
        py.is_null() ? json() : py["prefix_ratio"]);
    row(h + " per-step ms", p["step_ms"], nullptr, nullptr);
    row(h + " prefill GFLOP/s", p["gflops"]["prefill"], nullptr,
        p["gflops"]["prefill_peak_fraction"]);
    row(h + " backbone GFLOP/s", p["gflops"]["backbone"], nullptr,
        p["gflops"]["backbone_peak_fraction"]);
    if (p["gflops"].contains("expert"))
      row(h + " expert GFLOP/s", p["gflops"]["expert"], nullptr,
          p["gflops"]["expert_peak_fraction"]);
    if (p.contains("realtime"))
      row(h + " 50 Hz chunk margin x", p["realtime"]["margin"], nullptr, nullptr);
  }
  for (auto it = j["decoding"].begin(); it != j["decoding"].end(); ++it)
    row(it.key() + " decode cached ms", it.value()["cached_ms"], it.value()["recompute_ms"],
        it.value()["ratio"]);
  for (auto it = j["training"].begin(); it != j["training"].end(); ++it)
    row(it.key() + " train samples/s", it.value()["samples_per_s"],
        it.value().value("python_samples_per_s", json()), it.value().value("ratio", json()));
  for (auto it = j["sim"].begin(); it != j["sim"].end(); ++it)
    row(it.key() + " sim steps/s render", it.value()["render_steps_per_s"],
        it.value()["no_render_steps_per_s"], it.value().value("ratio", json()));
  for (auto it = j["rl"].begin(); it != j["rl"].end(); ++it)
    row(it.key() + " RL env steps/s, 2 thr", it.value()["env_steps_per_s_threads_2"],
        it.value()["env_steps_per_s_threads_1"], it.value()["ratio"]);
  if (j.contains("audio_cost")) {
    row("audio: act p50 with / without", j["audio_cost"]["act_p50_ratio"], nullptr, nullptr);
    row("audio: train samples/s with / w/o", j["audio_cost"]["train_samples_per_s_ratio"], nullptr,
        nullptr);
    if (j["audio_cost"].contains("train_first_epoch_ratio"))
      row("audio: train, 1st epoch, with / w/o", j["audio_cost"]["train_first_epoch_ratio"],
          nullptr, nullptr);
  }
  if (j["python"].contains("skipped"))
    std::printf("Python reference skipped: %s\n",
                j["python"]["skipped"].get<std::string>().c_str());
}

int run_bench(const BenchOptions& o) {
  if (!o.family.empty()) return run_family(o);
  torch::set_num_threads(o.threads);
  bench::SuiteOptions so;
  so.quick = o.quick;
  so.threads = o.threads;
  so.iters = o.iters > 0 ? o.iters : (o.quick ? 5 : 50);
  so.python = !o.no_python;
  json j;
  j["quick"] = o.quick;
  j["threads"] = o.threads;
  j["torch_version"] = TORCH_VERSION;
  j["blas"] = detect_blas().name;
  std::map<std::string, bench::SuitePolicy> policies;
  for (const char* head :
       {"flow", "diffusion", "token", "json", "tabletop_flow", "bell_audio", "bell_deaf"})
    policies.emplace(head, bench::load_suite_policy(head, o.quick, o.configs, o.demo));
  bench::run_policy_suite(policies, so, j);
  j["sim"] = bench_sim(o.quick);
  j["rl"] = bench_rl(o.quick);
  print_table(j);
  if (!o.json_path.empty()) write_file_atomic(o.json_path, j.dump(2) + "\n");
  if (!j["parity_ok"].get<bool>()) {
    throw Error(ErrorCategory::kInternal,
                "the Python reference disagrees with libvla beyond 1e-4 (see python.*.parity_*)");
  }
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Measure act latency, decoding, training, sim speed vs a PyTorch reference");
  cmd->add_flag("--quick", o->quick, "tiny configs, few iterations (CI; well under a minute)");
  cmd->add_option("--json", o->json_path, "also write the results as JSON to this file");
  auto* threads =
      cmd->add_option("--threads", o->threads,
                      "torch intra-op threads (the reference uses the same; --family: default 2)")
          ->check(CLI::Range(1, 256));
  cmd->add_option("--iters", o->iters, "timed calls per measurement (default 5 quick, 50 full)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--configs", o->configs, "directory of the built-in configs (nav_*.yaml)");
  cmd->add_option("--demo", o->demo, "trained flow checkpoint used for the flow head");
  cmd->add_flag("--no-python", o->no_python, "skip the PyTorch-eager reference");
  cmd->add_option("--family", o->family,
                  "only the published-size family benchmark: smolvla | qwen2vl (opt-in, heavy)")
      ->check(CLI::IsMember({"smolvla", "qwen2vl"}));
  cmd->add_option("--family-dir", o->family_dir,
                  "checkpoint cache for --family (written once; default /tmp/vla_family_<name>)");
  cmd->add_option("--family-dtypes", o->family_dtypes,
                  "kernel settings for --family, in order (fp32 bf16 int8; also off)")
      ->delimiter(',');
  cmd->add_option("--family-torch-threads", o->family_torch_threads,
                  "--family: torch's intra-op threads apart from the kernels' (default: --threads)")
      ->check(CLI::Range(1, 256));
  cmd->callback([o, threads] {
    o->threads_given = threads->count() > 0;
    run_bench(*o);
  });
}

}  // namespace vla::app
