#include "vla/audio/synth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "vla/audio/bell_partials.h"
#include "vla/audio/spectrogram.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

const SoundKind kAll[] = {SoundKind::kBell, SoundKind::kPiano, SoundKind::kBark, SoundKind::kClap,
                          SoundKind::kBabble};

TEST(Synth, DeterministicInKindAndSeed) {
  for (SoundKind k : kAll) {
    EXPECT_EQ(synthesize(k, 7), synthesize(k, 7)) << to_string(k);
    EXPECT_NE(synthesize(k, 7), synthesize(k, 8)) << to_string(k);
  }
}

TEST(Synth, LengthPeakAndQuietEnds) {
  for (SoundKind k : kAll) {
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      const std::vector<float> s = synthesize(k, seed);
      const double seconds = static_cast<double>(s.size()) / kSampleRate;
      EXPECT_GE(seconds, 0.1) << to_string(k) << " seed " << seed;
      EXPECT_LE(seconds, 1.5) << to_string(k) << " seed " << seed;
      float peak = 0.0f;
      for (float v : s) {
        ASSERT_TRUE(std::isfinite(v));
        peak = std::max(peak, std::abs(v));
      }
      EXPECT_NEAR(peak, 1.0f, 1e-6f) << to_string(k);
      EXPECT_LT(std::abs(s.back()), 0.05f) << to_string(k) << " ends with a click";
    }
  }
}

TEST(Synth, BellRingsAtItsPartials) {
  // The strongest spectral peak of a bell's first 128 ms is its fundamental, one of the pitches.
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    std::vector<float> s = synthesize(SoundKind::kBell, seed);
    s.resize(2048);
    const std::vector<float> p = power_spectrum(s);
    const auto peak = std::max_element(p.begin() + 1, p.end()) - p.begin();
    const double hz = peak * static_cast<double>(kSampleRate) / 2048;
    double nearest = 1e9;
    for (double pitch : kBellPitchesHz) nearest = std::min(nearest, std::abs(hz - pitch));
    EXPECT_LT(nearest, 10.0) << "seed " << seed << " peaks at " << hz << " Hz";
  }
}

TEST(Synth, RejectsBadSampleRates) {
  EXPECT_THROW(synthesize(SoundKind::kBell, 1, 0), Error);
  EXPECT_THROW(synthesize(SoundKind::kBell, 1, 1000000), Error);
  EXPECT_FALSE(synthesize(SoundKind::kClap, 1, 48000).empty());
}

TEST(RoomNoise, LevelDeterminismAndSegments) {
  const std::vector<float> a = room_noise(5, 32000, 0.01f);
  EXPECT_EQ(a, room_noise(5, 32000, 0.01f));
  EXPECT_NE(a, room_noise(6, 32000, 0.01f));
  double sq = 0.0;
  for (float v : a) sq += static_cast<double>(v) * v;
  const double rms = std::sqrt(sq / a.size());
  EXPECT_GT(rms, 0.005);
  EXPECT_LT(rms, 0.02);
  // Any segment is the same stream cut at another place.
  const std::vector<float> seg = room_noise_segment(5, 12345, 1000, 0.01f);
  EXPECT_TRUE(std::equal(seg.begin(), seg.end(), a.begin() + 12345));
}

TEST(RoomNoise, IsPinkish) {
  // More power below 500 Hz than above 4 kHz per Hz: a falling spectrum.
  std::vector<float> a = room_noise(9, 4096, 0.01f);
  const std::vector<float> p = power_spectrum(a);
  const double bin = static_cast<double>(kSampleRate) / 4096;
  double low = 0, high = 0;
  int nl = 0, nh = 0;
  for (std::size_t k = 1; k < p.size(); ++k) {
    if (k * bin < 500) low += p[k], ++nl;
    if (k * bin > 4000) high += p[k], ++nh;
  }
  EXPECT_GT(low / nl, 10.0 * high / nh);
}

}  // namespace
}  // namespace vla::audio
