#include "vla/audio/wav.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "vla/audio/synth.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla::audio {
namespace {

std::string tmp(const std::string& name) {
  std::filesystem::create_directories(VLA_TEST_TMP_DIR);
  return std::string(VLA_TEST_TMP_DIR) + "/" + name;
}

AudioClip bell_clip() {
  AudioClip clip;
  clip.samples = synthesize(SoundKind::kBell, 3);
  for (float& v : clip.samples) v *= 0.7f;
  return clip;
}

// The category and message of what decode_wav throws on `bytes`.
std::pair<ErrorCategory, std::string> failure(const std::string& bytes) {
  try {
    decode_wav(bytes, "x.wav");
  } catch (const Error& e) {
    return {e.category(), e.what()};
  }
  ADD_FAILURE() << "expected vla::Error";
  return {ErrorCategory::kInternal, ""};
}

TEST(Wav, RoundTripKeepsThe16BitSamples) {
  const AudioClip clip = bell_clip();
  const std::string path = tmp("bell.wav");
  write_wav(path, clip);
  const AudioClip back = read_wav(path);
  EXPECT_EQ(back.sample_rate_hz, kSampleRate);
  ASSERT_EQ(back.samples.size(), clip.samples.size());
  for (std::size_t i = 0; i < clip.samples.size(); ++i) {
    ASSERT_NEAR(back.samples[i], clip.samples[i], 0.5f / 32767 + 1e-6f) << i;
  }
  // Writing what was read gives the same file, byte for byte: the same 16-bit samples.
  const std::string path2 = tmp("bell2.wav");
  write_wav(path2, back);
  EXPECT_EQ(read_file(path), read_file(path2));
  EXPECT_EQ(read_file(path).size(), 44 + 2 * clip.samples.size());
}

TEST(Wav, ClipsOutOfRangeSamples) {
  AudioClip clip;
  clip.samples = {2.0f, -3.0f, 0.5f, std::nanf("")};
  const AudioClip back = decode_wav(encode_wav(clip));
  EXPECT_EQ(back.samples[0], 1.0f);
  EXPECT_EQ(back.samples[1], -1.0f);
  EXPECT_NEAR(back.samples[2], 0.5f, 1e-4f);
  EXPECT_EQ(back.samples[3], 0.0f);
}

// A hand-built header: `format` 1 (PCM) or 3 (float), with the given payload.
std::string wav_bytes(std::uint16_t format, std::uint16_t channels, std::uint16_t bits, int rate,
                      const std::string& payload) {
  auto u16 = [](std::uint16_t v) { return std::string{char(v & 0xFF), char(v >> 8)}; };
  auto u32 = [](std::uint32_t v) {
    std::string s;
    for (int i = 0; i < 4; ++i) s.push_back(char((v >> (8 * i)) & 0xFF));
    return s;
  };
  const std::uint16_t align = channels * bits / 8;
  std::string s = "RIFF" + u32(36 + payload.size()) + "WAVE";
  s += "LIST" + u32(4) + "INFO";  // an unrelated chunk readers must skip
  s += "fmt " + u32(16) + u16(format) + u16(channels) + u32(rate) + u32(rate * align) + u16(align) +
       u16(bits);
  s += "data" + u32(payload.size()) + payload;
  return s;
}

TEST(Wav, ReadsStereoFloatAsMono) {
  const float samples[4] = {0.5f, -0.5f, 0.25f, 0.75f};  // two stereo frames
  std::string payload(sizeof samples, '\0');
  std::memcpy(payload.data(), samples, sizeof samples);
  const AudioClip clip = decode_wav(wav_bytes(3, 2, 32, 44100, payload));
  EXPECT_EQ(clip.sample_rate_hz, 44100);
  ASSERT_EQ(clip.samples.size(), 2u);
  EXPECT_FLOAT_EQ(clip.samples[0], 0.0f);
  EXPECT_FLOAT_EQ(clip.samples[1], 0.5f);
}

TEST(Wav, Reads16BitStereo) {
  const std::int16_t samples[2] = {32767, 0};
  std::string payload(sizeof samples, '\0');
  std::memcpy(payload.data(), samples, sizeof samples);
  const AudioClip clip = decode_wav(wav_bytes(1, 2, 16, 16000, payload));
  ASSERT_EQ(clip.samples.size(), 1u);
  EXPECT_FLOAT_EQ(clip.samples[0], 0.5f);
}

TEST(Wav, RejectsGarbageAndTruncatedFiles) {
  const std::string good = encode_wav(bell_clip());
  auto [cat, msg] = failure("hello, I am not a wav file");
  EXPECT_EQ(cat, ErrorCategory::kBadFile);
  EXPECT_NE(msg.find("not a RIFF/WAVE"), std::string::npos) << msg;
  EXPECT_NE(msg.find("x.wav"), std::string::npos) << msg;

  std::tie(cat, msg) = failure(good.substr(0, 8));
  EXPECT_NE(msg.find("not a RIFF/WAVE"), std::string::npos) << msg;

  std::tie(cat, msg) = failure(good.substr(0, good.size() - 100));  // data cut short
  EXPECT_EQ(cat, ErrorCategory::kBadFile);
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'data'"), std::string::npos) << msg;

  std::tie(cat, msg) = failure(good.substr(0, 30));  // fmt chunk cut short
  EXPECT_NE(msg.find("truncated: chunk 'fmt '"), std::string::npos) << msg;

  std::tie(cat, msg) = failure(good.substr(0, 12));  // header only
  EXPECT_NE(msg.find("no 'fmt ' chunk"), std::string::npos) << msg;

  std::string no_data = good.substr(0, 36);
  std::tie(cat, msg) = failure(no_data);
  EXPECT_NE(msg.find("no 'data' chunk"), std::string::npos) << msg;

  std::tie(cat, msg) = failure(wav_bytes(1, 0, 16, 16000, ""));
  EXPECT_NE(msg.find("0 channels"), std::string::npos) << msg;

  std::tie(cat, msg) = failure(wav_bytes(1, 1, 16, 16000, "abc"));  // half a sample
  EXPECT_NE(msg.find("whole number"), std::string::npos) << msg;

  std::tie(cat, msg) = failure(wav_bytes(1, 1, 24, 16000, "abcdef"));
  EXPECT_EQ(cat, ErrorCategory::kUnsupported);
  EXPECT_NE(msg.find("24 bits"), std::string::npos) << msg;
}

TEST(Wav, MissingFileIsAnIoError) {
  try {
    read_wav(tmp("does_not_exist.wav"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kIo);
  }
}

}  // namespace
}  // namespace vla::audio
