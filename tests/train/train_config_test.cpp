// TrainConfig binding and its errors, the seed-001 split, learning-rate schedules and
// parameter-name patterns: the torch-free pieces of the trainer.
#include "vla/train/train_config.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "fixtures.h"
#include "vla/core/config.h"
#include "vla/core/error.h"
#include "vla/data/split.h"
#include "vla/train/lr_schedule.h"
#include "vla/train/param_patterns.h"
#include "vla/train/rl/rl_recipe.h"

namespace vla::train {
namespace {

using testing::tiny_config;

using testing::error_of;

TEST(TrainConfig, BindsRecipeAndOverrides) {
  const TrainConfig c = tiny_config("tiny_json.yaml", {"data.path=/x", "stages[1].steps=9"});
  EXPECT_EQ(c.policy.head, "json");
  EXPECT_EQ(c.policy.backbone.hidden_size, 32);
  EXPECT_EQ(c.grad_accum, 2);
  ASSERT_EQ(c.stages.size(), 2u);
  EXPECT_EQ(c.stages[1].lora.rank, 4);
  EXPECT_EQ(c.stages[0].lora.rank, 0);  // no adapters unless asked
  const auto stages = c.resolved_stages();
  EXPECT_EQ(stages[0].data.at(0).path, "/x");  // the implicit data source
  EXPECT_DOUBLE_EQ(stages[0].lr, 2e-3);        // inherited
  EXPECT_DOUBLE_EQ(stages[1].lr, 2e-4);        // overridden
  EXPECT_EQ(stages[0].schedule.kind, "cosine");
  EXPECT_EQ(stages[1].schedule.kind, "linear");
  EXPECT_EQ(c.total_steps(), 4 + 9);
}

// Every training recipe under configs/ binds (configs/audio/ holds `vla audio` recipes), and a
// DAgger round's `base:` chain (experiments/nav_demo/ nav_flow_dagger7 -> nav_flow_dagger ->
// ../../nav_flow) gives nav_flow's model with the fine-tuning settings.
TEST(TrainConfig, BuiltInRecipesLoadThroughTheirBases) {
  const std::filesystem::path configs = std::filesystem::path(VLA_TEST_DATA_DIR) / "../../configs";
  int count = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(configs)) {
    if (entry.path().extension() != ".yaml") continue;
    if (entry.path().parent_path().filename() == "audio") continue;
    if (vla::train::rl::is_rl_recipe(entry.path())) continue;  // PPO recipes: Recipes test
    EXPECT_NO_THROW(load_train_config(entry.path().string(), {})) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 10);
  const TrainConfig flow = load_train_config((configs / "nav_flow.yaml").string(), {});
  const TrainConfig round =
      load_train_config((configs / "experiments/nav_demo/nav_flow_dagger7.yaml").string(), {});
  EXPECT_EQ(config::dump(round.policy), config::dump(flow.policy));
  EXPECT_EQ(config::dump(round.data), config::dump(flow.data));
  EXPECT_DOUBLE_EQ(round.optim.lr, 3e-4);                               // from nav_flow_dagger.yaml
  EXPECT_DOUBLE_EQ(round.optim.weight_decay, flow.optim.weight_decay);  // merged from nav_flow
  EXPECT_EQ(round.schedule.warmup_steps, 50);
  EXPECT_EQ(round.schedule.kind, flow.schedule.kind);
  EXPECT_EQ(round.steps, 1500);
  ASSERT_EQ(round.stages.size(), 1u);
  EXPECT_EQ(round.stages[0].data.size(), 4u);  // the round's own list replaces its base's
  EXPECT_EQ(round.init, "runs/nav_flow_dagger6/checkpoints/step_001500");
  // The JSON DAgger round: init instead of its base's transfer, its own vote, the rest of the
  // decoding settings from nav_json_transfer.
  const TrainConfig json = load_train_config(
      (configs / "experiments/nav_json_dagger/nav_json_dagger.yaml").string(), {});
  EXPECT_TRUE(json.transfer.from.empty());
  EXPECT_FALSE(json.init.empty());
  EXPECT_EQ(json.policy.json.vote, "median_distance");
  EXPECT_EQ(json.policy.json.samples, 10);
  EXPECT_EQ(json.tokenizer.path, "models/nav_demo/tokenizer.json");
}

TEST(TrainConfig, DefaultsAreTheSeedSplit) {
  const TrainConfig c;
  EXPECT_DOUBLE_EQ(c.data.test_fraction, 0.2);
  EXPECT_EQ(c.data.split_seed, 42u);
}

TEST(TrainConfig, NoStagesMeansOneImplicitStageOverEverything) {
  const TrainConfig c = tiny_config("tiny_flow.yaml", {"data.path=/d"});
  const auto stages = c.resolved_stages();
  ASSERT_EQ(stages.size(), 1u);
  EXPECT_EQ(stages[0].steps, 100);
  EXPECT_TRUE(stages[0].trainable.empty());
  EXPECT_EQ(stages[0].data.at(0).kind, "episodes");
}

TEST(TrainConfig, ErrorsNameTheKey) {
  EXPECT_NE(error_of([] {
              tiny_config("tiny_flow.yaml", {"data.path=/d", "optim.lrr=1"});
            }).find("optim.lrr"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              tiny_config("tiny_flow.yaml", {"data.path=/d", "optim.lr=-1"});
            }).find("optim.lr"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              tiny_config("tiny_flow.yaml", {"data.path=/d", "batch_size=many"});
            }).find("batch_size"),
            std::string::npos);
  EXPECT_NE(error_of([] { tiny_config("tiny_flow.yaml", {}); }).find("data.path"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              tiny_config("tiny_json.yaml", {"data.path=/d",
                                             "stages[0].data=[{kind: video, "
                                             "path: /v}]"});
            }).find("stages[0].data[0].kind"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              tiny_config("tiny_json.yaml", {"data.path=/d", "stages[1].schedule.kind=step"});
            }).find("stages[1].schedule.kind"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              tiny_config("tiny_flow.yaml", {"data.path=/d", "data.chunk_pad=x"});
            }).find("data.chunk_pad"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              tiny_config("tiny_json.yaml", {"data.path=/d", "data.augment.hflip=1.5"});
            }).find("data.augment.hflip"),
            std::string::npos);
  const std::string missing = error_of([] { load_train_config("/no/such/recipe.yaml", {}); });
  EXPECT_NE(missing.find("/no/such/recipe.yaml"), std::string::npos) << missing;
}

TEST(Schedule, WarmupThenCosineLinearConstant) {
  ScheduleConfig s;
  s.warmup_steps = 4;
  s.kind = "cosine";
  EXPECT_DOUBLE_EQ(learning_rate(s, 1.0, 0, 14), 0.2);  // (0 + 1) / (4 + 1)
  EXPECT_DOUBLE_EQ(learning_rate(s, 1.0, 3, 14), 0.8);
  EXPECT_DOUBLE_EQ(learning_rate(s, 1.0, 4, 14), 1.0);    // decay starts at its peak
  EXPECT_NEAR(learning_rate(s, 1.0, 9, 14), 0.5, 1e-12);  // half way through the decay
  s.kind = "linear";
  EXPECT_NEAR(learning_rate(s, 1.0, 9, 14), 0.5, 1e-12);
  EXPECT_NEAR(learning_rate(s, 1.0, 14, 14), 0.0, 1e-12);
  s.min_lr_ratio = 0.1;
  EXPECT_NEAR(learning_rate(s, 1.0, 14, 14), 0.1, 1e-12);
  s.kind = "constant";
  EXPECT_DOUBLE_EQ(learning_rate(s, 2.0, 13, 14), 2.0);
}

TEST(Patterns, GlobRegexAndPrefix) {
  EXPECT_TRUE(matches_pattern("vision.blocks.0.fc1.weight", "vision"));
  EXPECT_FALSE(matches_pattern("visionary.weight", "vision"));
  EXPECT_TRUE(matches_pattern("backbone.model.layers.1.mlp.up_proj.weight", "backbone.*.mlp.*"));
  EXPECT_FALSE(matches_pattern("backbone.model.norm.weight", "backbone.*.mlp.*"));
  EXPECT_TRUE(matches_pattern("head.begin", "re:^head\\."));
  EXPECT_FALSE(matches_pattern("backbone.head.x", "re:^head\\."));
  EXPECT_TRUE(matches_pattern("a.b1", "a.b?"));
  const std::vector<std::string> names = {"vision.w", "projector.w", "head.begin"};
  EXPECT_EQ(select_names(names, {}, "t"), names);
  EXPECT_EQ(select_names(names, {"head", "projector"}, "t"),
            (std::vector<std::string>{"projector.w", "head.begin"}));
  const std::string e = error_of([&] {
    select_names(names, {"head", "decoder"}, "stages[0].trainable");
  });
  EXPECT_NE(e.find("stages[0].trainable[1]"), std::string::npos) << e;
  EXPECT_NE(e.find("decoder"), std::string::npos) << e;
  EXPECT_NE(error_of([] { matches_pattern("x", "re:("); }).find("re:("), std::string::npos);
}

}  // namespace
}  // namespace vla::train
