// LoopStats: nearest-rank percentiles and jitter from injected tick times.
#include "vla/runtime/loop_stats.h"

#include <gtest/gtest.h>

namespace vla::runtime {
namespace {

TEST(LoopStats, PercentilesAreNearestRank) {
  std::deque<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  const Percentiles p = percentiles(v);
  EXPECT_DOUBLE_EQ(p.p50, 50.0);
  EXPECT_DOUBLE_EQ(p.p99, 99.0);
  EXPECT_DOUBLE_EQ(p.max, 100.0);
  EXPECT_DOUBLE_EQ(p.mean, 50.5);
  EXPECT_EQ(p.count, 100);
  EXPECT_EQ(percentiles({}).count, 0);
}

TEST(LoopStats, JitterIsTheDistanceFromTheTargetPeriod) {
  LoopStats s(0.02);
  for (double t : {0.0, 0.02, 0.05, 0.07, 0.09}) s.record_tick(t);
  s.record_overrun();
  s.record_latency(0.004);
  s.record_latency(0.006);
  const LoopStatsSnapshot snap = s.snapshot();
  EXPECT_EQ(snap.ticks, 5);
  EXPECT_EQ(snap.overruns, 1);
  EXPECT_EQ(snap.period_s.count, 4);
  EXPECT_NEAR(snap.period_s.max, 0.03, 1e-12);
  EXPECT_NEAR(snap.jitter_s.max, 0.01, 1e-12);
  EXPECT_NEAR(snap.jitter_s.p50, 0.0, 1e-12);
  EXPECT_NEAR(snap.rate_hz, 1.0 / 0.0225, 1e-9);
  EXPECT_NEAR(snap.latency_s.max, 0.006, 1e-12);
  s.reset();
  EXPECT_EQ(s.snapshot().ticks, 0);
}

TEST(LoopStats, KeepsOnlyTheWindow) {
  LoopStats s(1.0, 3);
  for (int i = 0; i < 10; ++i) s.record_latency(i);
  const Percentiles p = s.snapshot().latency_s;
  EXPECT_EQ(p.count, 3);
  EXPECT_DOUBLE_EQ(p.max, 9.0);
  EXPECT_DOUBLE_EQ(p.mean, 8.0);
}

}  // namespace
}  // namespace vla::runtime
