#include "vla/audio/bell_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "vla/audio/bell_partials.h"
#include "vla/audio/dsp.h"
#include "vla/audio/fft.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

// Bins either side of a partial's expected frequency searched for its peak (bells detune by at
// most 0.1%), the Blackman-Harris main lobe half-width, and the width of the neighbourhood ring.
constexpr int kPeakBins = 2;
constexpr int kMainLobeBins = 4;
constexpr int kRingBins = 20;

// Peak-to-neighbourhood ratio (dB) of the partial at `hz` in one power spectrum.
double partial_contrast_db(const std::vector<float>& power, double hz, double bin_hz, double floor,
                           std::vector<float>& ring) {
  const int bins = static_cast<int>(power.size());
  const int c = static_cast<int>(std::lround(hz / bin_hz));
  double peak = 0.0;
  for (int k = std::max(0, c - kPeakBins); k <= std::min(bins - 1, c + kPeakBins); ++k) {
    peak = std::max(peak, static_cast<double>(power[k]));
  }
  ring.clear();
  const int inner = kPeakBins + kMainLobeBins;
  for (int d = inner; d < inner + kRingBins; ++d) {
    if (c - d >= 0) ring.push_back(power[c - d]);
    if (c + d < bins) ring.push_back(power[c + d]);
  }
  if (ring.empty()) return 0.0;
  auto mid = ring.begin() + ring.size() / 2;
  std::nth_element(ring.begin(), mid, ring.end());
  return 10.0 * std::log10((peak + floor) / (static_cast<double>(*mid) + floor));
}

}  // namespace

BellDetection detect_bell(const AudioClip& clip) {
  const int rate = clip.sample_rate_hz;
  if (rate < 16000 || rate > 192000) {
    throw_invalid_argument("audio::detect_bell: sample_rate_hz must be in 16000..192000, got " +
                           std::to_string(rate));
  }
  BellDetection result;
  if (clip.samples.empty()) return result;
  // ~128 ms frames: 8 Hz bins separate a bell partial from its neighbourhood.
  int n_fft = 1;
  while (n_fft < 0.128 * rate) n_fft <<= 1;
  const int hop = n_fft / 4;
  const double bin_hz = static_cast<double>(rate) / n_fft;
  const std::vector<float> window = dsp::blackman_harris_window(n_fft);
  double window_sum = 0.0;
  for (float w : window) window_sum += w;
  // Below 16-bit quantisation: a partial of amplitude 2e-6 would just reach it.
  const double floor = std::pow(1e-6 * window_sum, 2.0);

  // Frame starts: every hop, plus one flush with the end so a bell that just began is seen.
  const std::int64_t n = static_cast<std::int64_t>(clip.samples.size());
  std::vector<std::int64_t> starts;
  for (std::int64_t s = 0; s + n_fft <= n; s += hop) starts.push_back(s);
  if (starts.empty() || starts.back() + n_fft < n)
    starts.push_back(std::max<std::int64_t>(0, n - n_fft));

  dsp::PowerSpectrum plan(n_fft);
  std::vector<float> frame(n_fft), power, ring;
  double best = -std::numeric_limits<double>::infinity();
  for (std::int64_t s : starts) {
    for (int i = 0; i < n_fft; ++i) {
      frame[i] = (s + i < n) ? clip.samples[s + i] * window[i] : 0.0f;
    }
    plan.compute(frame.data(), power);
    for (double pitch : kBellPitchesHz) {
      double weakest = std::numeric_limits<double>::infinity();
      for (double ratio : kBellPartialRatios) {
        weakest = std::min(weakest, partial_contrast_db(power, pitch * ratio, bin_hz, floor, ring));
        if (weakest <= best) break;  // this pitch cannot beat the best so far
      }
      best = std::max(best, weakest);
    }
  }
  result.score = std::isfinite(best) ? best : 0.0;
  result.rang = result.score >= kBellThresholdDb;
  return result;
}

}  // namespace vla::audio
