// A resumed recording with other settings is refused before anything is written, naming each
// setting that differs; the same settings resume; older recordings without a newer key resume.
#include "vla/collect/recording_settings.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/support/temp_dir.h"
#include "vla/collect/episode_recorder.h"
#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/data/episode_dataset.h"
#include "vla/sim/registry.h"

namespace vla::collect {
namespace {

namespace fs = std::filesystem;
using data::EpisodeReader;
using data::EpisodeWriter;
using data::kEpisodeDirName;
using vla::testing::fresh_dir;

EpisodeRecorderOptions tiny(int n) {
  EpisodeRecorderOptions o;
  o.episodes = n;
  o.seed = 4;
  o.action_interface = sim::ActionInterface::kTwist;
  o.env.image_width = 16;
  o.env.image_height = 16;
  o.env.max_steps = 30;
  o.env.settings["max_command_steps"] = 6;
  return o;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadConfig) << e.what();
    return e.what();
  }
  return "<no error>";
}

TEST(RecordingSettings, NamesEveryDifferingSettingAsAPath) {
  const nlohmann::json stored = {{"seed", 1}, {"env", {{"w", 128}, {"h", 128}}}, {"gone", true}};
  EXPECT_NO_THROW(check_same_settings("d", stored, stored));
  const std::string m = message_of([&] {
    check_same_settings("d", stored, {{"seed", 1}, {"env", {{"w", 64}, {"h", 128}}}, {"new", 2}});
  });
  EXPECT_NE(m.find("d was recorded with other settings"), std::string::npos) << m;
  EXPECT_NE(m.find("env.w = 128 (this run: 64)"), std::string::npos) << m;
  EXPECT_NE(m.find("gone = true (this run: (absent))"), std::string::npos) << m;
  EXPECT_NE(m.find("new = (absent) (this run: 2)"), std::string::npos) << m;
  EXPECT_EQ(m.find("seed"), std::string::npos) << m;
  EXPECT_EQ(m.find("env.h"), std::string::npos) << m;
  // A key older recordings lack counts as the value they were made with.
  EXPECT_NO_THROW(check_same_settings("d", {{"seed", 1}}, {{"seed", 1}, {"new", 2}}, {{"new", 2}}));
  EXPECT_NE(message_of([] {
              check_same_settings("d", {{"seed", 1}}, {{"seed", 1}, {"new", 3}}, {{"new", 2}});
            }).find("new = 2 (this run: 3)"),
            std::string::npos);
}

// The case: twist episodes, then JSON ones at another size into the same folder.
TEST(RecordingSettings, EpisodesResumedWithOtherSettingsAreRefused) {
  const fs::path dir = fresh_dir("settings_episodes");
  ASSERT_EQ(record_episodes(dir, sim::find_world("nav"), tiny(2)), 2);
  const nlohmann::json before = EpisodeReader(dir).env_args();
  EpisodeRecorderOptions other = tiny(3);
  other.action_interface = sim::ActionInterface::kJsonCommand;
  other.env.image_width = 24;
  other.env.image_height = 12;
  const std::string m = message_of([&] { record_episodes(dir, sim::find_world("nav"), other); });
  EXPECT_NE(m.find(dir.string()), std::string::npos) << m;
  EXPECT_NE(m.find("action_interface = \"twist\" (this run: \"json\")"), std::string::npos) << m;
  EXPECT_NE(m.find("env_kwargs.image_width = 16 (this run: 24)"), std::string::npos) << m;
  EXPECT_NE(m.find("env_kwargs.image_height = 16 (this run: 12)"), std::string::npos) << m;
  // Nothing was written: still two twist episodes under the settings they were recorded with.
  const EpisodeReader after(dir);
  EXPECT_EQ(after.size(), 2);
  EXPECT_EQ(after.env_args(), before);
  EXPECT_FALSE(fs::exists(dir / kEpisodeDirName / "demo_2.hdf5"));

  EpisodeRecorderOptions seed = tiny(3);
  seed.seed = 9;
  EXPECT_NE(message_of([&] {
              record_episodes(dir, sim::find_world("nav"), seed);
            }).find("seed = 4 (this run: 9)"),
            std::string::npos);
  EXPECT_EQ(record_episodes(dir, sim::find_world("nav"), tiny(3)), 3);  // the same settings resume
}

// Datasets from before perturbed episodes were recorded had no expert_noise in env_args.
TEST(RecordingSettings, EpisodesFromBeforeExpertNoiseStillResume) {
  const fs::path dir = fresh_dir("settings_old_episodes");
  ASSERT_EQ(record_episodes(dir, sim::find_world("nav"), tiny(1)), 1);
  nlohmann::json old_args = EpisodeReader(dir).env_args();
  ASSERT_TRUE(old_args.contains("expert_noise"));
  old_args.erase("expert_noise");
  { EpisodeWriter rewrite(dir, old_args); }  // rewrites the index with the older env_args
  EXPECT_EQ(record_episodes(dir, sim::find_world("nav"), tiny(2)), 2);
  EpisodeRecorderOptions noisy = tiny(3);
  noisy.noise.fraction = 0.5;
  EXPECT_NE(message_of([&] {
              record_episodes(dir, sim::find_world("nav"), noisy);
            }).find("expert_noise.fraction = 0.0"),
            std::string::npos);
}

}  // namespace
}  // namespace vla::collect
