// Tabletop expert episodes through the generic recorder (collect/episode_recorder.h) and the
// tabletop world's Recording: every camera, both delta action spaces, timestamps, annotations,
// the bell family's sound, resumable.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.h"
#include "vla/collect/episode_recorder.h"
#include "vla/data/episode_dataset.h"
#include "vla/sim/registry.h"

namespace vla::collect {
namespace {

using data::Episode;
using data::EpisodeReader;
using vla::testing::fresh_dir;

const sim::World& tabletop() {
  return sim::find_world("tabletop");
}

EpisodeRecorderOptions small_options() {
  EpisodeRecorderOptions o;
  o.env.image_width = 32;
  o.env.image_height = 32;
  o.env.physics_hz = 250;
  o.env.settings["bell_episode_s"] = 6.0;
  o.targets = {"pick_place", "bell"};
  o.seed = 3;
  return o;
}

TEST(TabletopRecorder, WritesCamerasBothActionSpacesAnnotationsAudioAndResumes) {
  const auto dir = fresh_dir("tabletop_episodes");
  EpisodeRecorderOptions options = small_options();
  options.episodes = 2;
  ASSERT_EQ(record_episodes(dir, tabletop(), options), 2);
  EpisodeReader reader(dir);
  ASSERT_EQ(reader.size(), 2);
  const nlohmann::json& args = reader.env_args();
  EXPECT_EQ(args.value("env_name", ""), "tabletop");
  EXPECT_EQ(args.value("action_interface", ""), "joint_position");
  EXPECT_EQ(args.at("families"), nlohmann::json({"pick_place", "bell"}));
  EXPECT_EQ(args.at("extra_action_spaces"), nlohmann::json({"joint_delta", "ee_delta"}));
  EXPECT_EQ(args.at("env_kwargs").at("bell_episode_s"), 6.0);
  EXPECT_EQ(args.at("env_kwargs").at("physics_hz"), 250.0);
  EXPECT_FALSE(args.contains("expert_noise"));  // an arm takes no twists to perturb
  const Episode pick = reader.read(0);
  const std::size_t t = pick.num_samples();
  ASSERT_GT(t, 10u);
  EXPECT_EQ(pick.dones.back(), 1);
  EXPECT_EQ(pick.target, "pick_place");
  ASSERT_TRUE(pick.cameras.count("overhead"));
  EXPECT_EQ(pick.cameras.at("overhead").size(), t);
  EXPECT_EQ(pick.cameras.at("overhead")[0].width, 32);
  EXPECT_EQ(pick.front.size(), t);  // obs/front, as in nav datasets
  EXPECT_NE(pick.front[0], pick.cameras.at("overhead")[0]);
  EXPECT_EQ(pick.states[0].size(), 7u);
  EXPECT_EQ(pick.actions[0].size(), 7u);
  EXPECT_EQ(pick.extra_actions.at("actions_joint_delta").size(), t);
  EXPECT_EQ(pick.extra_actions.at("actions_ee_delta")[0].size(), 7u);
  EXPECT_EQ(pick.timestamps.size(), t);
  // Joint delta = target − measured joints of the stored state.
  EXPECT_NEAR(pick.extra_actions.at("actions_joint_delta")[5][0],
              pick.actions[5][0] - pick.states[5][0], 1e-9);
  const auto notes = nlohmann::json::parse(pick.annotations);
  EXPECT_FALSE(notes.value("caption", "").empty());
  EXPECT_FALSE(notes.at("qa").empty());
  EXPECT_TRUE(pick.audio.empty());

  const Episode bell = reader.read(1);
  EXPECT_EQ(bell.target, "bell");
  EXPECT_EQ(bell.audio_sample_rate_hz, 16000);
  EXPECT_NEAR(static_cast<double>(bell.audio.size()), bell.timestamps.back() * 16000 + 1600, 2);

  options.episodes = 3;
  ASSERT_EQ(record_episodes(dir, tabletop(), options), 3);
  EpisodeReader again(dir);
  EXPECT_EQ(again.read(0).states, pick.states);
  EXPECT_EQ(again.read(1).audio, bell.audio);
}

}  // namespace
}  // namespace vla::collect
