// LoopStats: timing of a fixed-rate loop — period jitter (|period - target|) percentiles, the
// overrun count (a tick whose work ran past its deadline) and latency percentiles (e.g.
// observation-to-action). Keeps the last `window` samples of each. Thread-safe: the control
// thread records while status readers take snapshots.
#pragma once

#include <cstdint>
#include <deque>
#include <mutex>

namespace vla::runtime {

struct Percentiles {
  double p50 = 0.0, p99 = 0.0, max = 0.0, mean = 0.0;
  std::int64_t count = 0;  // samples in the window
};
// Nearest-rank percentiles of `samples` (empty → zeros).
Percentiles percentiles(std::deque<double> samples);

struct LoopStatsSnapshot {
  double target_period_s = 0.0;
  std::int64_t ticks = 0;
  std::int64_t overruns = 0;
  Percentiles period_s;   // measured tick-to-tick period
  Percentiles jitter_s;   // |period - target|
  Percentiles latency_s;  // record_latency() samples
  double rate_hz = 0.0;   // 1 / mean period
};

class LoopStats {
 public:
  explicit LoopStats(double target_period_s, std::size_t window = 4096);

  // A tick started at `start_s`; the previous start gives the period.
  void record_tick(double start_s);
  // The tick's work ended after its deadline.
  void record_overrun();
  void record_latency(double seconds);
  void reset();

  LoopStatsSnapshot snapshot() const;

 private:
  double target_;
  std::size_t window_;
  mutable std::mutex mutex_;
  std::deque<double> periods_, latencies_;
  double last_start_ = 0.0;
  bool have_start_ = false;
  std::int64_t ticks_ = 0, overruns_ = 0;
};

}  // namespace vla::runtime
