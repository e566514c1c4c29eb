// The expert episode recorder (collect/episode_recorder.h) over the nav world: deterministic,
// resumable, depth in millimetres and the JSON command's numbers, DART-style perturbed twist
// episodes, bad settings refused before anything is written.
#include "vla/collect/episode_recorder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/data/episode_dataset.h"
#include "vla/sim/registry.h"

namespace vla::collect {
namespace {
namespace fs = std::filesystem;

using data::Episode;
using data::EpisodeReader;
using data::kEpisodeDirName;
using vla::testing::fresh_dir;

const sim::World& nav() {
  return sim::find_world("nav");
}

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
  EXPECT_EQ(record_episodes(dir, nav(), options), 2);
  options.episodes = 3;
  EXPECT_EQ(record_episodes(dir, nav(), options), 3);
  EpisodeReader reader(dir);
  EXPECT_EQ(reader.env_args().at("action_interface"), "json");  // nav's recording default
  EXPECT_EQ(reader.env_args().at("targets"), nlohmann::json({"ball", "medkit", "trash_bin"}));
  EXPECT_EQ(reader.env_args().at("env_kwargs").at("image_width"), 32);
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
    // Depth in millimetres per frame, not the 8-bit depth camera.
    ASSERT_EQ(e.depth_mm.size(), e.front.size());
    EXPECT_EQ(e.depth_mm[0].size(), 32u * 32u);
    EXPECT_TRUE(e.cameras.empty());
    // [is_rotate, distance_m, signed yaw change]: the text's numbers at full precision.
    for (std::size_t t = 0; t < e.actions.size(); ++t) {
      ASSERT_EQ(e.actions[t].size(), 3u);
      const bool rotate = e.action_texts[t].find("rotate") != std::string::npos;
      EXPECT_EQ(e.actions[t][0], rotate ? 1.0 : 0.0) << e.action_texts[t];
    }
  }
  // Recording is deterministic: the same seed gives the same trajectory.
  const auto env = nav().make_env(recording_env_options(nav(), options.env));
  expect_same(
      run_expert_episode(nav(), *env, mix_seed(5, 1), "medkit", sim::ActionInterface::kJsonCommand),
      reader.read(1));
}

TEST(EpisodeRecorder, PerturbedTwistEpisodeKeepsExpertLabelsOffItsPath) {
  sim::EnvOptions config;
  config.render = false;
  const auto env = nav().make_env(config);
  const std::uint64_t seed = mix_seed(3, 0);
  const Episode clean = run_expert_episode(nav(), *env, seed, "ball", sim::ActionInterface::kTwist);
  ExpertNoise noise;
  noise.burst_prob = 0.3;
  const Episode noisy =
      run_expert_episode(nav(), *env, seed, "ball", sim::ActionInterface::kTwist, noise, 11);
  const sim::ActionSpace& twist = nav().features().action(sim::ActionInterface::kTwist);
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
    EXPECT_LE(std::abs(a[0]), twist.max[0] + 1e-9);
    EXPECT_LE(std::abs(a[1]), twist.max[1] + 1e-9);
  }
  // The executed twist shows up in the state's setpoint: somewhere it differs from the label.
  bool executed_differs = false;
  for (std::size_t t = 0; t + 1 < noisy.num_samples(); ++t) {
    executed_differs |= std::abs(noisy.states[t + 1][4] - noisy.actions[t][1]) > 0.2;
  }
  EXPECT_TRUE(executed_differs);
  // Deterministic: same seeds, same perturbed episode.
  expect_same(noisy, run_expert_episode(nav(), *env, seed, "ball", sim::ActionInterface::kTwist,
                                        noise, 11));
}

// A nav still-frame set: the RGB camera's frames, no depth (a depth camera is not rendered on
// demand), each still one of the whole episode's steps.
TEST(EpisodeRecorder, NavStillsKeepTheRgbFramesAndNoDepth) {
  EpisodeRecorderOptions options;
  options.episodes = 1;
  options.seed = 5;
  options.env.image_width = 32;
  options.env.image_height = 32;
  options.action_interface = sim::ActionInterface::kTwist;
  const fs::path whole_dir = fresh_dir("nav_whole"), stills_dir = fresh_dir("nav_stills");
  ASSERT_EQ(record_episodes(whole_dir, nav(), options), 1);
  options.stills = 3;
  ASSERT_EQ(record_episodes(stills_dir, nav(), options), 1);
  const Episode whole = EpisodeReader(whole_dir).read(0);
  const Episode kept = EpisodeReader(stills_dir).read(0);
  ASSERT_EQ(kept.num_samples(), 3u);
  ASSERT_EQ(kept.front.size(), 3u);
  EXPECT_TRUE(kept.depth_mm.empty());
  for (std::size_t k = 0; k < 3; ++k) {
    const auto at = std::find(whole.states.begin(), whole.states.end(), kept.states[k]);
    ASSERT_NE(at, whole.states.end()) << "still " << k;
    EXPECT_EQ(kept.front[k], whole.front[static_cast<std::size_t>(at - whole.states.begin())]);
  }
}

TEST(EpisodeRecorder, RejectsBadNoiseSettings) {
  EpisodeRecorderOptions options;
  options.noise.fraction = 1.5;
  try {
    record_episodes(fresh_dir("episodes_bad_noise"), nav(), options);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fraction"), std::string::npos) << e.what();
  }
}

TEST(EpisodeRecorder, RejectsWhatTheWorldDoesNotKnowBeforeWritingAnything) {
  const auto message = [](const EpisodeRecorderOptions& options, const fs::path& dir) {
    try {
      record_episodes(dir, nav(), options);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EpisodeRecorderOptions target;
  target.targets = {"ball", "sofa"};
  const fs::path dir = fresh_dir("episodes_unknown");
  EXPECT_NE(message(target, dir).find("unknown nav target 'sofa'"), std::string::npos);
  EpisodeRecorderOptions interface;
  interface.action_interface = sim::ActionInterface::kJointPosition;
  EXPECT_NE(message(interface, dir).find("takes no joint_position actions"), std::string::npos);
  EpisodeRecorderOptions setting;
  setting.env.settings["bell_episode_s"] = 6.0;
  EXPECT_NE(message(setting, dir).find("no env setting 'bell_episode_s'"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / kEpisodeDirName));
}

// A world with no Recording of its own (the test-only probe world) records plain episodes: its
// cameras, state and the expert's action values, in its first interface.
TEST(EpisodeRecorder, RecordsAnyWorldThroughItsDefaultRecording) {
  const auto names = sim::world_names();
  if (std::find(names.begin(), names.end(), "probe") == names.end()) {
    GTEST_SKIP() << "built without VLA_TEST_WORLDS";
  }
  const sim::World& probe = sim::find_world("probe");
  const fs::path dir = fresh_dir("episodes_probe");
  EpisodeRecorderOptions options;
  options.episodes = 2;
  options.seed = 1;
  ASSERT_EQ(record_episodes(dir, probe, options), 2);
  EpisodeReader reader(dir);
  const nlohmann::json& args = reader.env_args();
  EXPECT_EQ(args.at("env_name"), "probe");
  EXPECT_EQ(args.at("action_interface"), "joint_delta");
  EXPECT_EQ(args.at("targets"), nlohmann::json({"left", "right"}));
  EXPECT_FALSE(args.contains("expert_noise"));
  EXPECT_FALSE(args.contains("extra_action_spaces"));
  const Episode e = reader.read(1);
  EXPECT_EQ(e.target, "right");
  ASSERT_GT(e.num_samples(), 1u);
  EXPECT_EQ(e.front.size(), e.num_samples());
  EXPECT_EQ(e.actions[0].size(), 2u);
  EXPECT_TRUE(e.action_texts.empty());
  EXPECT_TRUE(e.depth_mm.empty());
  EXPECT_TRUE(e.timestamps.empty());
  EXPECT_EQ(e.dones.back(), 1);
}

}  // namespace
}  // namespace vla::collect
