#include "vla/collect/tabletop_recorder.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../sim/fresh_dir.h"
#include "vla/data/episode_dataset.h"

namespace vla::collect {
namespace {

using data::Episode;
using data::EpisodeReader;
using vla::testing::fresh_dir;

TabletopRecorderOptions small_options() {
  TabletopRecorderOptions o;
  o.env.image_width = 32;
  o.env.image_height = 32;
  o.env.physics_hz = 250;
  o.env.bell_episode_s = 6.0;
  o.families = {"pick_place", "bell"};
  o.seed = 3;
  return o;
}

TEST(TabletopRecorder, WritesCamerasBothActionSpacesAnnotationsAudioAndResumes) {
  const auto dir = fresh_dir("tabletop_episodes");
  TabletopRecorderOptions options = small_options();
  options.episodes = 2;
  ASSERT_EQ(record_tabletop_episodes(dir, options), 2);
  EpisodeReader reader(dir);
  ASSERT_EQ(reader.size(), 2);
  EXPECT_EQ(reader.env_args().value("env_name", ""), "tabletop");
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
  ASSERT_EQ(record_tabletop_episodes(dir, options), 3);
  EpisodeReader again(dir);
  EXPECT_EQ(again.read(0).states, pick.states);
  EXPECT_EQ(again.read(1).audio, bell.audio);
}

}  // namespace
}  // namespace vla::collect
