// Man-made signals: alarm beeps, sirens, whistles and phone rings. All are loud, stable tones
// with an on/off or sweeping pattern, which is what makes them attention-grabbing (and what
// the alignment stage must learn to name apart).
#include <algorithm>
#include <cmath>

#include "vla/audio/dsp.h"
#include "vla/audio/synth_kinds.h"

namespace vla::audio::detail {
namespace {

// A tone with odd harmonics (square-ish, like a piezo buzzer) up to `harmonics`.
double buzzer(double phase, int harmonics) {
  double y = 0.0;
  for (int k = 1; k <= 2 * harmonics - 1; k += 2) y += std::sin(k * phase) / k;
  return y;
}

}  // namespace

std::vector<float> synth_alarm(Rng& rng, int rate) {
  const double f = rng.uniform(1800.0, 4000.0);
  const double on = rng.uniform(0.06, 0.15);
  const double period = on + rng.uniform(0.05, 0.15);
  const int beeps = static_cast<int>(rng.uniform_int(3, 8));
  // Some alarms beep in pairs or triplets with a longer pause between the groups.
  const int group = static_cast<int>(rng.uniform_int(1, 3));
  const double pause = group > 1 ? rng.uniform(0.15, 0.3) : 0.0;
  const int harmonics = f * 5 < 0.45 * rate ? 3 : 1;
  std::vector<float> out(clip_samples(beeps * period + (beeps / group) * pause, rate), 0.0f);
  double t0 = 0.0;
  for (int b = 0; b < beeps; ++b) {
    const std::size_t s0 = static_cast<std::size_t>(t0 * rate);
    const std::size_t len = static_cast<std::size_t>(on * rate);
    for (std::size_t i = 0; i < len && s0 + i < out.size(); ++i) {
      const double t = static_cast<double>(i) / rate;
      const double edge = std::min({1.0, t / 0.002, (on - t) / 0.002});
      out[s0 + i] = static_cast<float>(edge * buzzer(2.0 * dsp::kPi * f * t, harmonics));
    }
    t0 += period + ((b + 1) % group == 0 ? pause : 0.0);
  }
  dsp::fade_edges(out, rate / 200);  // the length cap may cut a beep
  return out;
}

std::vector<float> synth_siren(Rng& rng, int rate) {
  // Three patterns: wail (slow sweep), yelp (fast sweep), hi-lo (two alternating tones).
  const int pattern = static_cast<int>(rng.uniform_int(0, 2));
  const double lo = rng.uniform(500.0, 800.0), hi = lo * rng.uniform(1.6, 2.2);
  const double period = pattern == 0   ? rng.uniform(1.0, 2.0)
                        : pattern == 1 ? rng.uniform(0.15, 0.3)
                                       : rng.uniform(0.6, 1.0);
  const double offset = rng.uniform(0.0, 1.0);
  std::vector<float> out(clip_samples(rng.uniform(1.2, 1.5), rate), 0.0f);
  double phase = 0.0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double u = std::fmod(static_cast<double>(i) / rate / period + offset, 1.0);
    double f;
    if (pattern == 2) {
      f = u < 0.5 ? hi : lo;
    } else {
      f = lo + (hi - lo) * (0.5 - 0.5 * std::cos(2.0 * dsp::kPi * u));
    }
    phase += 2.0 * dsp::kPi * f / rate;
    double y = std::sin(phase) + 0.4 * std::sin(2 * phase);
    if (3 * hi < 0.45 * rate) y += 0.2 * std::sin(3 * phase);
    out[i] = static_cast<float>(y);
  }
  dsp::fade_edges(out, rate / 20);
  return out;
}

std::vector<float> synth_whistle(Rng& rng, int rate) {
  // A pea whistle (fast warble from the pea) or a human whistle (a pure tone with vibrato and
  // a small glide), both over a little breath noise.
  const bool pea = rng.bernoulli(0.5);
  const double f = pea ? rng.uniform(2500.0, 3800.0) : rng.uniform(1000.0, 2500.0);
  const double wobble_hz = pea ? rng.uniform(25.0, 45.0) : rng.uniform(4.0, 7.0);
  const double depth = pea ? rng.uniform(0.03, 0.06) : rng.uniform(0.005, 0.015);
  const double glide = pea ? 0.0 : rng.uniform(-0.15, 0.15);
  const double duration = rng.uniform(0.3, 1.2);
  const std::uint64_t breath_seed = rng.next_u64();
  std::vector<float> out(clip_samples(duration, rate), 0.0f);
  dsp::Resonator breath;
  double phase = 0.0;
  const double n = static_cast<double>(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double t = static_cast<double>(i) / rate;
    const double fi =
        f * (1.0 + glide * i / n) * (1.0 + depth * std::sin(2 * dsp::kPi * wobble_hz * t));
    phase += 2.0 * dsp::kPi * fi / rate;
    const double am = pea ? 0.75 + 0.25 * std::sin(2 * dsp::kPi * wobble_hz * t) : 1.0;
    const double noise =
        breath.step(static_cast<float>(dsp::hash_uniform(breath_seed, 0, i)), fi, 400.0, rate);
    out[i] = static_cast<float>(am * std::sin(phase) + 0.8 * noise);
  }
  dsp::fade_edges(out, rate / 40);
  return out;
}

std::vector<float> synth_phone_ring(Rng& rng, int rate) {
  // Either the dual-tone ring of a landline (two tones 40-60 Hz apart, beating) or an
  // electronic trill (a carrier switching between two pitches at 15-25 Hz), in bursts.
  const bool dual = rng.bernoulli(0.5);
  const double f1 = dual ? rng.uniform(400.0, 480.0) : rng.uniform(900.0, 1300.0);
  const double f2 = dual ? f1 + rng.uniform(40.0, 60.0) : f1 * rng.uniform(1.2, 1.4);
  const double trill_hz = rng.uniform(15.0, 25.0);
  const double on = rng.uniform(0.35, 0.8);
  const double off = rng.uniform(0.15, 0.4);
  std::vector<float> out(clip_samples(rng.uniform(1.0, 1.5), rate), 0.0f);
  double phase = 0.0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double t = static_cast<double>(i) / rate;
    const double u = std::fmod(t, on + off);
    if (u >= on) continue;
    const double edge = std::min({1.0, u / 0.005, (on - u) / 0.005});
    double y;
    if (dual) {
      y = 0.5 * (std::sin(2 * dsp::kPi * f1 * t) + std::sin(2 * dsp::kPi * f2 * t));
    } else {
      phase += 2.0 * dsp::kPi * (std::sin(2 * dsp::kPi * trill_hz * t) > 0 ? f1 : f2) / rate;
      y = buzzer(phase, 2);
    }
    out[i] = static_cast<float>(edge * y);
  }
  dsp::fade_edges(out, rate / 200);  // the clip may end inside a burst
  return out;
}

}  // namespace vla::audio::detail
