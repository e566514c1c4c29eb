// The expert episode recorder (collect/episode_recorder.h): deterministic, resumable, DART-style
// perturbed twist episodes, bad settings refused before anything is written.
#include "vla/collect/episode_recorder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "../sim/fresh_dir.h"
#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/data/episode_dataset.h"

namespace vla::collect {
namespace {
namespace fs = std::filesystem;

using data::Episode;
using data::EpisodeReader;
using data::kEpisodeDirName;
using vla::testing::fresh_dir;

void expect_same(const Episode& a, const Episode& b) {
  EXPECT_EQ(a.instruction, b.instruction);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.target, b.target);
  EXPECT_EQ(a.action_interface, b.action_interface);
  EXPECT_EQ(a.front, b.front);
  EXPECT_EQ(a.depth_mm, b.depth_mm);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.action_texts, b.action_texts);
  EXPECT_EQ(a.rewards, b.rewards);
  EXPECT_EQ(a.dones, b.dones);
}

TEST(EpisodeRecorder, RecordsExpertEpisodesAndResumes) {
  const fs::path dir = fresh_dir("episodes_nav");
  EpisodeRecorderOptions options;
  options.episodes = 2;
  options.seed = 5;
  options.env.image_width = 32;
  options.env.image_height = 32;
  EXPECT_EQ(record_episodes(dir, options), 2);
  options.episodes = 3;
  EXPECT_EQ(record_episodes(dir, options), 3);
  EpisodeReader reader(dir);
  ASSERT_EQ(reader.size(), 3);
  for (int i = 0; i < 3; ++i) {
    const Episode e = reader.read(i);
    EXPECT_EQ(e.seed, mix_seed(5, i));
    EXPECT_TRUE(e.success);
    EXPECT_EQ(e.front.size(), e.actions.size());
    EXPECT_EQ(e.front[0].width, 32);
    EXPECT_EQ(e.dones.back(), 1);
    EXPECT_FALSE(e.instruction.empty());
    EXPECT_EQ(e.action_texts.size(), e.actions.size());
  }
  // Recording is deterministic: the same seed gives the same trajectory.
  sim::nav::NavEnv env(options.env);
  expect_same(run_expert_episode(env, mix_seed(5, 1), "medkit", sim::ActionInterface::kJsonCommand),
              reader.read(1));
}

TEST(EpisodeRecorder, PerturbedTwistEpisodeKeepsExpertLabelsOffItsPath) {
  sim::nav::NavConfig config;
  config.render = false;
  sim::nav::NavEnv env(config);
  const std::uint64_t seed = mix_seed(3, 0);
  const Episode clean = run_expert_episode(env, seed, "ball", sim::ActionInterface::kTwist);
  ExpertNoise noise;
  noise.burst_prob = 0.3;
  const Episode noisy =
      run_expert_episode(env, seed, "ball", sim::ActionInterface::kTwist, noise, 11);
  ASSERT_GT(clean.num_samples(), 10u);
  ASSERT_GT(noisy.num_samples(), 10u);
  // Same scene and start, but the executed noise moves the robot off the clean path ...
  EXPECT_EQ(clean.states[0], noisy.states[0]);
  double max_gap = 0.0;
  const std::size_t n = std::min(clean.num_samples(), noisy.num_samples());
  for (std::size_t t = 0; t < n; ++t) {
    max_gap = std::max(max_gap, std::hypot(clean.states[t][0] - noisy.states[t][0],
                                           clean.states[t][1] - noisy.states[t][1]));
  }
  EXPECT_GT(max_gap, 0.05);
  // ... while the labels are the expert's own twists, within its drive limits.
  for (const auto& a : noisy.actions) {
    ASSERT_EQ(a.size(), 2u);
    EXPECT_LE(std::abs(a[0]), config.drive.max_speed_mps + 1e-9);
    EXPECT_LE(std::abs(a[1]), config.drive.max_yaw_rate_rps + 1e-9);
  }
  // The executed twist shows up in the state's setpoint: somewhere it differs from the label.
  bool executed_differs = false;
  for (std::size_t t = 0; t + 1 < noisy.num_samples(); ++t) {
    executed_differs |= std::abs(noisy.states[t + 1][4] - noisy.actions[t][1]) > 0.2;
  }
  EXPECT_TRUE(executed_differs);
  // Deterministic: same seeds, same perturbed episode.
  expect_same(noisy,
              run_expert_episode(env, seed, "ball", sim::ActionInterface::kTwist, noise, 11));
}

TEST(EpisodeRecorder, RejectsBadNoiseSettings) {
  EpisodeRecorderOptions options;
  options.noise.fraction = 1.5;
  try {
    record_episodes(fresh_dir("episodes_bad_noise"), options);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fraction"), std::string::npos) << e.what();
  }
}

TEST(EpisodeRecorder, RejectsAnEmptyTargetListBeforeWritingAnything) {
  EpisodeRecorderOptions options;
  options.targets.clear();
  const fs::path dir = fresh_dir("episodes_no_targets");
  try {
    record_episodes(dir, options);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no task names"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / kEpisodeDirName));
}

}  // namespace
}  // namespace vla::collect
