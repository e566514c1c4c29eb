// Small signal-processing pieces shared inside vla_audio (not part of the public API): a
// stateless hash-based noise source, a two-pole resonator, window functions and normalisation.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

namespace vla::audio::dsp {

inline constexpr double kPi = 3.14159265358979323846;

// Uniform in [-1, 1) from (seed, stream, index) — the same value whenever it is asked for.
double hash_uniform(std::uint64_t seed, std::uint64_t stream, std::uint64_t index);

// A two-pole band-pass resonator (constant peak gain ~1) whose centre and bandwidth may change
// every sample: the formant filter of barks and babble.
class Resonator {
 public:
  float step(float x, double centre_hz, double bandwidth_hz, double sample_rate_hz);

 private:
  double y1_ = 0.0, y2_ = 0.0;
};

// One-pole low-pass with cutoff in Hz.
class OnePole {
 public:
  float step(float x, double cutoff_hz, double sample_rate_hz);

 private:
  double y_ = 0.0;
};

std::vector<float> hann_window(int n);             // periodic Hann
std::vector<float> blackman_harris_window(int n);  // 4-term, -92 dB side lobes

// Scales `x` so that its largest absolute sample is 1 (all-zero input stays zero).
void normalize_peak(std::vector<float>& x);
// Linear fade-in/out of `n` samples at the ends to avoid clicks.
void fade_edges(std::vector<float>& x, int n);

}  // namespace vla::audio::dsp
