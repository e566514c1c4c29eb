// `vla train` on a reinforcement-learning recipe (configs/loco_lmo.yaml): a tiny PPO run through
// the real binary writes its actor, curves and the test protocol's report; --task/--recipe find
// the recipe under configs/ and name the ones there are when asked for another.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/run_vla.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using vla::testing::fresh_path;
using vla::testing::run_vla;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(RlCli, ATinyLmoRunWritesTheActorTheCurvesAndTheProtocolReport) {
  const fs::path out = fresh_path("rl_cli_lmo");
  const auto run = run_vla("train --config " + std::string(VLA_SOURCE_DIR) +
                           "/configs/loco_lmo.yaml --out " + out.string() +
                           " --quiet --set ppo.total_steps=512 --set ppo.steps_per_env=16"
                           " --set rl.num_envs=4 --set rl.env_threads=1 --set rl.eval_episodes=1");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* f : {"actor.safetensors", "metrics.jsonl", "reward.png", "protocol.json"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f << "\n" << run.output;
  }
  EXPECT_TRUE(has(run.output, "loco/lmo: 8 iterations")) << run.output;
  std::ifstream in(out / "protocol.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  for (const char* condition : {"arms_at_rest", "with_arm_motion"}) {
    const auto& m = report.at(condition);
    EXPECT_EQ(m.at("episodes"), 1) << condition;
    // One whole 22 s protocol episode measures five stops.
    if (m.at("falls").get<double>() == 0) {
      EXPECT_EQ(m.at("stops").get<double>(), 5.0) << condition;
    } else {  // a fall ends the episode early, with fewer stops behind it
      EXPECT_LE(m.at("stops").get<double>(), 5.0) << condition;
    }
    EXPECT_GT(m.at("simulated_hours").get<double>(), 0.0) << condition;
    EXPECT_TRUE(m.contains("yaw_drift_deg")) << condition;
    EXPECT_TRUE(m.contains("falls_per_hour")) << condition;
  }
  // The same directory again without --resume is refused: a run is never overwritten.
  const auto again =
      run_vla("train --config " + std::string(VLA_SOURCE_DIR) + "/configs/loco_lmo.yaml --out " +
              out.string() + " --quiet --set ppo.total_steps=512 --set rl.num_envs=4");
  EXPECT_NE(again.exit_code, 0) << again.output;
}

TEST(RlCli, TaskAndRecipeFindTheRecipeOrNameTheOnesThereAre) {
  const std::string cd = "cd " + std::string(VLA_SOURCE_DIR) + " && ";
  // Run from the repository root, where configs/ is.
  std::FILE* pipe = popen((cd + VLA_BINARY + " train --task loco --recipe nope 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) output += buffer;
  EXPECT_NE(pclose(pipe), 0) << output;
  EXPECT_TRUE(has(output, "configs/loco_nope.yaml")) << output;
  EXPECT_TRUE(has(output, "lmo")) << output;
  EXPECT_TRUE(has(output, "velocity")) << output;
  // --print-config shows the recipe through its base chain and overrides, and trains nothing.
  const auto printed = run_vla("train --config " + std::string(VLA_SOURCE_DIR) +
                               "/configs/loco_velocity.yaml --print-config --set rl.num_envs=7");
  EXPECT_EQ(printed.exit_code, 0) << printed.output;
  EXPECT_TRUE(has(printed.output, "task: velocity")) << printed.output;
  EXPECT_TRUE(has(printed.output, "num_envs: 7")) << printed.output;
  EXPECT_TRUE(has(printed.output, "actor_hidden")) << printed.output;  // from loco_lmo.yaml
  EXPECT_FALSE(has(printed.output, "iterations")) << printed.output;
  const auto bad = run_vla("train --config " + std::string(VLA_SOURCE_DIR) +
                           "/configs/loco_lmo.yaml --set rl.num_envz=3 --out " +
                           fresh_path("rl_cli_bad").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_TRUE(has(bad.output, "num_envz")) << bad.output;
}

}  // namespace
