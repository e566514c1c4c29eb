// The tonal sounds: bells (the cue) and piano tones (the distractor closest to a bell).
#include <algorithm>
#include <cmath>

#include "vla/audio/bell_partials.h"
#include "vla/audio/dsp.h"
#include "vla/audio/synth_kinds.h"

namespace vla::audio::detail {

double midi_to_hz(int note) {
  return 440.0 * std::pow(2.0, (note - 69) / 12.0);
}

double piano_harmonic_hz(double f0, int k) {
  return k * f0 * std::sqrt(1.0 + kPianoInharmonicity * k * k);
}

std::vector<float> synth_bell(Rng& rng, int rate) {
  const double pitch = kBellPitchesHz[rng.uniform_int(0, kBellPitchesHz.size() - 1)] *
                       (1.0 + rng.uniform(-0.001, 0.001));
  const double duration = rng.uniform(1.2, 1.5);
  const double tau0 = rng.uniform(0.45, 0.75);  // decay of the lowest partial, s
  const std::size_t n = static_cast<std::size_t>(duration * rate);
  std::vector<float> out(n, 0.0f);
  // Partials fall in amplitude and die faster the higher they are, as in struck metal.
  const double base_amp[3] = {1.0, 0.6, 0.4};
  for (std::size_t p = 0; p < kBellPartialRatios.size(); ++p) {
    const double f = pitch * kBellPartialRatios[p];
    if (f >= 0.45 * rate) continue;
    const double amp = base_amp[p] * rng.uniform(0.8, 1.2);
    const double tau = tau0 / std::pow(kBellPartialRatios[p], 0.6);
    const double phase = rng.uniform(0.0, 2.0 * dsp::kPi);
    // A slightly detuned twin gives the slow beating ("warble") of a real bell.
    const double twin_f = f * (1.0 + rng.uniform(0.0005, 0.0015));
    const double twin_amp = rng.uniform(0.1, 0.3);
    for (std::size_t i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / rate;
      const double env = std::exp(-t / tau);
      out[i] += static_cast<float>(amp * env *
                                   (std::sin(2.0 * dsp::kPi * f * t + phase) +
                                    twin_amp * std::sin(2.0 * dsp::kPi * twin_f * t)));
    }
  }
  // The strike: a 1.5 ms attack ramp and a faint click of low-passed noise.
  const std::size_t attack = static_cast<std::size_t>(0.0015 * rate);
  for (std::size_t i = 0; i < std::min(attack, n); ++i) out[i] *= static_cast<float>(i) / attack;
  dsp::OnePole click_lp;
  const std::uint64_t click_seed = rng.next_u64();
  const std::size_t click = std::min<std::size_t>(n, static_cast<std::size_t>(0.006 * rate));
  for (std::size_t i = 0; i < click; ++i) {
    const double env = 1.0 - static_cast<double>(i) / click;
    out[i] += static_cast<float>(0.15 * env *
                                 click_lp.step(dsp::hash_uniform(click_seed, 0, i), 3000.0, rate));
  }
  dsp::fade_edges(out, rate / 50);
  return out;
}

std::vector<float> synth_piano(Rng& rng, int rate) {
  // One to three notes, each starting a little after the previous one and ringing on.
  const int notes = static_cast<int>(rng.uniform_int(1, 3));
  const double spacing = rng.uniform(0.18, 0.35);
  const double note_len = rng.uniform(0.8, 1.1);
  const double duration = std::min(1.5, spacing * (notes - 1) + note_len);
  const std::size_t n = static_cast<std::size_t>(duration * rate);
  std::vector<float> out(n, 0.0f);
  for (int j = 0; j < notes; ++j) {
    const double f0 = midi_to_hz(kPianoNotes[rng.uniform_int(0, kPianoNotes.size() - 1)]);
    const double velocity = rng.uniform(0.6, 1.0);
    const double tau0 = rng.uniform(0.3, 0.6);
    const std::size_t start = static_cast<std::size_t>(j * spacing * rate);
    // Harmonics fall off with number, decay faster when higher, and stop below
    // kPianoMaxHarmonicHz (the felt hammer's brightness), so none lands on a bell partial.
    for (int k = 1; k <= kPianoMaxHarmonics; ++k) {
      const double f = piano_harmonic_hz(f0, k);
      if (f >= kPianoMaxHarmonicHz || f >= 0.45 * rate) break;
      const double amp = velocity / std::pow(k, 1.5);
      const double tau = tau0 / (1.0 + 0.2 * (k - 1));
      const double phase = rng.uniform(0.0, 2.0 * dsp::kPi);
      for (std::size_t i = start; i < n; ++i) {
        const double t = static_cast<double>(i - start) / rate;
        // Two-stage decay: fast "prompt sound", then the slower aftersound.
        const double env = 0.6 * std::exp(-t / (0.25 * tau)) + 0.4 * std::exp(-t / (1.2 * tau));
        out[i] += static_cast<float>(amp * env * std::sin(2.0 * dsp::kPi * f * t + phase));
      }
    }
    // The hammer: a 3 ms attack and a short low thump of filtered noise.
    const std::size_t attack = static_cast<std::size_t>(0.003 * rate);
    for (std::size_t i = 0; i < attack && start + i < n; ++i) {
      out[start + i] *= static_cast<float>(i) / attack;
    }
    dsp::OnePole thump_lp;
    const std::uint64_t thump_seed = rng.next_u64();
    const std::size_t thump = static_cast<std::size_t>(0.015 * rate);
    for (std::size_t i = 0; i < thump && start + i < n; ++i) {
      const double env = std::exp(-static_cast<double>(i) / (0.004 * rate));
      out[start + i] += static_cast<float>(
          0.3 * velocity * env * thump_lp.step(dsp::hash_uniform(thump_seed, 0, i), 800.0, rate));
    }
  }
  // The damper: a 150 ms raised-cosine release at the end instead of a cut.
  const std::size_t release = std::min(n, static_cast<std::size_t>(0.15 * rate));
  for (std::size_t i = 0; i < release; ++i) {
    out[n - release + i] *= static_cast<float>(0.5 + 0.5 * std::cos(dsp::kPi * i / release));
  }
  return out;
}

}  // namespace vla::audio::detail
