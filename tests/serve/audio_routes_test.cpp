// The microphone panel's endpoints (audio_routes.h) over a real Server and Session: GET
// /v1/sounds lists every sound kind, POST /v1/sound plays a bell into a running tabletop bell
// episode and the next GET /v1/audio windows hear it (the energy rises), a bad kind is a 400
// listing the known ones, and a world (or an episode) without a microphone is a 422 saying so.
#include "vla/serve/audio_routes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>

#include "serve_fixture.h"
#include "test_client.h"
#include "tests/support/speech_bank.h"
#include "vla/audio/bell_task.h"
#include "vla/audio/sound.h"
#include "vla/core/rng.h"
#include "vla/runtime/session.h"

namespace vla::serve::testing {
namespace {

using json = nlohmann::json;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A tabletop server whose episode is of `family`, its bell (if any) far beyond the test.
std::unique_ptr<SessionServer> tabletop(const std::string& family, std::uint64_t seed) {
  return std::make_unique<SessionServer>("tabletop", [&](runtime::RuntimeConfig& c) {
    c.target = family;
    c.seed = seed;
    c.robot.image_width = c.robot.image_height = 32;
  });
}

TEST(AudioRoutes, SoundsListEveryKindAndTheMicrophone) {
  auto w = tabletop("bell", 3);
  const json sounds = get_json(w->port, "/v1/sounds");
  ASSERT_TRUE(sounds["kinds"].is_array()) << sounds;
  // Every kind of the audio module, playable or said not to be.
  EXPECT_EQ(sounds["kinds"].size() + sounds["unplayable"].size(), audio::all_sound_kinds().size());
  for (const char* k : {"bell", "piano", "bark", "clap", "babble"}) {
    EXPECT_NE(std::find(sounds["kinds"].begin(), sounds["kinds"].end(), k), sounds["kinds"].end())
        << k;
  }
  EXPECT_EQ(sounds["cue"], "bell");
  EXPECT_EQ(sounds["distractors"].size() + 1, sounds["kinds"].size());
  EXPECT_TRUE(sounds["microphone"].get<bool>());
}

// A seed whose bell episode is silent (a negative without distractors, as TabletopEnv plans it
// with the default 24 s timeline): whatever the microphone hears then is what the test played.
std::uint64_t silent_seed() {
  for (std::uint64_t seed = 0;; ++seed) {
    if (audio::plan_bell_episode(mix_seed(seed, 0x62656C6C), 24.0).events.empty()) return seed;
  }
}

TEST(AudioRoutes, APlayedBellIsInTheNextWindows) {
  auto w = tabletop("bell", silent_seed());
  // Before the episode starts: the window ends at t = 0 (silence before it).
  const json before = get_json(w->port, "/v1/audio");
  ASSERT_TRUE(before["available"].get<bool>()) << before.dump().substr(0, 300);
  EXPECT_EQ(before["sample_rate_hz"], audio::kSampleRate);
  EXPECT_EQ(before["samples"], audio::kSampleRate);  // the last 1 s
  EXPECT_EQ(before["peaks"].size(), static_cast<std::size_t>(kAudioPeaks));
  EXPECT_EQ(before["mel"]["bands"], kAudioMelBands);
  EXPECT_GT(before["mel"]["db"].size(), 40u);
  EXPECT_LT(before["rms"].get<double>(), 0.02);

  // The bell now (t = 0) is this negative episode's bell: the untrained policy's motion after
  // it does not end the episode, so time goes on and the windows fill with it.
  const HttpResult played =
      http_request(w->port, "POST", "/v1/sound", json{{"kind", "bell"}, {"gain", 0.8}}.dump());
  ASSERT_EQ(played.status, 200) << played.body;
  EXPECT_EQ(body_json(played)["kind"], "bell");
  ASSERT_EQ(post_json(w->port, "/v1/instruction", {{"instruction", w->instruction()}}), 200);
  json after;
  ASSERT_TRUE(eventually(
      [&] {
        after = get_json(w->port, "/v1/audio");
        return after.value("time_s", 0.0) > 0.4;
      },
      20.0))
      << after.dump().substr(0, 300);
  EXPECT_GT(after["rms"].get<double>(), 0.05) << "before " << before["rms"];
  EXPECT_GT(after["peak"].get<double>(), 0.3);
}

TEST(AudioRoutes, BadKindsAndGainsAre400sListingTheKinds) {
  auto w = tabletop("bell", 3);
  const HttpResult bad =
      http_request(w->port, "POST", "/v1/sound", json{{"kind", "trumpet"}}.dump());
  EXPECT_EQ(bad.status, 400) << bad.body;
  EXPECT_TRUE(has(bad.body, "trumpet")) << bad.body;
  for (const char* k : {"bell", "piano", "bark", "clap", "babble"}) {
    EXPECT_TRUE(has(bad.body, k)) << bad.body;
  }
  EXPECT_EQ(http_request(w->port, "POST", "/v1/sound", json{{"gain", 0.5}}.dump()).status, 400);
  EXPECT_EQ(
      http_request(w->port, "POST", "/v1/sound", json{{"kind", "bell"}, {"gain", 3}}.dump()).status,
      400);
  EXPECT_EQ(
      http_request(w->port, "POST", "/v1/sound", json{{"kind", "bell"}, {"volume", 0.5}}.dump())
          .status,
      400)
      << "unknown fields are errors";
}

// Speech plays from the robot's speech bank (robot.speech_bank); without one the answer is a 422
// saying a speech bank is needed.
TEST(AudioRoutes, SpeechNeedsASpeechBank) {
  {
    auto w = tabletop("bell", silent_seed());
    const HttpResult r =
        http_request(w->port, "POST", "/v1/sound", json{{"kind", "speech"}}.dump());
    EXPECT_EQ(r.status, 422) << r.body;
    EXPECT_TRUE(has(r.body, "speech bank")) << r.body;
  }
  if (!vla::testing::speech_bank_available()) GTEST_SKIP() << "espeak-ng is not installed";
  const std::string bank = vla::testing::small_speech_bank("serve_speech_bank");
  auto w = std::make_unique<SessionServer>("tabletop", [&](runtime::RuntimeConfig& c) {
    c.target = "bell";
    c.seed = silent_seed();
    c.robot.image_width = c.robot.image_height = 32;
    c.robot.speech_bank = bank;
  });
  const HttpResult played =
      http_request(w->port, "POST", "/v1/sound", json{{"kind", "speech"}, {"gain", 0.8}}.dump());
  ASSERT_EQ(played.status, 200) << played.body;
  EXPECT_EQ(body_json(played)["kind"], "speech");
  const json sounds = get_json(w->port, "/v1/sounds");
  EXPECT_NE(std::find(sounds["kinds"].begin(), sounds["kinds"].end(), "speech"),
            sounds["kinds"].end())
      << sounds;
}

TEST(AudioRoutes, WorldsAndEpisodesWithoutAMicrophoneSaySo) {
  {
    auto nav = std::make_unique<SessionServer>("nav");
    const HttpResult r =
        http_request(nav->port, "POST", "/v1/sound", json{{"kind", "bell"}}.dump());
    EXPECT_EQ(r.status, 422) << r.body;
    EXPECT_TRUE(has(r.body, "no microphone")) << r.body;
    EXPECT_FALSE(get_json(nav->port, "/v1/sounds")["microphone"].get<bool>());
    EXPECT_FALSE(get_json(nav->port, "/v1/audio")["available"].get<bool>());
  }
  auto w = tabletop("pick_place", 3);
  const HttpResult r = http_request(w->port, "POST", "/v1/sound", json{{"kind", "bell"}}.dump());
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_TRUE(has(r.body, "bell")) << r.body;
  EXPECT_TRUE(has(r.body, "no microphone")) << r.body;
  EXPECT_FALSE(get_json(w->port, "/v1/audio")["available"].get<bool>());
}

}  // namespace
}  // namespace vla::serve::testing
