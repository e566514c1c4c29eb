// train_probe: where one training step of a built-in config goes (the step `vla bench` times as
// `training.<head>`: loss forward, backward, grad clipping, AdamW), phase by phase, for the eager
// step (before the fused training ops) and the fused one, interleaved in one process so both see
// the same load; first the loss/gradient parity of the two paths; with --profile the ops of each
// phase from the autograd profiler (self time and call count). One intra-op and one BLAS
// thread; the minimum and median over --reps steps. Both steps run with
// nn::retain_training_memory() (as `vla train` and `vla bench` do) unless
// VLA_PROBE_DEFAULT_MALLOC is set.
//
//   build/bench/train_probe [--head tabletop_flow|flow|token|diffusion|json] [--reps N]
//                           [--profile] [--top K]
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "harness/fixtures.h"
#include "harness/suite.h"
#include "vla/core/json_command.h"
#include "vla/nn/training_memory.h"
#include "vla/nn/training_ops.h"
#include "vla/train/adamw.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace prof = torch::autograd::profiler;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct OpStat {
  double self_us = 0;
  long calls = 0;
};

// Self time per op name: inclusive time minus the inclusive time of the ops nested inside.
void accumulate(const prof::thread_event_lists& lists, std::map<std::string, OpStat>& out) {
  for (const auto& events : lists) {
    struct Open {
      const prof::LegacyEvent* e;
      double child_us;
    };
    std::vector<Open> stack;
    for (const auto& e : events) {
      if (e.kind() == prof::EventKind::PushRange) {
        stack.push_back({&e, 0.0});
      } else if (e.kind() == prof::EventKind::PopRange && !stack.empty()) {
        const Open o = stack.back();
        stack.pop_back();
        const double incl = o.e->cpuElapsedUs(e);
        OpStat& s = out[o.e->name()];
        s.self_us += incl - o.child_us;
        ++s.calls;
        if (!stack.empty()) stack.back().child_us += incl;
      }
    }
  }
}

void print_top(const char* phase, const std::map<std::string, OpStat>& stats, int reps, int top) {
  std::vector<std::pair<std::string, OpStat>> v(stats.begin(), stats.end());
  std::sort(v.begin(), v.end(),
            [](const auto& a, const auto& b) { return a.second.self_us > b.second.self_us; });
  double total = 0;
  long calls = 0;
  for (const auto& [n, s] : v) {
    total += s.self_us;
    calls += s.calls;
  }
  std::printf("\n%s: %.2f ms self time per step in %ld op calls per step\n", phase,
              total / 1e3 / reps, calls / reps);
  for (int i = 0; i < top && i < static_cast<int>(v.size()); ++i) {
    std::printf("  %-44s %8.3f ms %5.1f%% %6ld calls\n", v[i].first.c_str(),
                v[i].second.self_us / 1e3 / reps, 100.0 * v[i].second.self_us / total,
                v[i].second.calls / reps);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string head = "tabletop_flow";
  int reps = 10, top = 25;
  bool profile = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--head" && i + 1 < argc) {
      head = argv[++i];
    } else if (a == "--reps" && i + 1 < argc) {
      reps = std::stoi(argv[++i]);
    } else if (a == "--top" && i + 1 < argc) {
      top = std::stoi(argv[++i]);
    } else if (a == "--profile") {
      profile = true;
    } else {
      std::fprintf(stderr, "usage: train_probe [--head H] [--reps N] [--profile] [--top K]\n");
      return 2;
    }
  }
  torch::set_num_threads(1);
  if (std::getenv("VLA_PROBE_DEFAULT_MALLOC") == nullptr) vla::nn::retain_training_memory();
  const std::string src = vla::bench::source_dir();
  const vla::bench::SuitePolicy sp =
      vla::bench::load_suite_policy(head, false, src + "/configs", src + "/models/nav_demo");
  const auto& c = sp.policy->config();
  auto p = vla::bench::make_bench_policy(c, 9);
  p->model()->train();
  const std::int64_t b = sp.batch_size;
  vla::Observation obs = vla::bench::bench_observation(c);
  std::vector<vla::Observation> observations(static_cast<std::size_t>(b), obs);
  std::vector<torch::Tensor> actions;
  std::vector<std::string> commands;
  torch::manual_seed(3);
  for (std::int64_t i = 0; i < b; ++i) {
    if (c.head == "json") {
      commands.push_back(
          vla::JsonCommand{vla::JsonCommand::Kind::kMove, 0.5, 0, false}.to_json_text());
    } else {
      actions.push_back(torch::randn({c.chunk_size, c.action_dim}));
    }
  }
  vla::policy::PolicyBatch batch = p->make_batch(observations, actions, commands);
  // Two copies of the same policy: "eager" is the step before the fused training ops (eager
  // modules, torch::optim::AdamW, torch's clip_grad_norm_), "fused" the step `vla train` runs now
  // (training_ops.h, vla::train::AdamW and clip_grad_norm on optim_kernels.h).
  auto pe = vla::bench::make_bench_policy(c, 9);
  pe->model()->train();
  std::vector<torch::Tensor> params;
  vla::train::AdamW::Named named;
  std::int64_t numel = 0;
  for (auto& t : pe->model()->parameters())
    if (t.requires_grad()) params.push_back(t);
  for (auto& item : p->model()->named_parameters()) {
    if (!item.value().requires_grad()) continue;
    named.emplace_back(item.key(), item.value());
    numel += item.value().numel();
  }
  std::printf("%s: batch %lld, %zu parameter tensors, %lld values\n", sp.source.c_str(),
              static_cast<long long>(b), named.size(), static_cast<long long>(numel));

  // Parity on the step's first loss and gradients: the same draws (seed) through both paths.
  {
    auto grads = [&](bool fused) {
      vla::nn::set_fused_training(fused);
      for (auto& [n, t] : named) t.mutable_grad().reset();
      torch::manual_seed(11);
      torch::Tensor l = p->loss(batch);
      l.backward();
      std::vector<torch::Tensor> g{l.detach().reshape({1})};
      for (auto& [n, t] : named) g.push_back(t.grad().defined() ? t.grad().clone() : t * 0);
      return g;
    };
    const auto ge = grads(false), gf = grads(true);
    double loss_diff = (ge[0] - gf[0]).abs().item<double>(), grad_diff = 0, grad_max = 0;
    for (std::size_t i = 1; i < ge.size(); ++i) {
      grad_diff = std::max(grad_diff, (ge[i] - gf[i]).abs().max().item<double>());
      grad_max = std::max(grad_max, ge[i].abs().max().item<double>());
    }
    std::printf("parity: loss %.7f vs %.7f (diff %.2e), gradients max diff %.2e (max |g| %.2e)\n",
                ge[0].item<double>(), gf[0].item<double>(), loss_diff, grad_diff, grad_max);
  }

  torch::optim::AdamW opt(params, torch::optim::AdamWOptions(1e-4).weight_decay(0.01));
  vla::train::AdamW fopt(named, vla::train::AdamW::Options{0.9, 0.999, 1e-8, 0.01});
  const char* names[] = {"zero_grad", "forward (loss)", "backward", "clip", "optimizer"};
  torch::Tensor loss;
  std::vector<std::function<void()>> eager, fused;
  eager.emplace_back([&] {
    vla::nn::set_fused_training(false);
    opt.zero_grad();
  });
  eager.emplace_back([&] { loss = pe->loss(batch); });
  eager.emplace_back([&] { loss.backward(); });
  eager.emplace_back([&] { torch::nn::utils::clip_grad_norm_(params, 1.0); });
  eager.emplace_back([&] { opt.step(); });
  fused.emplace_back([&] {
    vla::nn::set_fused_training(true);
    fopt.zero_grad();
  });
  fused.emplace_back([&] { loss = p->loss(batch); });
  fused.emplace_back([&] { loss.backward(); });
  fused.emplace_back([&] { vla::train::clip_grad_norm(named, 1.0); });
  fused.emplace_back([&] { fopt.step(1e-4); });
  for (int w = 0; w < 2; ++w) {
    for (auto& f : eager) f();
    for (auto& f : fused) f();
  }
  // Interleaved: every repetition runs one eager and one fused step, so both see the same load.
  std::vector<std::vector<double>> me(eager.size()), mf(fused.size());
  for (int r = 0; r < reps; ++r) {
    for (auto* mode : {&eager, &fused}) {
      auto& ms = mode == &eager ? me : mf;
      for (std::size_t k = 0; k < mode->size(); ++k) {
        const auto t0 = Clock::now();
        (*mode)[k]();
        ms[k].push_back(ms_since(t0));
      }
    }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto minimum = [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
  double te = 0, tf = 0, te_min = 0, tf_min = 0;
  std::printf("  %-16s %21s %21s  %s\n", "phase", "eager min / median", "fused min / median",
              "fused/eager (median)");
  for (std::size_t k = 0; k < eager.size(); ++k) {
    const double e = median(me[k]), f = median(mf[k]);
    te += e;
    tf += f;
    te_min += minimum(me[k]);
    tf_min += minimum(mf[k]);
    std::printf("  %-16s %9.2f / %9.2f ms %9.2f / %9.2f ms  %.2f\n", names[k], minimum(me[k]), e,
                minimum(mf[k]), f, f / e);
  }
  std::printf("  %-16s %9.2f / %9.2f ms %9.2f / %9.2f ms  %.2f  (%.1f vs %.1f samples/s)\n", "step",
              te_min, te, tf_min, tf, tf / te, static_cast<double>(b) * 1e3 / te,
              static_cast<double>(b) * 1e3 / tf);
  if (profile) {
    for (auto* mode : {&eager, &fused}) {
      std::printf("\n==== %s step ====\n", mode == &eager ? "eager" : "fused");
      for (std::size_t k = 0; k < mode->size(); ++k) {
        std::map<std::string, OpStat> stats;
        for (int r = 0; r < reps; ++r) {
          for (std::size_t j = 0; j < mode->size(); ++j) {
            if (j != k) {
              (*mode)[j]();
              continue;
            }
            prof::enableProfilerLegacy(
                torch::profiler::impl::ProfilerConfig(torch::profiler::impl::ProfilerState::CPU));
            (*mode)[j]();
            accumulate(prof::disableProfilerLegacy(), stats);
          }
        }
        print_top(names[k], stats, reps, top);
      }
    }
  }
  return 0;
}
