// ChunkScheduler: sequence ordering, zero-order hold timing, and the blending math against
// hand-computed values.
#include "vla/runtime/chunk_scheduler.h"

#include <gtest/gtest.h>

#include <cmath>

#include "vla/core/error.h"

namespace vla::runtime {
namespace {

Chunk constant_chunk(std::uint64_t seq, double start, double value, int h = 4, double dt = 0.1) {
  return Chunk{seq, start, dt, std::vector<std::vector<double>>(h, {value})};
}

SchedulerConfig blend(const std::string& mode) {
  SchedulerConfig c;
  c.blend = mode;
  return c;
}

TEST(ChunkScheduler, DiscardsRepliesOlderThanTheCurrentSequence) {
  ChunkScheduler s(blend("none"));
  EXPECT_EQ(s.offer(constant_chunk(5, 0.0, 1.0), 0.0), OfferResult::kAccepted);
  EXPECT_EQ(s.offer(constant_chunk(3, 0.0, 9.0), 0.01), OfferResult::kDiscardedOld);
  EXPECT_EQ(s.offer(constant_chunk(5, 0.0, 9.0), 0.02), OfferResult::kDiscardedOld);
  EXPECT_EQ(s.discarded(), 2);
  EXPECT_EQ(s.current_sequence(), 5u);
  EXPECT_DOUBLE_EQ((*s.action_at(0.05))[0], 1.0);  // the late replies never became current
  EXPECT_EQ(s.offer(constant_chunk(6, 0.0, 2.0), 0.03), OfferResult::kAccepted);
  EXPECT_DOUBLE_EQ((*s.action_at(0.05))[0], 2.0);
  s.clear();
  EXPECT_TRUE(s.is_stale(6));  // the order survives a new episode
}

TEST(ChunkScheduler, RowsAreHeldForTheirIntervalAndLateRowsSkipped) {
  ChunkScheduler s(blend("none"));
  s.offer(Chunk{1, 1.0, 0.1, {{0.0}, {1.0}, {2.0}}}, 1.25);  // arrives 0.25 s late
  EXPECT_DOUBLE_EQ((*s.action_at(1.25))[0], 2.0);            // rows 0 and 1 are in the past
  EXPECT_DOUBLE_EQ((*s.action_at(1.0))[0], 0.0);
  EXPECT_DOUBLE_EQ((*s.action_at(1.1))[0], 1.0);  // a boundary belongs to the next row
  EXPECT_FALSE(s.action_at(1.3).has_value());
  EXPECT_FALSE(s.action_at(0.9).has_value());
}

TEST(ChunkScheduler, ReportsWhatRemains) {
  ChunkScheduler s;
  EXPECT_EQ(s.remaining_actions(0.0), 0);
  s.offer(constant_chunk(1, 2.0, 0.0, 10), 2.0);
  EXPECT_NEAR(s.remaining_s(2.35), 0.65, 1e-12);
  EXPECT_EQ(s.remaining_actions(2.35), 7);  // rows 3..9
  EXPECT_EQ(s.remaining_actions(1.0), 10);
  EXPECT_EQ(s.remaining_actions(3.5), 0);
  EXPECT_DOUBLE_EQ(s.remaining_s(3.5), 0.0);
}

TEST(ChunkScheduler, TemporalEnsemblingUsesExponentialWeightsOldestFirst) {
  SchedulerConfig c = blend("ensemble");
  c.ensemble_m = std::log(2.0);  // weights 1, 1/2, 1/4 for the oldest, middle, newest
  ChunkScheduler s(c);
  s.offer(constant_chunk(1, 0.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ((*s.action_at(0.05))[0], 1.0);
  s.offer(constant_chunk(2, 0.1, 3.0), 0.1);
  // (1·1 + 0.5·3) / 1.5
  EXPECT_NEAR((*s.action_at(0.15))[0], 2.5 / 1.5, 1e-12);
  s.offer(constant_chunk(3, 0.2, 5.0), 0.2);
  // (1·1 + 0.5·3 + 0.25·5) / 1.75 = 15/7
  EXPECT_NEAR((*s.action_at(0.25))[0], 15.0 / 7.0, 1e-12);
  // Chunk 1 ends at 0.4: from then only chunks 2 and 3, re-weighted 1 and 1/2.
  EXPECT_NEAR((*s.action_at(0.45))[0], (3.0 + 0.5 * 5.0) / 1.5, 1e-12);
  // m = 0 is a plain mean.
  c.ensemble_m = 0.0;
  ChunkScheduler mean(c);
  mean.offer(constant_chunk(1, 0.0, 1.0), 0.0);
  mean.offer(constant_chunk(2, 0.0, 2.0), 0.0);
  EXPECT_NEAR((*mean.action_at(0.1))[0], 1.5, 1e-12);
}

TEST(ChunkScheduler, CrossFadeIsLinearOverItsWindow) {
  SchedulerConfig c = blend("crossfade");
  c.crossfade_s = 0.1;
  ChunkScheduler s(c);
  s.offer(Chunk{1, 0.0, 0.1, std::vector<std::vector<double>>(8, {0.0, 4.0})}, 0.0);
  s.offer(Chunk{2, 0.15, 0.1, std::vector<std::vector<double>>(8, {10.0, 0.0})}, 0.2);
  auto at = [&](double t) { return *s.action_at(t); };
  EXPECT_NEAR(at(0.2)[0], 0.0, 1e-12);    // α = 0
  EXPECT_NEAR(at(0.225)[0], 2.5, 1e-12);  // α = 0.25
  EXPECT_NEAR(at(0.225)[1], 3.0, 1e-12);
  EXPECT_NEAR(at(0.25)[0], 5.0, 1e-12);  // α = 0.5
  EXPECT_NEAR(at(0.3)[0], 10.0, 1e-12);  // α = 1
  EXPECT_NEAR(at(0.75)[0], 10.0, 1e-12);
  // After the old chunk ends (0.8) the new one runs alone.
  EXPECT_NEAR(at(0.85)[0], 10.0, 1e-12);
}

TEST(ChunkScheduler, RejectsMalformedChunks) {
  ChunkScheduler s;
  EXPECT_EQ(s.offer(Chunk{1, 0.0, 0.1, {}}, 0.0), OfferResult::kRejectedShape);
  EXPECT_EQ(s.offer(Chunk{2, 0.0, 0.0, {{1.0}}}, 0.0), OfferResult::kRejectedShape);
  EXPECT_EQ(s.offer(Chunk{3, 0.0, 0.1, {{1.0}, {1.0, 2.0}}}, 0.0), OfferResult::kRejectedShape);
  EXPECT_EQ(s.offer(Chunk{4, 0.0, 0.1, {{1.0, 2.0}}}, 0.0), OfferResult::kAccepted);
  EXPECT_EQ(s.offer(Chunk{5, 0.0, 0.1, {{1.0}}}, 0.0), OfferResult::kRejectedShape);  // width
  SchedulerConfig bad;
  bad.blend = "average";
  EXPECT_THROW(ChunkScheduler{bad}, Error);
}

}  // namespace
}  // namespace vla::runtime
