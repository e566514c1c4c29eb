#include "vla/audio/speech_bank.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "tests/support/temp_dir.h"
#include "vla/audio/corpus.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

namespace fs = std::filesystem;

TEST(SpeechBank, BuildLoadAndUseInTheCorpus) {
  // scripts/setup installs espeak-ng; a machine without it cannot build a bank.
  if (!espeak_available()) GTEST_SKIP() << "espeak-ng is not installed (scripts/setup)";
  const fs::path dir = vla::testing::fresh_dir("speech_bank_build");
  const SpeechBank built = build_speech_bank(dir.string(), 4, 3);
  ASSERT_EQ(built.clips.size(), 4u);
  for (const SpeechClip& c : built.clips) {
    EXPECT_FALSE(c.text.empty());
    EXPECT_EQ(c.audio.sample_rate_hz, 16000);
    EXPECT_GT(c.audio.samples.size(), 1600u) << c.text;  // > 0.1 s of speech
    float peak = 0.0f;
    for (float v : c.audio.samples) peak = std::max(peak, std::abs(v));
    EXPECT_NEAR(peak, 1.0f, 1e-6f);
  }
  const SpeechBank loaded = load_speech_bank(dir.string());
  ASSERT_EQ(loaded.clips.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(loaded.clips[i].text, built.clips[i].text);
    EXPECT_EQ(loaded.clips[i].voice, built.clips[i].voice);
    ASSERT_EQ(loaded.clips[i].audio.samples.size(), built.clips[i].audio.samples.size());
    for (std::size_t j = 0; j < loaded.clips[i].audio.samples.size(); ++j) {
      ASSERT_NEAR(loaded.clips[i].audio.samples[j], built.clips[i].audio.samples[j], 1.0 / 32767);
    }
  }
  // Same seed, same texts and voices.
  const SpeechBank again =
      build_speech_bank(vla::testing::fresh_dir("speech_bank_again").string(), 4, 3);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(again.clips[i].text, built.clips[i].text);

  CorpusOptions o;
  o.speech_dir = dir.string();
  const SoundCorpus corpus(o);
  EXPECT_EQ(corpus.classes().size(), all_sound_kinds().size());
  EXPECT_NO_THROW(corpus.class_index(SoundKind::kSpeech));
  int speech = 0;
  for (std::uint64_t i = 0; i < 200 && speech < 3; ++i) {
    const CorpusClip c = corpus.clip(CorpusSplit::kTrain, i);
    if (std::find(c.labels.begin(), c.labels.end(), SoundKind::kSpeech) == c.labels.end()) continue;
    ++speech;
    EXPECT_NE(c.caption.find("someone speaking"), std::string::npos) << c.caption;
  }
  EXPECT_GT(speech, 0);
}

TEST(SpeechBank, MalformedDirectoriesThrowBadFile) {
  const fs::path dir = vla::testing::fresh_dir("speech_bank_bad");
  auto expect_bad_file = [&](const std::string& what) {
    try {
      load_speech_bank(dir.string());
      FAIL() << what << ": expected vla::Error";
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::kBadFile) << what << ": " << e.what();
    }
  };
  expect_bad_file("no manifest");
  std::ofstream(dir / "manifest.tsv") << "not a header\n";
  expect_bad_file("bad header");
  std::ofstream(dir / "manifest.tsv")
      << "# vla speech bank v1: file\tvoice\tpitch\tspeed\ttext\n000000.wav\ten\t50\n";
  expect_bad_file("short line");
  std::ofstream(dir / "manifest.tsv")
      << "# vla speech bank v1: file\tvoice\tpitch\tspeed\ttext\n000000.wav\ten\t50\t175\thi\n";
  expect_bad_file("missing clip");
}

TEST(SpeechBank, MissingEspeakSaysHowToInstallIt) {
  const char* saved = std::getenv("PATH");
  const std::string path = saved ? saved : "";
  setenv("PATH", "/nonexistent", 1);
  EXPECT_FALSE(espeak_available());
  try {
    build_speech_bank(vla::testing::fresh_dir("speech_bank_no_espeak").string(), 1, 0);
    ADD_FAILURE() << "expected vla::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kUnsupported);
    EXPECT_NE(std::string(e.what()).find("install espeak-ng (scripts/setup)"), std::string::npos);
  }
  setenv("PATH", path.c_str(), 1);
  EXPECT_THROW(build_speech_bank("unused", 0, 0), Error);
}

}  // namespace
}  // namespace vla::audio
