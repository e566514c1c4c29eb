// Sounds of a room: door knocks, footsteps, clinking glass, typing and machinery hum. The
// impacts are resonant noise hits (add_noise_hit) whose centre frequencies say what was struck:
// a wooden door panel is low, a key cap is high, a glass rings with inharmonic partials.
#include <algorithm>
#include <cmath>

#include "vla/audio/dsp.h"
#include "vla/audio/synth_kinds.h"

namespace vla::audio::detail {

std::vector<float> synth_knock(Rng& rng, int rate) {
  // Knuckles on a door: 2-5 knocks 0.1-0.25 s apart (sometimes "knock-knock ... knock"); each
  // a panel resonance (120-300 Hz) plus a woody mid (500-1200 Hz) decaying in 10-40 ms.
  const int knocks = static_cast<int>(rng.uniform_int(2, 5));
  const double gap = rng.uniform(0.1, 0.25);
  const double panel = rng.uniform(120.0, 300.0), wood = rng.uniform(500.0, 1200.0);
  const double tau = rng.uniform(0.01, 0.04);
  const int pause_after = static_cast<int>(rng.uniform_int(1, knocks));
  std::vector<float> out(clip_samples(knocks * gap + 0.35 + 0.15, rate), 0.0f);
  double t = 0.005;
  for (int k = 0; k < knocks; ++k) {
    const std::size_t at = static_cast<std::size_t>(t * rate);
    const double force = rng.uniform(0.7, 1.0);
    const std::uint64_t noise = rng.next_u64();
    add_noise_hit(out, at, panel, 60.0, force, tau * 2.0, 0.15, noise, rate);
    add_noise_hit(out, at, wood, 300.0, 0.6 * force, tau, 0.08, noise + 1, rate);
    t += gap * rng.uniform(0.9, 1.1) + (k + 1 == pause_after ? rng.uniform(0.1, 0.35) : 0.0);
  }
  dsp::fade_edges(out, rate / 200);
  return out;
}

std::vector<float> synth_footsteps(Rng& rng, int rate) {
  // Walking: a heel thump (60-150 Hz) then a toe scuff (broadband, 2-5 kHz) per step, 0.3-0.6 s
  // apart; hard soles (more scuff) or soft (more thump) by seed.
  const int steps = static_cast<int>(rng.uniform_int(2, 5));
  const double pace = rng.uniform(0.3, 0.6);
  const double hard = rng.uniform(0.2, 1.0);
  const double thump = rng.uniform(60.0, 150.0);
  std::vector<float> out(clip_samples(steps * pace + 0.1, rate), 0.0f);
  for (int s = 0; s < steps; ++s) {
    const double t = 0.01 + s * pace * rng.uniform(0.95, 1.05);
    const std::size_t heel = static_cast<std::size_t>(t * rate);
    const std::size_t toe = heel + static_cast<std::size_t>(rng.uniform(0.04, 0.09) * rate);
    const double force = rng.uniform(0.7, 1.0) * (s % 2 == 0 ? 1.0 : rng.uniform(0.7, 1.0));
    const std::uint64_t noise = rng.next_u64();
    add_noise_hit(out, heel, thump, 80.0, force, 0.03, 0.12, noise, rate);
    add_noise_hit(out, heel, rng.uniform(1500.0, 3000.0), 2000.0, 0.5 * hard * force, 0.006, 0.03,
                  noise + 1, rate);
    add_noise_hit(out, toe, rng.uniform(2000.0, 5000.0), 3000.0, 0.4 * hard * force, 0.012, 0.05,
                  noise + 2, rate);
  }
  dsp::fade_edges(out, rate / 200);
  return out;
}

std::vector<float> synth_glass(Rng& rng, int rate) {
  // Glasses clinking ("cheers"): 1-3 clinks, each two glasses ringing at their own high,
  // inharmonic modes (ratios ~1, 2.3, 4.1 of a wine glass) for 0.1-0.4 s.
  const int clinks = static_cast<int>(rng.uniform_int(1, 3));
  const double gap = rng.uniform(0.2, 0.4);
  const double tau = rng.uniform(0.1, 0.4);
  const double glass_hz[2] = {rng.uniform(1800.0, 3200.0), rng.uniform(1800.0, 3200.0)};
  const double ratios[3] = {1.0, rng.uniform(2.2, 2.4), rng.uniform(3.9, 4.3)};
  std::vector<float> out(clip_samples((clinks - 1) * gap + 4.0 * tau + 0.05, rate), 0.0f);
  for (int c = 0; c < clinks; ++c) {
    const std::size_t at = static_cast<std::size_t>((0.005 + c * gap) * rate);
    const double force = rng.uniform(0.6, 1.0);
    for (double f0 : glass_hz) {
      for (int p = 0; p < 3; ++p) {
        add_decaying_sine(out, at, f0 * ratios[p], force / (1.0 + 1.5 * p), tau / (1.0 + p),
                          rng.uniform(0, 2 * dsp::kPi), rate);
      }
    }
    add_noise_hit(out, at, 5000.0, 3000.0, 0.5 * force, 0.002, 0.01, rng.next_u64(), rate);
  }
  dsp::fade_edges(out, rate / 400);
  return out;
}

std::vector<float> synth_typing(Rng& rng, int rate) {
  // A keyboard: keystrokes at irregular 60-220 ms intervals (bursts of fast typing), each a
  // key-cap click (2-5 kHz, ~5 ms) and the bottoming-out thock (250-600 Hz); the space bar is
  // lower and louder.
  const double duration = rng.uniform(0.6, 1.5);
  const double speed = rng.uniform(0.6, 1.4);
  const double thock = rng.uniform(250.0, 600.0);
  std::vector<float> out(clip_samples(duration, rate), 0.0f);
  for (double t = 0.01; t < duration - 0.05; t += speed * rng.uniform(0.06, 0.22)) {
    const std::size_t at = static_cast<std::size_t>(t * rate);
    const bool space = rng.bernoulli(0.15);
    const double force = rng.uniform(0.5, 1.0);
    const std::uint64_t noise = rng.next_u64();
    add_noise_hit(out, at, rng.uniform(2000.0, 5000.0), 1500.0, force, 0.004, 0.02, noise, rate);
    add_noise_hit(out, at + static_cast<std::size_t>(0.008 * rate), space ? 0.6 * thock : thock,
                  150.0, (space ? 1.2 : 0.6) * force, 0.012, 0.05, noise + 1, rate);
  }
  dsp::fade_edges(out, rate / 200);
  return out;
}

std::vector<float> synth_machinery(Rng& rng, int rate) {
  // An engine or motor: a firing/rotation fundamental 30-140 Hz with many harmonics (random
  // strengths, falling ~1/k), a slow rpm drift, amplitude modulation at the shaft rate and
  // low-passed rumble noise.
  const double f0 = rng.uniform(30.0, 140.0);
  const double drift = rng.uniform(-0.08, 0.08);
  const int harmonics = static_cast<int>(rng.uniform_int(8, 24));
  std::vector<double> amp(harmonics), phase(harmonics);
  for (int k = 0; k < harmonics; ++k) {
    amp[k] = rng.uniform(0.3, 1.0) / (1.0 + k);
    phase[k] = rng.uniform(0, 2 * dsp::kPi);
  }
  const double shaft = f0 / rng.uniform_int(2, 4);
  const double am_depth = rng.uniform(0.05, 0.3);
  const double rumble = rng.uniform(0.2, 0.8);
  const std::uint64_t noise_seed = rng.next_u64();
  std::vector<float> out(clip_samples(rng.uniform(1.0, 1.5), rate), 0.0f);
  dsp::OnePole lp1, lp2;  // 12 dB/octave: a rumble, not a hiss over the harmonics
  double theta = 0.0;
  const double n = static_cast<double>(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double f = f0 * (1.0 + drift * i / n);
    theta += 2.0 * dsp::kPi * f / rate;
    double y = 0.0;
    for (int k = 0; k < harmonics && (k + 1) * f < 0.45 * rate; ++k) {
      y += amp[k] * std::sin((k + 1) * theta + phase[k]);
    }
    y *= 1.0 + am_depth * std::sin(theta * shaft / f0);
    const float noise = static_cast<float>(dsp::hash_uniform(noise_seed, 0, i));
    y += rumble * 6.0 * lp2.step(lp1.step(noise, 250.0, rate), 250.0, rate);
    out[i] = static_cast<float>(y);
  }
  dsp::fade_edges(out, rate / 20);
  return out;
}

}  // namespace vla::audio::detail
