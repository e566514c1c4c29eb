// Building blocks of the corpus synthesizers: decaying partials (struck metal and glass) and
// resonant noise hits (knocks, steps, keys, drops).
#include <algorithm>
#include <cmath>

#include "vla/audio/dsp.h"
#include "vla/audio/synth_kinds.h"

namespace vla::audio::detail {

void add_decaying_sine(std::vector<float>& out, std::size_t start, double hz, double amp,
                       double tau_s, double phase, int rate) {
  if (hz >= 0.45 * rate || start >= out.size()) return;
  // e^(-t/tau) < 1e-4 (-80 dB) after 9.2 tau: stop there, the rest is inaudible.
  const std::size_t len =
      std::min(out.size() - start, static_cast<std::size_t>(9.2 * tau_s * rate));
  const double attack = 0.001 * rate;
  for (std::size_t i = 0; i < len; ++i) {
    const double t = static_cast<double>(i) / rate;
    const double env = std::min(1.0, i / attack) * std::exp(-t / tau_s);
    out[start + i] += static_cast<float>(amp * env * std::sin(2.0 * dsp::kPi * hz * t + phase));
  }
}

void add_noise_hit(std::vector<float>& out, std::size_t start, double centre_hz, double bw_hz,
                   double amp, double tau_s, double len_s, std::uint64_t noise_seed, int rate) {
  dsp::Resonator res;
  const std::size_t len = static_cast<std::size_t>(len_s * rate);
  for (std::size_t i = 0; i < len && start + i < out.size(); ++i) {
    const double t = static_cast<double>(i) / rate;
    const double x = dsp::hash_uniform(noise_seed, start, i) * std::exp(-t / tau_s);
    out[start + i] +=
        static_cast<float>(amp * res.step(static_cast<float>(x), centre_hz, bw_hz, rate));
  }
}

std::size_t clip_samples(double seconds, int rate) {
  return static_cast<std::size_t>(std::min(seconds, 1.5) * rate);
}

}  // namespace vla::audio::detail
