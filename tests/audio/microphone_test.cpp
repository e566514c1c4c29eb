#include "vla/audio/microphone.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "vla/audio/synth.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

std::vector<SoundEvent> some_events() {
  return {{SoundKind::kBell, 0.7, 3, 0.5f},
          {SoundKind::kBabble, 1.1, 4, 0.4f},
          {SoundKind::kClap, 2.05, 5, 0.8f}};
}

TEST(Microphone, WindowHasOneSecondAtTheRate) {
  Microphone mic(1, some_events());
  const AudioClip clip = mic.window(2.5);
  EXPECT_EQ(clip.sample_rate_hz, kSampleRate);
  EXPECT_EQ(clip.samples.size(), static_cast<std::size_t>(kSampleRate));
  for (float v : clip.samples) {
    ASSERT_GE(v, -1.0f);
    ASSERT_LE(v, 1.0f);
  }
}

TEST(Microphone, DeterministicWhateverWasAskedBefore) {
  Microphone a(42, some_events());
  Microphone b(42, some_events());
  const AudioClip first = a.window(1.8);
  // b is asked other times first, in a scrambled order.
  for (double t : {3.0, 0.2, 1.0, 2.7}) b.window(t);
  EXPECT_EQ(b.window(1.8).samples, first.samples);
  EXPECT_EQ(a.window(1.8).samples, first.samples);
  Microphone c(43, some_events());
  EXPECT_NE(c.window(1.8).samples, first.samples);  // another room
}

TEST(Microphone, WindowIsTheTailOfRender) {
  Microphone mic(7, some_events());
  for (double t : {1.0, 1.23, 2.5, 3.0001}) {
    const AudioClip whole = mic.render(t);
    const AudioClip win = mic.window(t);
    ASSERT_GE(whole.samples.size(), win.samples.size());
    EXPECT_TRUE(std::equal(win.samples.begin(), win.samples.end(),
                           whole.samples.end() - win.samples.size()))
        << "t = " << t;
  }
}

TEST(Microphone, SilentBeforeTimeZero) {
  Microphone mic(7, some_events(), 0.05f);
  const AudioClip clip = mic.window(0.25);
  const std::size_t zeros = kSampleRate - kSampleRate / 4;
  for (std::size_t i = 0; i < zeros; ++i) ASSERT_EQ(clip.samples[i], 0.0f) << i;
  EXPECT_NE(clip.samples.back(), 0.0f);
  const AudioClip before = mic.window(-1.0);
  EXPECT_TRUE(
      std::all_of(before.samples.begin(), before.samples.end(), [](float v) { return v == 0.0f; }));
}

TEST(Microphone, EventsAppearAtTheirStartWithTheirGain) {
  // Without noise, the signal is exactly the scaled waveform from its start sample on.
  const SoundEvent bell{SoundKind::kBell, 0.5, 9, 0.25f};
  Microphone mic(1, {bell}, 0.0f);
  const AudioClip whole = mic.render(2.0);
  const std::vector<float> wave = synthesize(SoundKind::kBell, 9);
  for (std::size_t i = 0; i < 8000; ++i) ASSERT_EQ(whole.samples[i], 0.0f);
  for (std::size_t i = 0; i < 1000; ++i) ASSERT_FLOAT_EQ(whole.samples[8000 + i], 0.25f * wave[i]);
  EXPECT_EQ(mic.events().size(), 1u);
}

TEST(Microphone, ClipsLoudMixtures) {
  Microphone mic(1, {{SoundKind::kClap, 0.1, 1, 1.0f}, {SoundKind::kClap, 0.1, 1, 1.0f}});
  const AudioClip clip = mic.window(0.5);
  const float peak = *std::max_element(clip.samples.begin(), clip.samples.end());
  EXPECT_EQ(peak, 1.0f);
}

TEST(Microphone, RejectsBadArguments) {
  EXPECT_THROW(Microphone(1, {}, 0.01f, 0.0), Error);
  EXPECT_THROW(Microphone(1, {}, -0.1f), Error);
  EXPECT_THROW(Microphone(1, {}, 0.01f, 1.0, 0), Error);
  EXPECT_THROW(Microphone(1, {{SoundKind::kBell, std::nan(""), 1, 0.5f}}), Error);
  Microphone mic(1, {});
  EXPECT_THROW(mic.window(std::nan("")), Error);
  EXPECT_THROW(mic.render(-1.0), Error);
}

}  // namespace
}  // namespace vla::audio
