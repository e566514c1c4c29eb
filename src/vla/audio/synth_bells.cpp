// The other bells of the corpus: a bicycle bell (high, rapid re-strikes), a doorbell (two
// tuned bars, "ding-dong") and a church bell (low, long, with the hum/prime/tierce partials of a
// tuned bell). Their partials differ from the hand bell's (bell_partials.h) on purpose: an
// audio encoder must tell "a bell" from "a bicycle bell".
#include <array>
#include <cmath>

#include "vla/audio/dsp.h"
#include "vla/audio/synth_kinds.h"

namespace vla::audio::detail {

std::vector<float> synth_bicycle_bell(Rng& rng, int rate) {
  // A small dome struck by a spring hammer: a burst of 2-6 strikes 40-80 ms apart ("brrring"),
  // sometimes twice.
  const double pitch = rng.uniform(2200.0, 3600.0);
  const std::array<double, 3> ratios = {1.0, rng.uniform(1.45, 1.6), rng.uniform(2.0, 2.3)};
  const double tau = rng.uniform(0.12, 0.3);
  const int groups = static_cast<int>(rng.uniform_int(1, 2));
  const int strikes = static_cast<int>(rng.uniform_int(2, 6));
  const double gap = rng.uniform(0.04, 0.08);
  const double group_gap = rng.uniform(0.3, 0.45);
  const double duration = (groups - 1) * group_gap + strikes * gap + 4.0 * tau;
  std::vector<float> out(clip_samples(duration, rate), 0.0f);
  for (int g = 0; g < groups; ++g) {
    for (int s = 0; s < strikes; ++s) {
      const double at = g * group_gap + s * gap + rng.uniform(0.0, 0.008);
      const double force = rng.uniform(0.6, 1.0);
      for (std::size_t p = 0; p < ratios.size(); ++p) {
        add_decaying_sine(out, static_cast<std::size_t>(at * rate), pitch * ratios[p],
                          force / (1.0 + p), tau / (1.0 + 0.7 * p), rng.uniform(0, 2 * dsp::kPi),
                          rate);
      }
    }
  }
  dsp::fade_edges(out, rate / 200);
  return out;
}

std::vector<float> synth_doorbell(Rng& rng, int rate) {
  // Two struck bars a major or minor third apart (or a fourth): the high "ding", then the low
  // "dong". Bars are nearly harmonic (ratios ~1, 2.0, 3.9 with slight stretch).
  const double high = rng.uniform(550.0, 900.0);
  const double intervals[] = {1.26, 1.19, 1.335};
  const double low = high / intervals[rng.uniform_int(0, 2)];
  const double dong_at = rng.uniform(0.35, 0.6);
  const double tau = rng.uniform(0.35, 0.7);
  std::vector<float> out(clip_samples(dong_at + 3.0 * tau, rate), 0.0f);
  const std::array<double, 3> ratios = {1.0, 2.0 * rng.uniform(1.0, 1.01), 3.9};
  const std::array<double, 3> amps = {1.0, 0.35, 0.12};
  const double notes[2][2] = {{high, 0.0}, {low, dong_at}};
  for (const auto& note : notes) {
    for (std::size_t p = 0; p < ratios.size(); ++p) {
      add_decaying_sine(out, static_cast<std::size_t>(note[1] * rate), note[0] * ratios[p], amps[p],
                        tau / (1.0 + p), rng.uniform(0, 2 * dsp::kPi), rate);
    }
  }
  dsp::fade_edges(out, rate / 50);
  return out;
}

std::vector<float> synth_church_bell(Rng& rng, int rate) {
  // A tuned church bell: hum (0.5), prime (1), minor-third tierce (1.2), quint (1.5), nominal
  // (2), then the upper partials, with the hum ringing longest. Low strike note 180-400 Hz;
  // the clip is the first 1.5 s of a much longer ring.
  const double strike = rng.uniform(180.0, 400.0);
  const std::array<double, 7> ratios = {0.5, 1.0, 1.2, 1.5, 2.0, 2.5, 2.67};
  const std::array<double, 7> amps = {0.6, 0.8, 0.7, 0.3, 1.0, 0.4, 0.3};
  const double tau0 = rng.uniform(1.5, 3.0);
  std::vector<float> out(clip_samples(1.5, rate), 0.0f);
  for (std::size_t p = 0; p < ratios.size(); ++p) {
    const double f = strike * ratios[p] * (1.0 + rng.uniform(-0.004, 0.004));
    const double amp = amps[p] * rng.uniform(0.8, 1.2);
    const double tau = tau0 / std::pow(ratios[p] / 0.5, 0.7);
    const double phase = rng.uniform(0, 2 * dsp::kPi);
    add_decaying_sine(out, 0, f, amp, tau, phase, rate);
    // A twin 0.5-2 Hz away: the slow beating of a slightly asymmetric casting.
    add_decaying_sine(out, 0, f + rng.uniform(0.5, 2.0), 0.3 * amp, tau, phase, rate);
  }
  // The clapper's strike: a short noise hit with a metallic centre.
  add_noise_hit(out, 0, strike * 4.0, 800.0, 2.0, 0.004, 0.02, rng.next_u64(), rate);
  dsp::fade_edges(out, rate / 10);
  return out;
}

}  // namespace vla::audio::detail
