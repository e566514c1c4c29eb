// The bell detector fires on every bell pitch, in room noise and under a distractor, and stays
// quiet for every distractor kind and for room noise alone.
#include "vla/audio/bell_detector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vla/audio/bell_partials.h"
#include "vla/audio/microphone.h"
#include "vla/audio/synth.h"
#include "vla/audio/synth_kinds.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

// A 1.5 s microphone recording of `events` in room noise; the clip is the 1 s window starting
// 0.2 s before the first event, as an observation would hold it.
AudioClip record(std::uint64_t seed, const std::vector<SoundEvent>& events, float noise = 0.01f) {
  Microphone mic(seed, events, noise);
  return mic.window(1.2);
}

TEST(BellDetector, EmptyAndSilentClipsDoNotRing) {
  AudioClip empty;
  EXPECT_FALSE(detect_bell(empty).rang);
  AudioClip silence;
  silence.samples.assign(16000, 0.0f);
  const BellDetection d = detect_bell(silence);
  EXPECT_FALSE(d.rang);
  EXPECT_NEAR(d.score, 0.0, 1e-9);
}

TEST(BellDetector, RejectsLowSampleRates) {
  AudioClip clip;
  clip.sample_rate_hz = 8000;
  clip.samples.assign(8000, 0.0f);
  EXPECT_THROW(detect_bell(clip), Error);
}

TEST(BellDetector, FiresOnBellsOfEveryPitchInRoomNoise) {
  // Seeds pick the pitch: 60 seeds cover all five pitches many times over.
  double lowest = 1e9;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    const AudioClip clip = record(seed, {{SoundKind::kBell, 0.4, seed, 0.3f}}, 0.02f);
    const BellDetection d = detect_bell(clip);
    lowest = std::min(lowest, d.score);
    EXPECT_TRUE(d.rang) << "bell seed " << seed << " score " << d.score;
  }
  std::printf("lowest bell score in noise: %.1f dB\n", lowest);
}

TEST(BellDetector, FiresOnABellJustStartingAtTheEndOfTheWindow) {
  Microphone mic(3, {{SoundKind::kBell, 0.8, 11, 0.4f}});
  EXPECT_TRUE(detect_bell(mic.window(1.0)).rang);  // 200 ms of bell at the end
  EXPECT_FALSE(detect_bell(mic.window(0.79)).rang);
}

TEST(BellDetector, FiresOnBellsUnderEveryDistractor) {
  const SoundKind kinds[] = {SoundKind::kPiano, SoundKind::kBark, SoundKind::kClap,
                             SoundKind::kBabble};
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    for (SoundKind k : kinds) {
      // The distractor is as loud as the bell and overlaps its onset.
      const AudioClip clip =
          record(seed, {{SoundKind::kBell, 0.5, seed, 0.4f}, {k, 0.35, seed + 1000, 0.4f}});
      const BellDetection d = detect_bell(clip);
      EXPECT_TRUE(d.rang) << "bell seed " << seed << " under " << to_string(k) << " score "
                          << d.score;
    }
  }
}

TEST(BellDetector, IgnoresEveryDistractorKindOver50Seeds) {
  const SoundKind kinds[] = {SoundKind::kPiano, SoundKind::kBark, SoundKind::kClap,
                             SoundKind::kBabble};
  for (SoundKind k : kinds) {
    double highest = -1e9;
    for (std::uint64_t seed = 0; seed < 50; ++seed) {
      // Loud (gain 0.9) and in noise: the hardest case for a false alarm.
      const AudioClip clip = record(seed, {{k, 0.3, seed, 0.9f}});
      const BellDetection d = detect_bell(clip);
      highest = std::max(highest, d.score);
      EXPECT_FALSE(d.rang) << to_string(k) << " seed " << seed << " score " << d.score;
    }
    std::printf("highest %s score: %.1f dB\n", to_string(k).c_str(), highest);
  }
}

TEST(BellDetector, IgnoresRoomNoise) {
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    for (float level : {0.003f, 0.01f, 0.05f}) {
      Microphone mic(seed, {}, level);
      EXPECT_FALSE(detect_bell(mic.window(2.0)).rang) << "noise seed " << seed;
    }
  }
}

TEST(BellDetector, PianoNotesStayClearOfBellPartials) {
  // The piano's immunity by construction: even all its notes together come within the margin of
  // at most one partial of each bell pitch, and the detector needs all three.
  for (double pitch : kBellPitchesHz) {
    int hit = 0;
    for (double ratio : kBellPartialRatios) {
      bool near = false;
      for (int note : detail::kPianoNotes) {
        for (int k = 1; k <= detail::kPianoMaxHarmonics; ++k) {
          const double f = detail::piano_harmonic_hz(detail::midi_to_hz(note), k);
          if (f >= detail::kPianoMaxHarmonicHz) break;
          near = near || std::abs(f - pitch * ratio) < detail::kPianoBellMarginHz;
        }
      }
      hit += near;
    }
    EXPECT_LE(hit, 1) << "bell pitch " << pitch;
  }
  // And through the spectrum: a clean piano clip stays far below the threshold.
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    AudioClip clip;
    clip.samples = synthesize(SoundKind::kPiano, seed);
    EXPECT_LT(detect_bell(clip).score, kBellThresholdDb - 5.0) << "piano seed " << seed;
  }
}

}  // namespace
}  // namespace vla::audio
