// Water, wind and rain: textures rather than events. Water's signature is bubbles (Minnaert
// resonances: short sines that rise in pitch as they decay); wind is low noise through a
// slowly wandering resonance with gusts; rain is a dense spray of tiny high drop impacts.
#include <algorithm>
#include <cmath>

#include "vla/audio/dsp.h"
#include "vla/audio/synth_kinds.h"

namespace vla::audio::detail {
namespace {

// A bubble: a sine at f rising by `rise` (fraction) over its 5-25 ms life, decaying fast.
void add_bubble(std::vector<float>& out, std::size_t at, double f, double amp, double tau,
                double rise, int rate) {
  double phase = 0.0;
  const std::size_t len = static_cast<std::size_t>(6.0 * tau * rate);
  for (std::size_t i = 0; i < len && at + i < out.size(); ++i) {
    const double t = static_cast<double>(i) / rate;
    const double fi = f * (1.0 + rise * t / (6.0 * tau));
    if (fi >= 0.45 * rate) break;
    phase += 2.0 * dsp::kPi * fi / rate;
    out[at + i] +=
        static_cast<float>(amp * std::min(1.0, i / 8.0) * std::exp(-t / tau) * std::sin(phase));
  }
}

}  // namespace

std::vector<float> synth_water(Rng& rng, int rate) {
  // A running tap (dense bubbles over band-passed splash noise) or dripping (a few drops, each
  // one bubble with a plop).
  const bool running = rng.bernoulli(0.6);
  const double duration = running ? rng.uniform(1.0, 1.5) : rng.uniform(0.5, 1.5);
  std::vector<float> out(clip_samples(duration, rate), 0.0f);
  const double per_s = running ? rng.uniform(80.0, 250.0) : rng.uniform(2.0, 5.0);
  const double f_lo = running ? 500.0 : 700.0, f_hi = running ? 3000.0 : 1800.0;
  for (double t = rng.uniform(0.0, 1.0 / per_s); t < duration - 0.03;
       t += -std::log(1.0 - rng.uniform(0.0, 0.999)) / per_s) {
    const double f = f_lo * std::pow(f_hi / f_lo, rng.uniform(0.0, 1.0));
    const double tau = running ? rng.uniform(0.003, 0.01) : rng.uniform(0.01, 0.025);
    add_bubble(out, static_cast<std::size_t>(t * rate), f, rng.uniform(0.3, 1.0), tau,
               rng.uniform(0.1, 0.6), rate);
  }
  if (running) {
    const std::uint64_t noise_seed = rng.next_u64();
    const double centre = rng.uniform(1000.0, 3000.0), level = rng.uniform(0.3, 0.8);
    dsp::Resonator splash;
    for (std::size_t i = 0; i < out.size(); ++i) {
      const float x = static_cast<float>(dsp::hash_uniform(noise_seed, 0, i));
      out[i] += static_cast<float>(level * 3.0 * splash.step(x, centre, 2000.0, rate));
    }
  }
  dsp::fade_edges(out, rate / 50);
  return out;
}

std::vector<float> synth_wind(Rng& rng, int rate) {
  // Noise through a resonance that wanders between 150 and 900 Hz, with slow gusts (0.3-1.2 Hz)
  // and sometimes a whistling edge (a narrow resonance, as wind over a gap).
  const double duration = rng.uniform(1.0, 1.5);
  const double gust_hz = rng.uniform(0.3, 1.2), gust_phase = rng.uniform(0, 2 * dsp::kPi);
  const double centre = rng.uniform(150.0, 500.0), swing = rng.uniform(1.3, 1.8);
  const double howl = rng.bernoulli(0.4) ? rng.uniform(0.2, 0.6) : 0.0;
  const std::uint64_t noise_seed = rng.next_u64();
  std::vector<float> out(clip_samples(duration, rate), 0.0f);
  dsp::Resonator body, edge;
  dsp::OnePole lp;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double t = static_cast<double>(i) / rate;
    const double gust = 0.55 + 0.45 * std::sin(2 * dsp::kPi * gust_hz * t + gust_phase);
    const double fc = centre * std::pow(swing, gust);
    const float x = static_cast<float>(dsp::hash_uniform(noise_seed, 0, i));
    double y = 3.0 * body.step(x, fc, 0.8 * fc, rate) + 2.0 * lp.step(x, 200.0, rate);
    y += howl * 10.0 * edge.step(x, 3.0 * fc, 15.0, rate);
    out[i] = static_cast<float>(gust * y);
  }
  dsp::fade_edges(out, rate / 10);
  return out;
}

std::vector<float> synth_rain(Rng& rng, int rate) {
  // Hundreds of drops a second, each a 1-4 ms high-passed tick, over a soft broadband hiss;
  // heavier rain has more and lower drops.
  const double duration = rng.uniform(1.0, 1.5);
  const double heavy = rng.uniform(0.0, 1.0);
  const double per_s = 200.0 + 800.0 * heavy;
  std::vector<float> out(clip_samples(duration, rate), 0.0f);
  for (double t = 0.0; t < duration; t += -std::log(1.0 - rng.uniform(0.0, 0.999)) / per_s) {
    const std::size_t at = static_cast<std::size_t>(t * rate);
    const double centre = rng.uniform(2500.0 - 1000.0 * heavy, 6000.0);
    add_noise_hit(out, at, std::min(centre, 0.4 * rate), 2500.0, rng.uniform(0.1, 1.0),
                  rng.uniform(0.001, 0.004), 0.015, rng.next_u64(), rate);
  }
  const std::uint64_t noise_seed = rng.next_u64();
  dsp::OnePole lp;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const float x = static_cast<float>(dsp::hash_uniform(noise_seed, 0, i));
    out[i] += static_cast<float>(0.08 * (x - lp.step(x, 1000.0, rate)));
  }
  dsp::fade_edges(out, rate / 10);
  return out;
}

}  // namespace vla::audio::detail
