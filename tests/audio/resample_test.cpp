#include "vla/audio/resample.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "tests/support/temp_dir.h"
#include "vla/audio/spectrogram.h"
#include "vla/audio/wav.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

AudioClip sine_clip(double hz, int rate, double seconds, double amp = 0.5) {
  AudioClip c;
  c.sample_rate_hz = rate;
  c.samples.resize(static_cast<std::size_t>(seconds * rate));
  for (std::size_t i = 0; i < c.samples.size(); ++i) {
    c.samples[i] = static_cast<float>(amp * std::sin(2.0 * M_PI * hz * i / rate));
  }
  return c;
}

double rms(const std::vector<float>& x, std::size_t from, std::size_t to) {
  double e = 0.0;
  for (std::size_t i = from; i < to; ++i) e += static_cast<double>(x[i]) * x[i];
  return std::sqrt(e / static_cast<double>(to - from));
}

// The frequency of the strongest bin of a 4096-sample frame from the middle of the clip.
double peak_hz(const AudioClip& c) {
  const std::size_t n = 4096, from = (c.samples.size() - n) / 2;
  std::vector<float> frame(c.samples.begin() + from, c.samples.begin() + from + n);
  for (std::size_t i = 0; i < n; ++i)
    frame[i] *= static_cast<float>(0.5 - 0.5 * std::cos(2 * M_PI * i / n));
  const std::vector<float> p = power_spectrum(frame);
  const auto k = std::max_element(p.begin() + 1, p.end()) - p.begin();
  return k * static_cast<double>(c.sample_rate_hz) / n;
}

TEST(Resample, KeepsAToneFrequencyAndAmplitude) {
  for (int rate : {44100, 32000, 22050, 8000, 48000}) {
    const AudioClip in = sine_clip(1000.0, rate, 1.0);
    const AudioClip out = resample(in, 16000);
    EXPECT_EQ(out.sample_rate_hz, 16000);
    EXPECT_EQ(out.samples.size(),
              static_cast<std::size_t>(std::llround(in.samples.size() * 16000.0 / rate)))
        << rate;
    EXPECT_NEAR(peak_hz(out), 1000.0, 16000.0 / 4096) << rate;
    // Away from the edges (where the clip's zeros enter the filter) the tone is unchanged.
    EXPECT_NEAR(rms(out.samples, 2000, 14000), 0.5 / std::sqrt(2.0), 0.003) << rate;
    // And sample for sample: output j is the tone at input time j / 16000 s.
    double worst = 0.0;
    for (std::size_t j = 2000; j < 14000; ++j) {
      worst =
          std::max(worst, std::abs(out.samples[j] - 0.5 * std::sin(2 * M_PI * 1000.0 * j / 16000)));
    }
    EXPECT_LT(worst, 0.005) << rate;
  }
}

TEST(Resample, RemovesWhatWouldAlias) {
  // 10 kHz is above 16 kHz's Nyquist frequency: naive decimation folds it to 6 kHz.
  for (int rate : {44100, 32000, 22050}) {
    const AudioClip out = resample(sine_clip(10000.0, rate, 1.0), 16000);
    EXPECT_LT(rms(out.samples, 2000, 14000), 0.5 / std::sqrt(2.0) * 1e-4) << rate;  // < -80 dB
  }
  // 7.5 kHz is below 16 kHz's Nyquist frequency (not an alias) but in the transition band
  // (cut-off 0.9 × 8 kHz = 7.2 kHz): attenuated, and never folded to another frequency.
  const AudioClip edge = resample(sine_clip(7500.0, 44100, 1.0), 16000);
  EXPECT_LT(rms(edge.samples, 2000, 14000), 0.5 / std::sqrt(2.0) * 0.178);  // < -15 dB
  if (rms(edge.samples, 2000, 14000) > 1e-3) {
    EXPECT_NEAR(peak_hz(edge), 7500.0, 8.0);
  }
}

TEST(Resample, IdentityAtTheSameRateAndErrors) {
  const AudioClip in = sine_clip(440.0, 16000, 0.1);
  EXPECT_EQ(resample(in, 16000).samples, in.samples);
  EXPECT_THROW(resample(in, 0), Error);
  AudioClip bad = in;
  bad.sample_rate_hz = 10;
  EXPECT_THROW(resample(bad, 16000), Error);
  AudioClip empty;
  empty.sample_rate_hz = 44100;
  EXPECT_TRUE(resample(empty, 16000).samples.empty());
}

TEST(Resample, ReadWavAtATargetRate) {
  const auto dir = vla::testing::fresh_dir("resample_read_wav");
  const std::string path = (dir / "tone.wav").string();
  write_wav(path, sine_clip(1000.0, 22050, 0.5));
  const AudioClip clip = read_wav(path, 16000);
  EXPECT_EQ(clip.sample_rate_hz, 16000);
  EXPECT_EQ(clip.samples.size(), 8000u);
  EXPECT_EQ(read_wav(path, 22050).samples.size(), 11025u);
}

}  // namespace
}  // namespace vla::audio
