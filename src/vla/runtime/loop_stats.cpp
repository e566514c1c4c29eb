#include "vla/runtime/loop_stats.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace vla::runtime {

Percentiles percentiles(std::deque<double> samples) {
  Percentiles p;
  if (samples.empty()) return p;
  std::vector<double> v(samples.begin(), samples.end());
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    const auto n = static_cast<double>(v.size());
    const auto i = static_cast<std::size_t>(std::max(0.0, std::ceil(q * n) - 1.0));
    return v[std::min(i, v.size() - 1)];
  };
  p.p50 = rank(0.50);
  p.p99 = rank(0.99);
  p.max = v.back();
  p.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  p.count = static_cast<std::int64_t>(v.size());
  return p;
}

LoopStats::LoopStats(double target_period_s, std::size_t window)
    : target_(target_period_s), window_(std::max<std::size_t>(window, 1)) {}

void LoopStats::record_tick(double start_s) {
  std::lock_guard lock(mutex_);
  ++ticks_;
  if (have_start_) {
    periods_.push_back(start_s - last_start_);
    if (periods_.size() > window_) periods_.pop_front();
  }
  last_start_ = start_s;
  have_start_ = true;
}

void LoopStats::record_overrun() {
  std::lock_guard lock(mutex_);
  ++overruns_;
}

void LoopStats::record_latency(double seconds) {
  std::lock_guard lock(mutex_);
  latencies_.push_back(seconds);
  if (latencies_.size() > window_) latencies_.pop_front();
}

void LoopStats::reset() {
  std::lock_guard lock(mutex_);
  periods_.clear();
  latencies_.clear();
  have_start_ = false;
  ticks_ = overruns_ = 0;
}

LoopStatsSnapshot LoopStats::snapshot() const {
  std::deque<double> periods, latencies;
  LoopStatsSnapshot s;
  {
    std::lock_guard lock(mutex_);
    periods = periods_;
    latencies = latencies_;
    s.ticks = ticks_;
    s.overruns = overruns_;
  }
  s.target_period_s = target_;
  std::deque<double> jitter;
  for (double p : periods) jitter.push_back(std::abs(p - target_));
  s.period_s = percentiles(periods);
  s.jitter_s = percentiles(std::move(jitter));
  s.latency_s = percentiles(std::move(latencies));
  s.rate_hz = s.period_s.mean > 0 ? 1.0 / s.period_s.mean : 0.0;
  return s;
}

}  // namespace vla::runtime
