// The corpus's sound classes beyond the bell task's five (synth_bells/signals/household/nature).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "vla/audio/sound.h"
#include "vla/audio/spectrogram.h"
#include "vla/audio/synth.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

// Every kind synthesize() makes (speech comes from espeak-ng, silence is a label).
std::vector<SoundKind> synthesised_kinds() {
  std::vector<SoundKind> kinds;
  for (SoundKind k : all_sound_kinds()) {
    if (k != SoundKind::kSpeech && k != SoundKind::kSilence) kinds.push_back(k);
  }
  return kinds;
}

TEST(SynthCorpusKinds, AtLeastTwentyClassesWithTheBellTaskFiveFirst) {
  const auto& all = all_sound_kinds();
  ASSERT_GE(all.size(), 20u);
  EXPECT_EQ(all[0], SoundKind::kBell);
  EXPECT_EQ(all[4], SoundKind::kBabble);
  for (SoundKind k : all) {
    EXPECT_EQ(parse_sound_kind(to_string(k)), k);
    const std::string name = to_string(k);
    EXPECT_TRUE(std::all_of(name.begin(), name.end(), [](char c) {
      return (c >= 'a' && c <= 'z') || c == '_';
    })) << name;
  }
  EXPECT_EQ(to_string(SoundKind::kBicycleBell), "bicycle_bell");
  EXPECT_EQ(to_string(SoundKind::kPhoneRing), "phone_ring");
}

TEST(SynthCorpusKinds, DeterministicAndSeedsDiffer) {
  for (SoundKind k : synthesised_kinds()) {
    EXPECT_EQ(synthesize(k, 11), synthesize(k, 11)) << to_string(k);
    EXPECT_NE(synthesize(k, 11), synthesize(k, 12)) << to_string(k);
  }
}

TEST(SynthCorpusKinds, LengthPeakFiniteAndQuietEnd) {
  for (SoundKind k : synthesised_kinds()) {
    for (std::uint64_t seed = 0; seed < 8; ++seed) {
      const std::vector<float> s = synthesize(k, seed);
      const double seconds = static_cast<double>(s.size()) / kSampleRate;
      EXPECT_GE(seconds, 0.1) << to_string(k) << " seed " << seed;
      EXPECT_LE(seconds, 1.5) << to_string(k) << " seed " << seed;
      float peak = 0.0f;
      for (float v : s) {
        ASSERT_TRUE(std::isfinite(v)) << to_string(k);
        peak = std::max(peak, std::abs(v));
      }
      EXPECT_NEAR(peak, 1.0f, 1e-6f) << to_string(k) << " seed " << seed;
      EXPECT_LT(std::abs(s.back()), 0.05f) << to_string(k) << " ends with a click";
    }
  }
}

TEST(SynthCorpusKinds, VariesBySeedInLength) {
  // Variations per seed are more than new noise: lengths (pattern, count, tempo) change too,
  // for every kind that is not a fixed-length texture.
  for (SoundKind k :
       {SoundKind::kBicycleBell, SoundKind::kAlarm, SoundKind::kKnock, SoundKind::kFootsteps,
        SoundKind::kGlass, SoundKind::kTyping, SoundKind::kWhistle}) {
    std::vector<std::size_t> lengths;
    for (std::uint64_t seed = 0; seed < 10; ++seed) lengths.push_back(synthesize(k, seed).size());
    std::sort(lengths.begin(), lengths.end());
    EXPECT_LT(lengths.front(), lengths.back()) << to_string(k);
  }
}

double dominant_hz(const std::vector<float>& s, std::size_t from, int n_fft) {
  std::vector<float> frame(s.begin() + from, s.begin() + from + n_fft);
  const std::vector<float> p = power_spectrum(frame);
  const auto peak = std::max_element(p.begin() + 1, p.end()) - p.begin();
  return peak * static_cast<double>(kSampleRate) / n_fft;
}

TEST(SynthCorpusKinds, SpectraSitWhereTheSoundsDo) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    // A church bell is low, a bicycle bell high, machinery hums low, an alarm beeps high.
    EXPECT_LT(dominant_hz(synthesize(SoundKind::kChurchBell, seed), 0, 4096), 900.0);
    EXPECT_GT(dominant_hz(synthesize(SoundKind::kBicycleBell, seed), 0, 2048), 2000.0);
    EXPECT_LT(dominant_hz(synthesize(SoundKind::kMachinery, seed), 0, 4096), 1500.0);
    EXPECT_GT(dominant_hz(synthesize(SoundKind::kAlarm, seed), 0, 512), 1700.0);
  }
}

TEST(SynthCorpusKinds, SilenceIsZerosAndSpeechIsNotSynthesised) {
  const std::vector<float> silence = synthesize(SoundKind::kSilence, 3);
  EXPECT_EQ(silence.size(), static_cast<std::size_t>(kSampleRate));
  EXPECT_TRUE(std::all_of(silence.begin(), silence.end(), [](float v) { return v == 0.0f; }));
  try {
    synthesize(SoundKind::kSpeech, 3);
    FAIL() << "expected vla::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("espeak-ng"), std::string::npos) << e.what();
  }
}

TEST(SynthCorpusKinds, OtherSampleRates) {
  for (SoundKind k : synthesised_kinds()) {
    const std::vector<float> s = synthesize(k, 2, 8000);
    EXPECT_GE(s.size(), 800u) << to_string(k);
    for (float v : s) ASSERT_TRUE(std::isfinite(v)) << to_string(k);
  }
}

}  // namespace
}  // namespace vla::audio
