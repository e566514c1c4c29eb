#include "vla/audio/resample.h"

#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include "vla/audio/dsp.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

constexpr int kZeroCrossings = 32;
constexpr double kRolloff = 0.9;
constexpr double kKaiserBeta = 8.6;
// Up to this many phases the filter is tabulated once; beyond it (odd ratios such as
// 44100 -> 16001) each output computes its taps, which is slower but needs no large table.
constexpr std::int64_t kMaxTabulatedPhases = 2048;

double bessel_i0(double x) {
  double sum = 1.0, term = 1.0;
  for (int k = 1; k < 50 && term > 1e-12 * sum; ++k) {
    term *= (x / (2.0 * k)) * (x / (2.0 * k));
    sum += term;
  }
  return sum;
}

void check_rate(int rate, const char* what) {
  if (rate < 1000 || rate > 384000) {
    throw_invalid_argument(std::string("audio::resample: ") + what + " rate " +
                           std::to_string(rate) + " Hz is outside 1000..384000");
  }
}

// The interpolation kernel, in input samples from the output instant.
struct Kernel {
  double cutoff;  // cycles per input sample
  int half;       // taps each side
  double i0_beta;

  double operator()(double x) const {
    const double u = x / half;
    if (u <= -1.0 || u >= 1.0) return 0.0;
    const double arg = 2.0 * cutoff * x;
    const double sinc = std::abs(arg) < 1e-12 ? 1.0 : std::sin(dsp::kPi * arg) / (dsp::kPi * arg);
    return 2.0 * cutoff * sinc * bessel_i0(kKaiserBeta * std::sqrt(1.0 - u * u)) / i0_beta;
  }
};

// Taps for the output instant `frac` (0..1) input samples after input sample `base`, for
// inputs base - half + 1 .. base + half, normalised to sum 1 (exact DC gain at every phase).
void phase_taps(const Kernel& kernel, double frac, std::vector<double>& taps) {
  taps.resize(2 * kernel.half);
  double sum = 0.0;
  for (int d = -kernel.half + 1; d <= kernel.half; ++d) {
    taps[d + kernel.half - 1] = kernel(frac - d);
    sum += taps[d + kernel.half - 1];
  }
  for (double& t : taps) t /= sum;
}

}  // namespace

AudioClip resample(const AudioClip& clip, int rate_hz) {
  check_rate(clip.sample_rate_hz, "input");
  check_rate(rate_hz, "output");
  if (rate_hz == clip.sample_rate_hz) return clip;
  const std::int64_t g = std::gcd(clip.sample_rate_hz, rate_hz);
  const std::int64_t up = rate_hz / g, down = clip.sample_rate_hz / g;  // out j at in j·down/up
  const double scale = std::min(1.0, static_cast<double>(rate_hz) / clip.sample_rate_hz);
  const Kernel kernel{0.5 * kRolloff * scale, static_cast<int>(std::ceil(kZeroCrossings / scale)),
                      bessel_i0(kKaiserBeta)};
  const auto n_in = static_cast<std::int64_t>(clip.samples.size());
  const auto n_out = static_cast<std::int64_t>(std::llround(static_cast<double>(n_in) * up / down));

  std::vector<std::vector<double>> table;
  if (up <= kMaxTabulatedPhases) {
    table.resize(static_cast<std::size_t>(up));
    for (std::int64_t p = 0; p < up; ++p) {
      phase_taps(kernel, static_cast<double>(p) / up, table[p]);
    }
  }
  AudioClip out;
  out.sample_rate_hz = rate_hz;
  out.samples.resize(static_cast<std::size_t>(n_out));
  std::vector<double> scratch;
  for (std::int64_t j = 0; j < n_out; ++j) {
    const std::int64_t base = j * down / up, phase = j * down % up;
    const std::vector<double>* taps = &scratch;
    if (table.empty()) {
      phase_taps(kernel, static_cast<double>(phase) / up, scratch);
    } else {
      taps = &table[phase];
    }
    double acc = 0.0;
    for (int d = -kernel.half + 1; d <= kernel.half; ++d) {
      const std::int64_t k = base + d;
      if (k < 0 || k >= n_in) continue;  // zeros outside the clip
      acc += (*taps)[d + kernel.half - 1] * clip.samples[k];
    }
    out.samples[j] = static_cast<float>(acc);
  }
  return out;
}

}  // namespace vla::audio
