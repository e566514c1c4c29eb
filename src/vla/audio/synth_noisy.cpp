// The broadband distractors: dog-bark-like bursts, hand claps and speech-like babble. All are
// noise shaped in time and frequency; none has the narrow stable peaks of a bell.
#include <algorithm>
#include <array>
#include <cmath>

#include "vla/audio/dsp.h"
#include "vla/audio/synth_kinds.h"

namespace vla::audio::detail {
namespace {

// Formant targets (F1, F2, F3 in Hz) of a few vowels, for babble.
constexpr std::array<std::array<double, 3>, 6> kVowels = {{
    {730, 1090, 2440},  // a
    {530, 1840, 2480},  // e
    {270, 2290, 3010},  // i
    {570, 840, 2410},   // o
    {300, 870, 2240},   // u
    {660, 1720, 2410},  // ae
}};

}  // namespace

std::vector<float> synth_bark(Rng& rng, int rate) {
  const int bursts = static_cast<int>(rng.uniform_int(1, 3));
  std::vector<double> starts, lengths;
  double t = 0.01;
  for (int b = 0; b < bursts; ++b) {
    starts.push_back(t);
    lengths.push_back(rng.uniform(0.08, 0.18));
    t += lengths.back() + rng.uniform(0.1, 0.25);
  }
  const double duration = std::min(1.5, starts.back() + lengths.back() + 0.05);
  const std::size_t n = static_cast<std::size_t>(duration * rate);
  std::vector<float> out(n, 0.0f);
  const std::uint64_t noise_seed = rng.next_u64();
  for (int b = 0; b < bursts; ++b) {
    // Formants glide down during the burst (the "wuf"); a fast growl modulates the noise.
    const double f1a = rng.uniform(700, 1000), f1b = f1a * rng.uniform(0.6, 0.8);
    const double f2a = rng.uniform(1400, 2000), f2b = f2a * rng.uniform(0.7, 0.9);
    const double growl_hz = rng.uniform(25, 60);
    const double attack = 0.006;
    dsp::Resonator r1, r2;
    const std::size_t s0 = static_cast<std::size_t>(starts[b] * rate);
    const std::size_t len = static_cast<std::size_t>(lengths[b] * rate);
    for (std::size_t i = 0; i < len && s0 + i < n; ++i) {
      const double tt = static_cast<double>(i) / rate;
      const double u = tt / lengths[b];
      const double env = std::min(1.0, tt / attack) * std::exp(-3.0 * u);
      const double growl = 0.6 + 0.4 * std::sin(2.0 * dsp::kPi * growl_hz * tt);
      const double x = dsp::hash_uniform(noise_seed, b, i) * env * growl;
      const double y = r1.step(x, f1a + (f1b - f1a) * u, 220.0, rate) +
                       0.7 * r2.step(x, f2a + (f2b - f2a) * u, 300.0, rate);
      out[s0 + i] += static_cast<float>(y);
    }
  }
  dsp::fade_edges(out, rate / 200);
  return out;
}

std::vector<float> synth_clap(Rng& rng, int rate) {
  const int claps = static_cast<int>(rng.uniform_int(1, 4));
  const double spacing = rng.uniform(0.15, 0.35);
  const double duration = std::min(1.5, spacing * (claps - 1) + 0.12);
  const std::size_t n = static_cast<std::size_t>(duration * rate);
  std::vector<float> out(n, 0.0f);
  const std::uint64_t noise_seed = rng.next_u64();
  for (int c = 0; c < claps; ++c) {
    // A clap is a few hand impacts within ~20 ms, each a noise spike through a broad resonance.
    const double centre = rng.uniform(900, 2500);
    const double tau = rng.uniform(0.012, 0.035);
    const double gain = rng.uniform(0.7, 1.0);
    const int impacts = static_cast<int>(rng.uniform_int(2, 4));
    dsp::Resonator res;
    const std::size_t s0 = static_cast<std::size_t>(c * spacing * rate);
    std::vector<double> impact_at;
    for (int k = 0; k < impacts; ++k) impact_at.push_back(rng.uniform(0.0, 0.02));
    const std::size_t len = static_cast<std::size_t>(0.12 * rate);
    for (std::size_t i = 0; i < len && s0 + i < n; ++i) {
      const double tt = static_cast<double>(i) / rate;
      double env = 0.0;
      for (double a : impact_at) {
        if (tt >= a) env += std::exp(-(tt - a) / tau);
      }
      const double x = dsp::hash_uniform(noise_seed, c, i) * env * gain;
      out[s0 + i] += static_cast<float>(res.step(x, centre, 1500.0, rate) + 0.2 * x);
    }
  }
  return out;
}

std::vector<float> synth_babble(Rng& rng, int rate) {
  // Whispered syllables: noise through three formant resonators that glide from vowel to vowel,
  // with a syllable-rate loudness envelope.
  const double duration = rng.uniform(0.6, 1.5);
  const std::size_t n = static_cast<std::size_t>(duration * rate);
  std::vector<float> out(n, 0.0f);
  std::vector<double> syl_start = {0.0};
  while (syl_start.back() < duration)
    syl_start.push_back(syl_start.back() + rng.uniform(0.12, 0.25));
  std::vector<std::array<double, 3>> targets;
  for (std::size_t s = 0; s < syl_start.size(); ++s) {
    auto v = kVowels[rng.uniform_int(0, kVowels.size() - 1)];
    for (double& f : v) f *= rng.uniform(0.9, 1.15);  // different talkers
    targets.push_back(v);
  }
  const std::uint64_t noise_seed = rng.next_u64();
  std::array<dsp::Resonator, 3> formants;
  const double bandwidths[3] = {120.0, 150.0, 200.0};
  const double weights[3] = {1.0, 0.7, 0.4};
  std::size_t s = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate;
    while (s + 2 < syl_start.size() && t >= syl_start[s + 1]) ++s;
    const double u = std::clamp((t - syl_start[s]) / (syl_start[s + 1] - syl_start[s]), 0.0, 1.0);
    const double loud = std::pow(std::sin(dsp::kPi * u), 2.0);
    const double x = dsp::hash_uniform(noise_seed, 0, i) * loud;
    double y = 0.0;
    for (int f = 0; f < 3; ++f) {
      // Glide toward the next syllable's vowel in the second half of this one.
      const double glide = std::max(0.0, 2.0 * u - 1.0);
      const double fc = targets[s][f] + (targets[s + 1][f] - targets[s][f]) * glide;
      y += weights[f] * formants[f].step(x, fc, bandwidths[f], rate);
    }
    out[i] = static_cast<float>(y);
  }
  dsp::fade_edges(out, rate / 100);
  return out;
}

}  // namespace vla::audio::detail
