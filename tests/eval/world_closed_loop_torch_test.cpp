// Closed-loop evaluation is world-agnostic: the tabletop arm's and the test-only probe world's
// scripted experts run through the same plan and success rule as nav's, by world name alone.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/eval/closed_loop.h"
#include "vla/eval/report.h"

namespace vla::eval {
namespace {

TEST(WorldClosedLoop, TabletopExpertSucceedsInJointPositions) {
  ClosedLoopConfig cfg;
  cfg.world = "tabletop";
  cfg.targets = {"pick_place"};
  cfg.episodes_per_target = 1;
  cfg.image_width = cfg.image_height = 32;
  cfg.gif_episodes = 0;
  const ClosedLoopResult r = run_closed_loop_expert("joint_position", cfg);
  ASSERT_EQ(r.episodes.size(), 1u);
  EXPECT_EQ(r.interface, "joint_position");
  EXPECT_EQ(r.config.world, "tabletop");
  EXPECT_TRUE(r.episodes[0].success) << "steps " << r.episodes[0].steps;
  EXPECT_EQ(r.episodes[0].room, "pick_place");
  EXPECT_EQ(r.episodes[0].rejected, 0);
  // Nav's interfaces are not the arm's.
  EXPECT_THROW(run_closed_loop_expert("twist", cfg), Error);

  // The report states the arm world's success rule, not nav's arrival radius.
  EvalRun run;
  run.policy_dir = "expert";
  run.head = "expert";
  run.closed_loop = r;
  const std::filesystem::path dir = vla::testing::fresh_dir("world_closed_loop_report");
  write_report(dir, run);
  std::ifstream in(dir / "report.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("## Closed loop (tabletop world, joint_position interface)"), std::string::npos)
      << md;
  EXPECT_NE(md.find("every step of the task done in order"), std::string::npos) << md;
  EXPECT_EQ(md.find(" m of the named target"), std::string::npos) << md;
}

TEST(WorldClosedLoop, ProbeWorldRunsThroughEvalByNameWithEveryTarget) {
  ClosedLoopConfig cfg;
  cfg.world = "probe";
  cfg.episodes_per_target = 2;
  cfg.held_out = true;
  cfg.image_width = cfg.image_height = 16;
  cfg.gif_episodes = 1;
  const ClosedLoopResult r = run_closed_loop_expert("joint_delta", cfg);
  ASSERT_EQ(r.config.targets, (std::vector<std::string>{"left", "right"}));
  ASSERT_EQ(r.episodes.size(), 8u);  // 2 targets x 2 episodes x 2 paraphrase sets
  for (const auto& e : r.episodes) {
    EXPECT_TRUE(e.success) << e.target << " seed " << e.seed;
    EXPECT_FALSE(e.truncated);
    EXPECT_LE(e.final_distance_m, 0.05);
  }
  EXPECT_FALSE(r.gif_frames.empty());  // the camera alone: the probe world draws no map
  // A budget too small to get there fails the episodes, truncated.
  cfg.max_steps = 1;
  cfg.held_out = false;
  const ClosedLoopResult short_budget = run_closed_loop_expert("joint_delta", cfg);
  int truncated = 0;
  for (const auto& e : short_budget.episodes) truncated += e.truncated && !e.success ? 1 : 0;
  EXPECT_GT(truncated, 0);
  cfg.targets = {"ball"};
  EXPECT_THROW(cfg.validate(), Error);
}

}  // namespace
}  // namespace vla::eval
