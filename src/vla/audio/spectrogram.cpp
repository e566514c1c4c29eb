#include "vla/audio/spectrogram.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "vla/audio/dsp.h"
#include "vla/audio/fft.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

double hz_to_mel(double hz) {
  return 2595.0 * std::log10(1.0 + hz / 700.0);
}
double mel_to_hz(double mel) {
  return 700.0 * (std::pow(10.0, mel / 2595.0) - 1.0);
}

// Triangular filters [n_mels][n_fft / 2 + 1] evenly spaced on the mel scale.
std::vector<std::vector<float>> mel_filters(int n_mels, int n_fft, int rate) {
  const int bins = n_fft / 2 + 1;
  const double top = hz_to_mel(rate / 2.0);
  std::vector<double> edges(n_mels + 2);
  for (int m = 0; m < n_mels + 2; ++m) edges[m] = mel_to_hz(top * m / (n_mels + 1));
  std::vector<std::vector<float>> filters(n_mels, std::vector<float>(bins, 0.0f));
  for (int m = 0; m < n_mels; ++m) {
    for (int k = 0; k < bins; ++k) {
      const double f = static_cast<double>(k) * rate / n_fft;
      const double up = (f - edges[m]) / (edges[m + 1] - edges[m]);
      const double down = (edges[m + 2] - f) / (edges[m + 2] - edges[m + 1]);
      filters[m][k] = static_cast<float>(std::max(0.0, std::min(up, down)));
    }
    // Low filters can be narrower than one FFT bin and fall between bins: give them the bin
    // nearest their centre so that no band is empty (a black stripe in the picture).
    float sum = 0.0f;
    for (float w : filters[m]) sum += w;
    if (sum == 0.0f) {
      const auto k = std::lround(edges[m + 1] * n_fft / rate);
      filters[m][std::clamp<long>(k, 0, bins - 1)] = 1.0f;
    }
  }
  return filters;
}

// An inferno-like colour map: black, purple, red, orange, pale yellow.
std::array<std::uint8_t, 3> colour(double v) {
  constexpr double stops[5][3] = {
      {0, 0, 4}, {87, 16, 110}, {188, 55, 84}, {249, 142, 9}, {252, 255, 164}};
  v = std::clamp(v, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(v));
  const double t = v - i;
  std::array<std::uint8_t, 3> rgb{};
  for (int c = 0; c < 3; ++c) {
    rgb[c] =
        static_cast<std::uint8_t>(std::lround(stops[i][c] + (stops[i + 1][c] - stops[i][c]) * t));
  }
  return rgb;
}

}  // namespace

std::vector<float> power_spectrum(const std::vector<float>& frame) {
  dsp::PowerSpectrum plan(static_cast<int>(frame.size()));
  std::vector<float> out;
  plan.compute(frame.data(), out);
  return out;
}

std::vector<std::vector<float>> log_mel(const AudioClip& clip, int n_mels, int n_fft, int hop) {
  if (n_fft < 16)
    throw_invalid_argument("audio::log_mel: n_fft must be >= 16, got " + std::to_string(n_fft));
  if (hop < 1)
    throw_invalid_argument("audio::log_mel: hop must be >= 1, got " + std::to_string(hop));
  if (n_mels < 1 || n_mels > n_fft / 2) {
    throw_invalid_argument("audio::log_mel: n_mels must be in 1.." + std::to_string(n_fft / 2) +
                           " for n_fft " + std::to_string(n_fft) + ", got " +
                           std::to_string(n_mels));
  }
  if (clip.sample_rate_hz <= 0) {
    throw_invalid_argument("audio::log_mel: sample_rate_hz must be > 0, got " +
                           std::to_string(clip.sample_rate_hz));
  }
  const std::int64_t n = static_cast<std::int64_t>(clip.samples.size());
  std::vector<std::vector<float>> out;
  if (n == 0) return out;
  const std::int64_t frames = 1 + n / hop;
  const auto filters = mel_filters(n_mels, n_fft, clip.sample_rate_hz);
  const std::vector<float> window = dsp::hann_window(n_fft);
  dsp::PowerSpectrum plan(n_fft);
  std::vector<float> frame(n_fft), power;
  out.reserve(frames);
  for (std::int64_t f = 0; f < frames; ++f) {
    // Centred frames: frame f covers samples [f * hop - n_fft / 2, f * hop + n_fft / 2).
    const std::int64_t first = f * hop - n_fft / 2;
    for (int i = 0; i < n_fft; ++i) {
      const std::int64_t j = first + i;
      frame[i] = (j >= 0 && j < n) ? clip.samples[j] * window[i] : 0.0f;
    }
    plan.compute(frame.data(), power);
    std::vector<float> mel(n_mels);
    for (int m = 0; m < n_mels; ++m) {
      double acc = 0.0;
      for (std::size_t k = 0; k < power.size(); ++k) acc += filters[m][k] * power[k];
      mel[m] = static_cast<float>(std::log(std::max(acc, 1e-10)));
    }
    out.push_back(std::move(mel));
  }
  return out;
}

vla::Image spectrogram_image(const AudioClip& clip, int n_mels) {
  const auto mel = log_mel(clip, n_mels);
  if (mel.empty()) return Image(1, n_mels, 3);
  float top = -1e30f;
  for (const auto& frame : mel) top = std::max(top, *std::max_element(frame.begin(), frame.end()));
  const double range = 70.0 / (10.0 / std::log(10.0));  // 70 dB of power in natural-log units
  Image image(static_cast<int>(mel.size()), n_mels, 3);
  for (int x = 0; x < image.width; ++x) {
    for (int m = 0; m < n_mels; ++m) {
      const auto rgb = colour(1.0 - (top - mel[x][m]) / range);
      const int y = n_mels - 1 - m;  // low frequencies at the bottom
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = rgb[c];
    }
  }
  return image;
}

}  // namespace vla::audio
