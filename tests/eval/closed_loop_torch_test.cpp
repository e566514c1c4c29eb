// Closed-loop evaluation with tiny untrained policies: episodes run on both action interfaces,
// the layout/paraphrase plan is as documented, and the report files are written with content.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.h"
#include "tests/support/tiny_policy.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/rng.h"
#include "vla/eval/closed_loop.h"
#include "vla/eval/report.h"

namespace vla::eval {
namespace {

namespace fs = std::filesystem;

using testing::fresh_dir;

ClosedLoopConfig small_config() {
  ClosedLoopConfig c;
  c.episodes_per_target = 1;
  c.max_steps = 3;
  c.image_width = 32;
  c.image_height = 32;
  c.gif_episodes = 1;
  return c;
}

TEST(ClosedLoop, ThreeJsonEpisodesWriteTheReport) {
  auto policy = testing::tiny_policy("json");
  const ClosedLoopConfig cfg = small_config();
  int calls = 0;
  ClosedLoopResult r =
      run_closed_loop(*policy, cfg, [&](int done, int total, const EpisodeResult&) {
        ++calls;
        EXPECT_EQ(done, calls);
        EXPECT_EQ(total, 3);
      });
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(r.interface, "json");
  EXPECT_EQ(r.config.world, "nav");  // the registry's first
  ASSERT_EQ(r.config.targets, (std::vector<std::string>{"ball", "medkit", "trash_bin"}));
  ASSERT_EQ(r.episodes.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const EpisodeResult& e = r.episodes[i];
    EXPECT_EQ(e.target, r.config.targets[i]);  // the world's targets, in order
    EXPECT_GE(e.steps, 1);
    EXPECT_LE(e.steps, 3);
    EXPECT_FALSE(e.instruction.empty());
    EXPECT_EQ(e.layout, "seen");  // episode 0 of each target, layouts = both
    EXPECT_EQ(e.paraphrases, "train");
    EXPECT_FALSE(e.room.empty());
    // Seen layout j = 0 of target t reuses the recorder's episode t.
    EXPECT_EQ(e.seed, mix_seed(cfg.train_seed, i));
    if (!e.success) {
      EXPECT_TRUE(e.truncated || e.stopped);
    }
  }
  ASSERT_FALSE(r.groups.empty());
  EXPECT_EQ(r.groups[0].paraphrases, "all");
  EXPECT_EQ(r.groups[0].episodes, 3);
  EXPECT_FALSE(r.gif_frames.empty());

  const fs::path dir = fresh_dir("closed_loop_report");
  EvalRun run;
  run.policy_dir = "tiny";
  run.head = "json";
  run.closed_loop = r;
  const auto files = write_report(dir, run);
  EXPECT_EQ(files.front(), dir / "results.json");
  for (const char* f :
       {"results.json", "report.md", "report.html", "closed_loop_steps.png", "episodes.gif"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  const nlohmann::json j = nlohmann::json::parse(read_file(dir / "results.json"));
  EXPECT_EQ(j["format"], "libvla-eval");
  EXPECT_EQ(j["closed_loop"]["interface"], "json");
  EXPECT_EQ(j["closed_loop"]["episodes"].size(), 3u);
  EXPECT_EQ(j["closed_loop"]["groups"][0]["episodes"], 3);
  EXPECT_EQ(j["closed_loop"]["config"]["max_steps"], 3);
  EXPECT_EQ(j["closed_loop"]["config"]["arrival"]["radius_m"], 0.6);
  const auto& ci = j["closed_loop"]["groups"][0]["success_ci95"];
  EXPECT_LE(ci[0].get<double>(), ci[1].get<double>());
  const std::string md = read_file(dir / "report.md");
  EXPECT_NE(md.find("## Closed loop (nav world, json interface)"), std::string::npos) << md;
  EXPECT_NE(md.find("success = stopped within 0.6 m of the named target"), std::string::npos)
      << "the rule is the world's, with the run's tolerance\n"
      << md;
  EXPECT_NE(md.find("episodes.gif"), std::string::npos);
  const std::string html = read_file(dir / "report.html");
  EXPECT_NE(html.find("<table>"), std::string::npos);
  EXPECT_EQ(read_file(dir / "episodes.gif").substr(0, 6), "GIF89a");
  const Image plot = read_png(dir / "closed_loop_steps.png");
  EXPECT_EQ(plot.width, 800);
  EXPECT_EQ(plot.height, 480);
}

TEST(ClosedLoop, TwistChunksReplanAndHeldOutRunsArePaired) {
  auto policy = testing::tiny_policy("flow");
  ClosedLoopConfig cfg = small_config();
  cfg.targets = {"ball"};
  cfg.episodes_per_target = 2;
  cfg.max_steps = 6;
  cfg.replan_every = 2;
  cfg.held_out = true;
  cfg.gif_episodes = 0;
  const ClosedLoopResult r = run_closed_loop(*policy, cfg);
  EXPECT_EQ(r.interface, "twist");
  ASSERT_EQ(r.episodes.size(), 4u);
  // Plan: (seen, train), (seen, held_out), (unseen, train), (unseen, held_out).
  EXPECT_EQ(r.episodes[0].layout, "seen");
  EXPECT_EQ(r.episodes[1].paraphrases, "held_out");
  EXPECT_EQ(r.episodes[0].seed, r.episodes[1].seed);
  EXPECT_EQ(r.episodes[2].layout, "unseen");
  EXPECT_NE(r.episodes[2].seed, r.episodes[0].seed);
  for (const auto& e : r.episodes) EXPECT_LE(e.steps, 6);
  EXPECT_TRUE(r.gif_frames.empty());
  // all, per paraphrase set (2), per layout (2), and the 4 pairs.
  EXPECT_EQ(r.groups.size(), 9u);
}

TEST(ClosedLoop, RejectsPoliciesAndConfigsItCannotRun) {
  auto seven = policy::Policy::create(
      [] {
        auto c = testing::tiny_eval_config("flow");
        c.action_dim = 7;
        return c;
      }(),
      testing::cached_command_tokenizer_json());
  seven->model()->eval();
  try {
    run_closed_loop(*seven, small_config());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("action_dim 7"), std::string::npos) << e.what();
  }
  auto policy = testing::tiny_policy("json");
  ClosedLoopConfig bad = small_config();
  bad.targets = {"unicorn"};
  try {
    run_closed_loop(*policy, bad);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unicorn"), std::string::npos) << e.what();
  }
  bad = small_config();
  bad.layouts = "some";
  EXPECT_THROW(run_closed_loop(*policy, bad), Error);
  policy->model()->train();
  EXPECT_THROW(run_closed_loop(*policy, small_config()), Error);
}

}  // namespace
}  // namespace vla::eval
