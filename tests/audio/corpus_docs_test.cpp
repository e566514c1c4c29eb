// Generator for the corpus classes' spectrograms in docs/audio.md, run by hand (not in CI):
//   build/tests/audio/audio_tests --gtest_also_run_disabled_tests --gtest_filter='CorpusDocs.*'
// Writes docs/images/audio_<kind>.png for every synthesised class after the bell task's five
// (those come from AudioDocs.DISABLED_WriteSpectrograms), speech too when espeak-ng is present,
// with the same framing: seed 1, gain 0.5, after 0.25 s of room noise (0.01), 1.75 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "vla/audio/microphone.h"
#include "vla/audio/spectrogram.h"
#include "vla/audio/speech_bank.h"
#include "vla/audio/synth.h"
#include "vla/audio/wav.h"
#include "vla/core/image.h"

namespace vla::audio {
namespace {

void write_picture(const std::string& name, const AudioClip& clip) {
  const Image img = spectrogram_image(clip, 128);
  const std::string path = std::string(VLA_DOCS_DIR) + "/images/audio_" + name + ".png";
  write_png(path, resize(img, img.width * 3, img.height * 2));
  write_wav(std::string(VLA_TEST_TMP_DIR) + "/audio_" + name + ".wav", clip);
  std::printf("%s: %s\n", name.c_str(), path.c_str());
}

TEST(CorpusDocs, DISABLED_WriteCorpusSpectrograms) {
  for (SoundKind k : all_sound_kinds()) {
    if (k <= SoundKind::kBabble || k == SoundKind::kSpeech || k == SoundKind::kSilence) continue;
    Microphone mic(1, {{k, 0.25, 1, 0.5f}}, 0.01f, 1.75);
    write_picture(to_string(k), mic.window(1.75));
  }
  if (!espeak_available()) return;
  const SpeechBank bank =
      build_speech_bank(std::string(VLA_TEST_TMP_DIR) + "/docs_speech_bank", 1, 1);
  AudioClip clip;
  clip.samples = room_noise(1, 28000, 0.01f);
  const auto& speech = bank.clips[0].audio.samples;
  for (std::size_t i = 0; i < speech.size() && 4000 + i < clip.samples.size(); ++i) {
    clip.samples[4000 + i] += 0.5f * speech[i];
  }
  write_picture("speech", clip);
}

}  // namespace
}  // namespace vla::audio
