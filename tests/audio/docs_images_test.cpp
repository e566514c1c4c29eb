// Generators for docs/audio.md, run by hand (not in CI; DISABLED_ keeps them out of ctest):
//   build-audio/tests/audio/audio_tests --gtest_also_run_disabled_tests
//   --gtest_filter='AudioDocs.*'
// WriteSpectrograms writes docs/images/audio_<kind>.png; MeasureDetectorRates prints the rates
// quoted in docs/audio.md.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "vla/audio/bell_detector.h"
#include "vla/audio/bell_task.h"
#include "vla/audio/microphone.h"
#include "vla/audio/spectrogram.h"
#include "vla/audio/wav.h"

namespace vla::audio {
namespace {

const SoundKind kDocKinds[] = {SoundKind::kBell, SoundKind::kPiano, SoundKind::kBark,
                               SoundKind::kClap, SoundKind::kBabble};
const SoundKind kDistractorKinds[] = {SoundKind::kPiano, SoundKind::kBark, SoundKind::kClap,
                                      SoundKind::kBabble};

TEST(AudioDocs, DISABLED_WriteSpectrograms) {
  for (SoundKind k : kDocKinds) {
    // 1.75 s of room: 0.25 s of noise, then the sound (seed 1, gain 0.5).
    Microphone mic(1, {{k, 0.25, 1, 0.5f}}, 0.01f, 1.75);
    const AudioClip clip = mic.window(1.75);
    const Image img = spectrogram_image(clip, 128);
    const std::string name = std::string(VLA_DOCS_DIR) + "/images/audio_" + to_string(k) + ".png";
    write_png(name, resize(img, img.width * 3, img.height * 2));
    write_wav(std::string(VLA_TEST_TMP_DIR) + "/audio_" + to_string(k) + ".wav", clip);
    std::printf("%s: %s (%dx%d), detector score %.1f dB\n", to_string(k).c_str(), name.c_str(),
                img.width * 3, img.height * 2, detect_bell(clip).score);
  }
}

TEST(AudioDocs, DISABLED_MeasureDetectorRates) {
  const int n = 500;
  auto rate = [](int hits, int total) { return 100.0 * hits / total; };
  // True positives: a bell alone in room noise (0.01 and 0.03), any pitch, gain 0.3.
  for (float noise : {0.01f, 0.03f}) {
    int hits = 0;
    double lowest = 1e9;
    for (int s = 0; s < n; ++s) {
      const BellDetection d = detect_bell(
          Microphone(s, {{SoundKind::kBell, 0.4, std::uint64_t(s), 0.3f}}, noise).window(1.2));
      hits += d.rang;
      lowest = std::min(lowest, d.score);
    }
    std::printf("bell alone, noise %.2f: TP %.1f%% of %d, lowest score %.1f dB\n", noise,
                rate(hits, n), n, lowest);
  }
  // True positives under an overlapping distractor of equal loudness.
  for (SoundKind k : kDistractorKinds) {
    int hits = 0;
    double lowest = 1e9;
    for (int s = 0; s < n; ++s) {
      const BellDetection d =
          detect_bell(Microphone(s, {{SoundKind::kBell, 0.5, std::uint64_t(s), 0.4f},
                                     {k, 0.35, std::uint64_t(s) + 100000, 0.4f}})
                          .window(1.2));
      hits += d.rang;
      lowest = std::min(lowest, d.score);
    }
    std::printf("bell under %s: TP %.1f%% of %d, lowest score %.1f dB\n", to_string(k).c_str(),
                rate(hits, n), n, lowest);
  }
  // False positives: each distractor alone, loud (gain 0.9), in room noise.
  for (SoundKind k : kDistractorKinds) {
    int hits = 0;
    double highest = -1e9;
    for (int s = 0; s < n; ++s) {
      const BellDetection d =
          detect_bell(Microphone(s, {{k, 0.3, std::uint64_t(s), 0.9f}}).window(1.2));
      hits += d.rang;
      highest = std::max(highest, d.score);
    }
    std::printf("%s alone: FP %.1f%% of %d, highest score %.1f dB\n", to_string(k).c_str(),
                rate(hits, n), n, highest);
  }
  {
    int hits = 0;
    double highest = -1e9;
    for (int s = 0; s < n; ++s) {
      const BellDetection d = detect_bell(Microphone(s, {}, 0.03f).window(3.0));
      hits += d.rang;
      highest = std::max(highest, d.score);
    }
    std::printf("room noise 0.03: FP %.1f%% of %d, highest score %.1f dB\n", rate(hits, n), n,
                highest);
  }
  // Episodes of the bell task (20 s): every 1 s window at 10 Hz observation times.
  int pos = 0, pos_heard = 0, neg = 0, neg_windows = 0, neg_fp = 0;
  for (int s = 0; s < 150; ++s) {
    const BellEpisodePlan plan = plan_bell_episode(s, 20.0);
    Microphone mic(s, plan.events);
    if (plan.positive) {
      ++pos;
      pos_heard += detect_bell(mic.window(plan.bell_time_s + 0.3)).rang;
    } else {
      ++neg;
      for (int step = 10; step <= 200; ++step) {
        ++neg_windows;
        neg_fp += detect_bell(mic.window(step * 0.1)).rang;
      }
    }
  }
  std::printf(
      "bell episodes: %d positive (bell heard 0.3 s after onset in %d), %d negative "
      "(%d false alarms in %d windows)\n",
      pos, pos_heard, neg, neg_fp, neg_windows);
}

}  // namespace
}  // namespace vla::audio
