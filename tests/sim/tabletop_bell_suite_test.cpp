// The tabletop "bell" suite (tabletop_bell_suite.h): its categories (one adversarial class per
// distractor kind of audio::all_sound_kinds()), explicit sound tracks that the env plays as
// given (TaskSpec::sounds), sounds injected into a running episode (Env::inject_sound), and the
// uncued expert that does not wait for the bell.
#include "vla/sim/worlds/tabletop/tabletop_bell_suite.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/support/speech_bank.h"
#include "vla/audio/sound.h"
#include "vla/core/error.h"
#include "vla/sim/registry.h"
#include "vla/sim/sound_kinds.h"
#include "vla/sim/worlds/tabletop/tabletop_env.h"

namespace vla::sim::tabletop {
namespace {

SuiteRequest small_request() {
  SuiteRequest r;
  r.episodes_per_template = 2;
  r.episodes_per_class = 3;
  r.settings = {{"bell_episode_s", 8.0}};
  return r;
}

TabletopConfig fast_bell_config() {
  TabletopConfig c;
  c.render = false;
  c.physics_hz = 250;
  c.bell_episode_s = 8.0;
  return c;
}

double rms(const AudioClip& clip) {
  double e = 0;
  for (float s : clip.samples) e += double(s) * s;
  return clip.samples.empty() ? 0.0 : std::sqrt(e / clip.samples.size());
}

TEST(TabletopBellSuite, HasOneAdversarialClassPerDistractorKind) {
  const BenchmarkSuite s = find_world("tabletop").suite("bell", small_request());
  EXPECT_TRUE(s.cued);
  std::vector<std::string> expected = {"positive", "positive_distractors", "silence",
                                       "distractors"};
  for (const std::string& k : playable_sounds().distractors) {
    expected.push_back("adversarial_" + k);
  }
  // Every distractor kind of the audio module but those a microphone cannot play.
  std::size_t distractors = 0;
  for (audio::SoundKind k : audio::all_sound_kinds()) distractors += audio::is_distractor(k);
  EXPECT_EQ(playable_sounds().distractors.size() + playable_sounds().unplayable.size(),
            distractors);
  EXPECT_GE(playable_sounds().distractors.size(), 4u) << "piano, bark, clap, babble at least";
  EXPECT_EQ(s.categories, expected);
  ASSERT_EQ(s.templates.size(), expected.size());
  ASSERT_EQ(s.episodes.size(), 4 * 2 + (expected.size() - 4) * 3);
  for (const SuiteEpisode& e : s.episodes) {
    ASSERT_TRUE(e.task.sounds.has_value()) << e.template_id;
    EXPECT_EQ(e.task.target, "bell");
    const auto& sounds = *e.task.sounds;
    const auto bells = std::count_if(sounds.begin(), sounds.end(),
                                     [](const SoundCue& c) { return c.kind == "bell"; });
    const bool positive = e.category.rfind("positive", 0) == 0;
    EXPECT_EQ(bells, positive ? 1 : 0) << e.template_id;
    EXPECT_EQ(e.cue_s >= 0, positive) << e.template_id;
    if (positive) {
      EXPECT_GE(e.cue_s, 0.5);
      EXPECT_LE(e.cue_s, 4.0 + 1e-9);  // within [0.5, episode_s / 2]
    }
    if (e.category == "silence" || e.category == "positive") {
      EXPECT_EQ(sounds.size(), static_cast<std::size_t>(e.category == "positive")) << e.seed;
    }
    if (e.category.rfind("adversarial_", 0) == 0) {
      const std::string kind = e.category.substr(12);
      EXPECT_GE(sounds.size(), 1u);
      EXPECT_LE(sounds.size(), 3u);
      for (const SoundCue& c : sounds) {
        EXPECT_EQ(c.kind, kind);
        EXPECT_LT(c.start_s, 8.0);
      }
    }
  }
  // Deterministic in the request.
  const BenchmarkSuite again = find_world("tabletop").suite("bell", small_request());
  ASSERT_EQ(again.episodes.size(), s.episodes.size());
  for (std::size_t i = 0; i < s.episodes.size(); ++i) {
    EXPECT_EQ(again.episodes[i].seed, s.episodes[i].seed);
    EXPECT_EQ(again.episodes[i].cue_s, s.episodes[i].cue_s);
  }
  SuiteRequest bad = small_request();
  bad.settings = {{"bell_length", 8.0}};
  EXPECT_THROW(find_world("tabletop").suite("bell", bad), Error);
}

// Speech is not synthesised: without a speech bank the suite leaves adversarial_speech out and
// says so; with one it lists the class, and the env plays the bank's utterances into the
// microphone window (deterministic in the event seed).
TEST(TabletopBellSuite, SpeechJoinsWithASpeechBankAndIsHeard) {
  const BenchmarkSuite without = find_world("tabletop").suite("bell", small_request());
  ASSERT_EQ(without.notes.size(), 1u);
  EXPECT_NE(without.notes[0].find("adversarial_speech"), std::string::npos) << without.notes[0];
  EXPECT_NE(without.notes[0].find("speech bank"), std::string::npos) << without.notes[0];
  TabletopEnv plain(fast_bell_config());
  TaskSpec task;
  task.target = "bell";
  task.action_interface = ActionInterface::kJointPosition;
  task.sounds = std::vector<SoundCue>{{"speech", 0.2, 7, 0.8}};
  try {
    plain.reset(11, task);
    ADD_FAILURE() << "speech without a bank did not throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kUnsupported);
    EXPECT_NE(std::string(e.what()).find("speech bank"), std::string::npos) << e.what();
  }

  if (!vla::testing::speech_bank_available()) GTEST_SKIP() << "espeak-ng is not installed";
  SuiteRequest request = small_request();
  request.speech_bank = vla::testing::small_speech_bank("suite_speech_bank");
  const BenchmarkSuite s = find_world("tabletop").suite("bell", request);
  EXPECT_TRUE(s.notes.empty());
  ASSERT_EQ(s.categories.back(), "adversarial_speech");
  int speech_episodes = 0;
  for (const SuiteEpisode& e : s.episodes) {
    if (e.category != "adversarial_speech") continue;
    ++speech_episodes;
    EXPECT_LT(e.cue_s, 0.0);
    for (const SoundCue& c : *e.task.sounds) EXPECT_EQ(c.kind, "speech");
  }
  EXPECT_EQ(speech_episodes, 3);

  TabletopConfig config = fast_bell_config();
  config.speech_bank = request.speech_bank;
  TabletopEnv env(config);
  AudioClip heard[2];
  for (AudioClip& clip : heard) {
    Observation obs = env.reset(11, task);
    std::vector<double> still(obs.state.begin(), obs.state.begin() + 6);
    still.push_back(1.0);
    while (obs.time_s < 0.2 + 0.5) obs = env.step(Action::vector(still)).observation;
    clip = obs.audio;
  }
  EXPECT_GT(rms(heard[0]), 0.05) << "the utterance is in the window";
  EXPECT_EQ(heard[0].samples, heard[1].samples) << "the same event seed, the same clip";
  EXPECT_FALSE(env.bell_episode()) << "speech is no bell";
  env.inject_sound("speech", 0.5);  // a running episode plays speech too
}

TEST(TabletopBellSuite, TheEnvPlaysTheGivenSoundTrack) {
  TabletopEnv env(fast_bell_config());
  TaskSpec task;
  task.target = "bell";
  task.action_interface = ActionInterface::kJointPosition;
  task.sounds = std::vector<SoundCue>{{"bark", 0.2, 7, 0.8}, {"bell", 1.5, 3, 0.5}};
  env.reset(11, task);
  EXPECT_TRUE(env.bell_episode());
  EXPECT_DOUBLE_EQ(env.bell_time_s(), 1.5);
  EXPECT_NE(env.active_steps().front().verb, "stay");
  // An empty track: a silent negative, whatever the seed's own plan.
  task.sounds = std::vector<SoundCue>{};
  Observation obs = env.reset(11, task);
  EXPECT_FALSE(env.bell_episode());
  EXPECT_EQ(env.active_steps().front().verb, "stay");
  const std::vector<double> hold(obs.state.begin(), obs.state.begin() + 6);
  std::vector<double> still = hold;
  still.push_back(1.0);
  for (int i = 0; i < 10; ++i) obs = env.step(Action::vector(still)).observation;
  EXPECT_LT(rms(obs.audio), 0.02) << "room noise only";
  task.sounds = std::vector<SoundCue>{{"trumpet", 0.2, 7, 0.8}};
  EXPECT_THROW(env.reset(11, task), Error);
  task.target = "pick_place";
  task.sounds = std::vector<SoundCue>{};
  EXPECT_THROW(env.reset(11, task), Error) << "a sound track for a family without microphone";
}

// Every adversarial class is heard: 0.3 s after its first sound starts the window is louder
// than the room noise (so a detector that ignores it really had something to ignore).
TEST(TabletopBellSuite, EveryAdversarialClassIsAudible) {
  SuiteRequest request = small_request();
  request.episodes_per_template = 1;
  request.episodes_per_class = 1;
  const BenchmarkSuite s = find_world("tabletop").suite("bell", request);
  TabletopEnv env(fast_bell_config());
  for (const SuiteEpisode& e : s.episodes) {
    if (e.category.rfind("adversarial_", 0) != 0) continue;
    TaskSpec task = e.task;
    task.action_interface = ActionInterface::kJointPosition;
    Observation obs = env.reset(e.seed, task);
    std::vector<double> still(obs.state.begin(), obs.state.begin() + 6);
    still.push_back(1.0);
    const double until = e.task.sounds->front().start_s + 0.3;
    double loudest = 0.0;
    while (obs.time_s < until + 0.45) {
      obs = env.step(Action::vector(still)).observation;
      if (obs.time_s >= until) loudest = std::max(loudest, rms(obs.audio));
    }
    EXPECT_GT(loudest, 0.015) << e.category << " seed " << e.seed;
  }
}

TEST(TabletopBellSuite, AnInjectedBellIsHeardAndBecomesTheEpisodesBell) {
  TabletopEnv env(fast_bell_config());
  TaskSpec task;
  task.target = "bell";
  task.action_interface = ActionInterface::kJointPosition;
  task.sounds = std::vector<SoundCue>{};
  Observation obs = env.reset(5, task);
  std::vector<double> still(obs.state.begin(), obs.state.begin() + 6);
  still.push_back(1.0);
  for (int i = 0; i < 5; ++i) env.step(Action::vector(still));
  const double t = env.time_s();
  env.inject_sound("bell", 0.8);
  EXPECT_TRUE(env.bell_episode());
  EXPECT_DOUBLE_EQ(env.bell_time_s(), t);
  EXPECT_NE(env.active_steps().front().verb, "stay") << "the task's steps now";
  for (int i = 0; i < 3; ++i) obs = env.step(Action::vector(still)).observation;
  EXPECT_GT(rms(obs.audio), 0.05);
  try {
    env.inject_sound("trumpet", 0.5);
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("piano"), std::string::npos) << e.what();
  }
  EXPECT_THROW(env.inject_sound("bell", 0.0), Error);
  task.target = "pick_place";
  task.sounds.reset();
  env.reset(5, task);
  try {
    env.inject_sound("bell", 0.5);
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kUnsupported);
    EXPECT_NE(std::string(e.what()).find("no microphone"), std::string::npos) << e.what();
  }
}

TEST(TabletopBellSuite, TheUncuedExpertMovesWithoutABell) {
  const World& world = find_world("tabletop");
  EnvOptions options;
  options.render = false;
  options.settings = {{"bell_episode_s", 8.0}};
  const auto env = world.make_env(options);
  TaskSpec task;
  task.target = "bell";
  task.action_interface = ActionInterface::kJointPosition;
  task.sounds = std::vector<SoundCue>{};
  env->reset(5, task);
  const auto expert = world.make_uncued_expert(ActionInterface::kJointPosition);
  StepResult r;
  do {
    r = env->step(expert->next(*env));
  } while (!r.done);
  EXPECT_TRUE(r.failed) << "it moved in a negative episode";
  EXPECT_LT(r.time_s, 3.0);
}

}  // namespace
}  // namespace vla::sim::tabletop
