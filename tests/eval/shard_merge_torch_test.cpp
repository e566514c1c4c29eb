// Closed-loop evaluation in shards (`vla eval --workers N`): the shards of a plan, written to
// disk and merged, are the serial run — the same episodes in the same order, the same groups and
// the same GIF frames — and shards that do not cover the plan are refused.
#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/eval/report.h"
#include "vla/eval/shard_merge.h"

namespace vla::eval {
namespace {

ClosedLoopConfig small_shard_config() {
  ClosedLoopConfig c;
  c.world = "nav";
  c.episodes_per_target = 2;
  c.held_out = true;
  c.image_width = c.image_height = 24;
  c.gif_episodes = 3;
  c.max_steps = 6;  // a few commands: some episodes end unfinished, so outcomes differ
  return c;
}

ClosedLoopResult sharded(const ClosedLoopConfig& c, int k, int n) {
  ClosedLoopConfig s = c;
  s.shard = {k, n};
  return run_closed_loop_expert("json", s);
}

TEST(ShardMerge, ThreeShardsThroughDiskEqualTheSerialRun) {
  const ClosedLoopConfig c = small_shard_config();
  const ClosedLoopResult serial = run_closed_loop_expert("json", c);
  ASSERT_EQ(serial.episodes.size(), 12u);  // 3 targets x 2 x 2 paraphrase sets

  const auto dir = vla::testing::fresh_dir("shard_merge");
  std::vector<ClosedLoopResult> parts;
  for (int k = 0; k < 3; ++k) {
    const ClosedLoopResult part = sharded(c, k, 3);
    EXPECT_EQ(part.episodes.size(), 4u) << "shard " << k;
    write_shard(dir, k, part);
    parts.push_back(read_shard(dir, k));
  }
  const ClosedLoopResult merged = merge_shards(c, std::move(parts));

  EvalRun a, b;
  a.closed_loop = serial;
  b.closed_loop = merged;
  EXPECT_EQ(results_json(a), results_json(b));  // episodes, groups, config: all of it
  ASSERT_EQ(merged.gif_frames.size(), serial.gif_frames.size());
  ASSERT_FALSE(merged.gif_frames.empty());
  for (std::size_t i = 0; i < serial.gif_frames.size(); ++i) {
    EXPECT_EQ(merged.gif_frames[i].pixels, serial.gif_frames[i].pixels) << "frame " << i;
  }
  EXPECT_EQ(merged.gif_frame_episode, serial.gif_frame_episode);
}

TEST(ShardMerge, ShardsThatDoNotCoverThePlanAreRefused) {
  const ClosedLoopConfig c = small_shard_config();
  std::vector<ClosedLoopResult> missing{sharded(c, 0, 2)};  // shard 1 of 2 absent
  EXPECT_THROW(merge_shards(c, missing), Error);
  const ClosedLoopResult zero = sharded(c, 0, 2);
  EXPECT_THROW(merge_shards(c, {zero, zero}), Error);  // episode 0 twice

  ClosedLoopConfig bad = c;
  bad.shard = {2, 2};
  EXPECT_THROW(bad.validate(), Error);
}

TEST(ShardMerge, AShardFileMissingAFieldIsABadConfigNamingIt) {
  nlohmann::json j = shard_json(sharded(small_shard_config(), 1, 3));
  j.erase("episode_index");
  try {
    shard_from_json(j);
    FAIL() << "expected vla::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("episode_index"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vla::eval
