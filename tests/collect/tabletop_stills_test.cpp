// Still-frame sets (EpisodeRecorderOptions::stills): the expert runs without rendering, and the
// few kept steps must be exactly the frames, states and labels that a whole recording of the
// same episode stores at those steps, drawn without repeats, and the set says it is one.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "tests/support/temp_dir.h"
#include "vla/collect/episode_recorder.h"
#include "vla/core/error.h"
#include "vla/data/episode_dataset.h"
#include "vla/sim/registry.h"

namespace vla::collect {
namespace {

using data::Episode;
using data::EpisodeReader;
using vla::testing::fresh_dir;

EpisodeRecorderOptions one_object_options() {
  EpisodeRecorderOptions o;
  o.env.image_width = 32;
  o.env.image_height = 32;
  o.env.physics_hz = 250;
  o.env.settings["graspables"] = 1;
  o.env.settings["privileged_state"] = 1;
  o.targets = {"pick_place"};
  o.seed = 11;
  return o;
}

// Two one-object episodes recorded whole into `whole_dir`, then the same two as a still-frame set
// (`stills` per episode; `at_reset`: the reset frame) into `stills_dir`, with the options in `out`.
void record_whole_and_stills(const std::filesystem::path& whole_dir,
                             const std::filesystem::path& stills_dir, int stills, bool at_reset,
                             EpisodeRecorderOptions& out) {
  const sim::World& world = sim::find_world("tabletop");
  out = one_object_options();
  out.episodes = 2;
  ASSERT_EQ(record_episodes(whole_dir, world, out), 2);
  out.stills = stills;
  out.stills_at_reset = at_reset;
  ASSERT_EQ(record_episodes(stills_dir, world, out), 2);
}

TEST(TabletopStills, KeptStepsAreTheWholeRecordingsFramesAtThoseSteps) {
  const auto whole_dir = fresh_dir("tabletop_whole");
  const auto stills_dir = fresh_dir("tabletop_stills");
  EpisodeRecorderOptions stills;
  ASSERT_NO_FATAL_FAILURE(record_whole_and_stills(whole_dir, stills_dir, 5, false, stills));

  EpisodeReader full_reader(whole_dir), still_reader(stills_dir);
  EXPECT_EQ(still_reader.env_args().value("stills_per_episode", 0), 5);
  EXPECT_FALSE(full_reader.env_args().contains("stills_per_episode"));
  for (int i = 0; i < 2; ++i) {
    const Episode full = full_reader.read(i);
    const Episode kept = still_reader.read(i);
    ASSERT_EQ(kept.num_samples(), 5u);
    EXPECT_EQ(kept.instruction, full.instruction);
    EXPECT_EQ(kept.success, full.success);
    ASSERT_EQ(kept.front.size(), 5u);
    ASSERT_EQ(kept.cameras.at("overhead").size(), 5u);
    ASSERT_EQ(kept.states[0].size(), 15u);  // 7 arm values + the 8 privileged ones
    std::set<double> times;
    for (std::size_t k = 0; k < kept.num_samples(); ++k) {
      // The timestamp names the step; it must be one of the whole episode's, and only once.
      std::size_t t = 0;
      while (t < full.timestamps.size() && full.timestamps[t] != kept.timestamps[k]) ++t;
      ASSERT_LT(t, full.timestamps.size()) << "still " << k << " of episode " << i;
      EXPECT_TRUE(times.insert(kept.timestamps[k]).second);
      EXPECT_EQ(kept.states[k], full.states[t]);
      EXPECT_EQ(kept.actions[k], full.actions[t]);
      EXPECT_EQ(kept.extra_actions.at("actions_ee_delta")[k],
                full.extra_actions.at("actions_ee_delta")[t]);
      EXPECT_EQ(kept.front[k], full.front[t]) << "front camera, step " << t;
      EXPECT_EQ(kept.cameras.at("overhead")[k], full.cameras.at("overhead")[t]);
    }
    // Drawn over the whole episode, not its first steps.
    EXPECT_GT(*times.rbegin(), full.timestamps[full.timestamps.size() / 3]);
  }
}

TEST(TabletopStills, ShortEpisodesKeepEveryStepAndNoiseIsRefused) {
  const sim::World& world = sim::find_world("tabletop");
  EpisodeRecorderOptions o = one_object_options();
  o.episodes = 1;
  o.stills = 100000;  // more than any episode has
  const auto dir = fresh_dir("tabletop_stills_all");
  ASSERT_EQ(record_episodes(dir, world, o), 1);
  const auto whole_dir = fresh_dir("tabletop_stills_whole");
  EpisodeRecorderOptions w = o;
  w.stills = 0;
  ASSERT_EQ(record_episodes(whole_dir, world, w), 1);
  const Episode all = EpisodeReader(dir).read(0);
  const Episode whole = EpisodeReader(whole_dir).read(0);
  EXPECT_EQ(all.num_samples(), whole.num_samples());
  EXPECT_EQ(all.front, whole.front);
  // A folder of whole episodes is not resumed as a still-frame set.
  EXPECT_THROW(record_episodes(whole_dir, world,
                               [&] {
                                 EpisodeRecorderOptions more = o;
                                 more.episodes = 2;
                                 return more;
                               }()),
               Error);
  EpisodeRecorderOptions noisy = o;
  noisy.noise.fraction = 0.5;
  EXPECT_THROW(record_episodes(fresh_dir("tabletop_stills_noisy"), world, noisy), Error);
  EpisodeRecorderOptions negative = o;
  negative.stills = -1;
  EXPECT_THROW(record_episodes(fresh_dir("tabletop_stills_negative"), world, negative), Error);
}

// stills_at_reset: each episode keeps its reset frame (step 0, before the expert moved), the
// whole recording's first frame, state and label; the set says so, is not resumed as a set of
// random stills, and asks for exactly one still per episode.
TEST(TabletopStills, AtResetKeepsEachEpisodesFirstStep) {
  const sim::World& world = sim::find_world("tabletop");
  const auto whole_dir = fresh_dir("tabletop_reset_whole");
  const auto reset_dir = fresh_dir("tabletop_reset_stills");
  EpisodeRecorderOptions reset;
  ASSERT_NO_FATAL_FAILURE(record_whole_and_stills(whole_dir, reset_dir, 1, true, reset));
  EpisodeReader full_reader(whole_dir), reset_reader(reset_dir);
  EXPECT_TRUE(reset_reader.env_args().value("stills_at_reset", false));
  for (int i = 0; i < 2; ++i) {
    const Episode full = full_reader.read(i);
    const Episode kept = reset_reader.read(i);
    ASSERT_EQ(kept.num_samples(), 1u);
    EXPECT_EQ(kept.timestamps.at(0), full.timestamps.at(0));
    EXPECT_EQ(kept.states[0], full.states[0]);
    EXPECT_EQ(kept.actions[0], full.actions[0]);
    EXPECT_EQ(kept.cameras.at("overhead")[0], full.cameras.at("overhead")[0]);
  }
  EpisodeRecorderOptions random_stills = reset;
  random_stills.stills_at_reset = false;
  random_stills.episodes = 3;
  EXPECT_THROW(record_episodes(reset_dir, world, random_stills), Error);
  EpisodeRecorderOptions two = reset;
  two.stills = 2;
  EXPECT_THROW(record_episodes(fresh_dir("tabletop_reset_two"), world, two), Error);
}

}  // namespace
}  // namespace vla::collect
