#include "vla/audio/dsp.h"

#include <algorithm>

#include "vla/core/rng.h"

namespace vla::audio::dsp {

double hash_uniform(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  const std::uint64_t h = mix_seed(mix_seed(seed, stream), index);
  // Top 53 bits → [0, 1), then to [-1, 1).
  return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

float Resonator::step(float x, double centre_hz, double bandwidth_hz, double sample_rate_hz) {
  const double r = std::exp(-kPi * bandwidth_hz / sample_rate_hz);
  const double theta = 2.0 * kPi * centre_hz / sample_rate_hz;
  // (1 - r) keeps the peak gain near 1 whatever the bandwidth.
  const double y = (1.0 - r) * x + 2.0 * r * std::cos(theta) * y1_ - r * r * y2_;
  y2_ = y1_;
  y1_ = y;
  return static_cast<float>(y);
}

float OnePole::step(float x, double cutoff_hz, double sample_rate_hz) {
  const double a = 1.0 - std::exp(-2.0 * kPi * cutoff_hz / sample_rate_hz);
  y_ += a * (x - y_);
  return static_cast<float>(y_);
}

std::vector<float> hann_window(int n) {
  std::vector<float> w(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) w[i] = static_cast<float>(0.5 - 0.5 * std::cos(2.0 * kPi * i / n));
  return w;
}

std::vector<float> blackman_harris_window(int n) {
  std::vector<float> w(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double p = 2.0 * kPi * i / n;
    w[i] = static_cast<float>(0.35875 - 0.48829 * std::cos(p) + 0.14128 * std::cos(2 * p) -
                              0.01168 * std::cos(3 * p));
  }
  return w;
}

void normalize_peak(std::vector<float>& x) {
  float peak = 0.0f;
  for (float v : x) peak = std::max(peak, std::abs(v));
  if (peak <= 0.0f) return;
  const float s = 1.0f / peak;
  for (float& v : x) v *= s;
}

void fade_edges(std::vector<float>& x, int n) {
  const int m = std::min<int>(n, static_cast<int>(x.size()) / 2);
  for (int i = 0; i < m; ++i) {
    const float g = static_cast<float>(i) / static_cast<float>(m);
    x[i] *= g;
    x[x.size() - 1 - i] *= g;
  }
}

}  // namespace vla::audio::dsp
