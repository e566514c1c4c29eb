// Latency statistics for benchmarks: percentiles of a list of samples (milliseconds), and a
// steady-clock stopwatch. Header-light on purpose: no torch.
#pragma once

#include <chrono>
#include <vector>

namespace vla::bench {

struct Latency {
  double p50_ms = 0, p99_ms = 0, mean_ms = 0, min_ms = 0;
  int n = 0;
};

// Nearest-rank percentiles of `ms` (any order; empty gives zeros).
Latency summarize(std::vector<double> ms);

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
        .count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Calls fn() `warmup` times untimed, then `iters` times timed.
template <class F>
Latency time_calls(F&& fn, int iters, int warmup = 2) {
  for (int i = 0; i < warmup; ++i) fn();
  std::vector<double> ms;
  ms.reserve(static_cast<std::size_t>(iters));
  for (int i = 0; i < iters; ++i) {
    Stopwatch w;
    fn();
    ms.push_back(w.ms());
  }
  return summarize(std::move(ms));
}

}  // namespace vla::bench
