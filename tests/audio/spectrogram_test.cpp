#include "vla/audio/spectrogram.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "vla/audio/synth.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

AudioClip sine(double hz, std::size_t n, int rate = kSampleRate) {
  AudioClip clip;
  clip.sample_rate_hz = rate;
  for (std::size_t i = 0; i < n; ++i) {
    clip.samples.push_back(static_cast<float>(0.5 * std::sin(2 * M_PI * hz * i / rate)));
  }
  return clip;
}

TEST(PowerSpectrum, FftAgreesWithDirectDft) {
  // 256 points take the FFT path; 255 + a zero take the DFT path (same spectrum otherwise).
  std::vector<float> x = room_noise(1, 256, 0.3f);
  const std::vector<float> fft = power_spectrum(x);
  ASSERT_EQ(fft.size(), 129u);
  std::vector<float> direct(129, 0.0f);
  for (int k = 0; k <= 128; ++k) {
    double re = 0, im = 0;
    for (int i = 0; i < 256; ++i) {
      re += x[i] * std::cos(2 * M_PI * k * i / 256);
      im -= x[i] * std::sin(2 * M_PI * k * i / 256);
    }
    EXPECT_NEAR(fft[k], re * re + im * im, 1e-3 * (1 + re * re + im * im)) << k;
  }
  std::vector<float> odd(x.begin(), x.begin() + 200);
  EXPECT_EQ(power_spectrum(odd).size(), 101u);
}

TEST(PowerSpectrum, SinePeaksAtItsBin) {
  const AudioClip clip = sine(1000.0, 400);  // exactly 25 cycles in 400 samples
  const std::vector<float> p = power_spectrum(clip.samples);
  EXPECT_EQ(std::max_element(p.begin(), p.end()) - p.begin(), 25);
}

TEST(LogMel, Shape) {
  const auto mel = log_mel(sine(440.0, 16000));
  EXPECT_EQ(mel.size(), 101u);  // 1 + 16000 / 160
  for (const auto& frame : mel) ASSERT_EQ(frame.size(), 64u);
  EXPECT_EQ(log_mel(sine(440.0, 1000), 80, 512, 256).size(), 4u);
  EXPECT_TRUE(log_mel(AudioClip{}).empty());
}

TEST(LogMel, LowToneLightsLowBandsAndSilenceIsTheFloor) {
  const auto low = log_mel(sine(300.0, 8000));
  const auto high = log_mel(sine(5000.0, 8000));
  const auto& a = low[25];
  const auto& b = high[25];
  const auto arg_a = std::max_element(a.begin(), a.end()) - a.begin();
  const auto arg_b = std::max_element(b.begin(), b.end()) - b.begin();
  EXPECT_LT(arg_a, 20);
  EXPECT_GT(arg_b, 40);
  AudioClip silent;
  silent.samples.assign(1600, 0.0f);
  const auto floor = log_mel(silent);
  for (float v : floor[3]) EXPECT_FLOAT_EQ(v, std::log(1e-10f));
}

TEST(LogMel, RejectsBadArguments) {
  const AudioClip clip = sine(440.0, 1000);
  EXPECT_THROW(log_mel(clip, 0), Error);
  EXPECT_THROW(log_mel(clip, 64, 8), Error);
  EXPECT_THROW(log_mel(clip, 64, 400, 0), Error);
  EXPECT_THROW(log_mel(clip, 300, 400), Error);
}

TEST(SpectrogramImage, TimeOnXLowFrequencyAtTheBottom) {
  const Image img = spectrogram_image(sine(300.0, 16000));
  EXPECT_EQ(img.width, 101);
  EXPECT_EQ(img.height, 64);
  EXPECT_EQ(img.channels, 3);
  // The 300 Hz tone is bright near the bottom rows, dark at the top.
  auto brightness = [&](int y) { return img.at(50, y, 0) + img.at(50, y, 1) + img.at(50, y, 2); };
  int bottom = 0, top = 0;
  for (int y = 44; y < 64; ++y) bottom = std::max(bottom, brightness(y));
  for (int y = 0; y < 20; ++y) top = std::max(top, brightness(y));
  EXPECT_GT(bottom, top + 200);
  const Image empty = spectrogram_image(AudioClip{});
  EXPECT_EQ(empty.width, 1);
}

}  // namespace
}  // namespace vla::audio
