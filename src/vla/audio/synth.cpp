#include "vla/audio/synth.h"

#include <cmath>
#include <string>

#include "vla/audio/dsp.h"
#include "vla/audio/synth_kinds.h"
#include "vla/core/error.h"
#include "vla/core/rng.h"

namespace vla::audio {

std::vector<float> synthesize(SoundKind kind, std::uint64_t seed, int sample_rate_hz) {
  if (sample_rate_hz < 4000 || sample_rate_hz > 192000) {
    throw_invalid_argument("audio::synthesize: sample_rate_hz " + std::to_string(sample_rate_hz) +
                           " is outside 4000..192000");
  }
  // A stream per kind: the same seed gives unrelated bell and piano draws.
  Rng rng(mix_seed(seed, 0xA0D10 + static_cast<std::uint64_t>(kind)));
  using Synth = std::vector<float> (*)(Rng&, int);
  Synth synth = nullptr;
  switch (kind) {
    case SoundKind::kBell:
      synth = detail::synth_bell;
      break;
    case SoundKind::kPiano:
      synth = detail::synth_piano;
      break;
    case SoundKind::kBark:
      synth = detail::synth_bark;
      break;
    case SoundKind::kClap:
      synth = detail::synth_clap;
      break;
    case SoundKind::kBabble:
      synth = detail::synth_babble;
      break;
    case SoundKind::kBicycleBell:
      synth = detail::synth_bicycle_bell;
      break;
    case SoundKind::kDoorbell:
      synth = detail::synth_doorbell;
      break;
    case SoundKind::kChurchBell:
      synth = detail::synth_church_bell;
      break;
    case SoundKind::kKnock:
      synth = detail::synth_knock;
      break;
    case SoundKind::kAlarm:
      synth = detail::synth_alarm;
      break;
    case SoundKind::kSiren:
      synth = detail::synth_siren;
      break;
    case SoundKind::kWater:
      synth = detail::synth_water;
      break;
    case SoundKind::kMachinery:
      synth = detail::synth_machinery;
      break;
    case SoundKind::kWhistle:
      synth = detail::synth_whistle;
      break;
    case SoundKind::kFootsteps:
      synth = detail::synth_footsteps;
      break;
    case SoundKind::kGlass:
      synth = detail::synth_glass;
      break;
    case SoundKind::kWind:
      synth = detail::synth_wind;
      break;
    case SoundKind::kRain:
      synth = detail::synth_rain;
      break;
    case SoundKind::kTyping:
      synth = detail::synth_typing;
      break;
    case SoundKind::kPhoneRing:
      synth = detail::synth_phone_ring;
      break;
    case SoundKind::kSilence:
      // A label, not a sound: one second of nothing, so that a silence event adds no signal.
      return std::vector<float>(static_cast<std::size_t>(sample_rate_hz), 0.0f);
    case SoundKind::kSpeech:
      throw_invalid_argument(
          "audio::synthesize: speech is not synthesised; it is real speech rendered by "
          "espeak-ng into a speech bank (speech_bank.h, `vla sounds --speech N`)");
  }
  if (synth == nullptr) throw_invalid_argument("audio::synthesize: unknown SoundKind");
  std::vector<float> out = synth(rng, sample_rate_hz);
  dsp::normalize_peak(out);
  return out;
}

std::vector<float> room_noise(std::uint64_t seed, std::size_t n, float level) {
  return room_noise_segment(seed, 0, n, level);
}

std::vector<float> room_noise_segment(std::uint64_t seed, std::size_t first, std::size_t n,
                                      float level) {
  // Voss-McCartney pink noise: row k holds a random value for 2^k samples, so each row is
  // low-passed at rate / 2^k and their sum falls off ~1/f. Rows are hashes of (row, index >> k):
  // any sample can be computed on its own. Higher rows weigh a little more (a brownish tilt, like
  // ventilation rumble); a weak white row adds hiss.
  constexpr int kRows = 12;
  double weights[kRows];
  double var = 0.0;
  for (int k = 0; k < kRows; ++k) {
    weights[k] = 1.0 + 0.08 * k;
    var += weights[k] * weights[k] / 3.0;  // uniform [-1, 1) has variance 1/3
  }
  const double white = 0.3;
  var += white * white / 3.0;
  const double scale = level / std::sqrt(var);
  std::vector<float> out(n);
  double row_value[kRows];
  std::uint64_t row_block[kRows];
  for (int k = 0; k < kRows; ++k) {
    row_block[k] = (static_cast<std::uint64_t>(first) >> k);
    row_value[k] = dsp::hash_uniform(seed, k, row_block[k]);
  }
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint64_t i = first + j;
    double sum = white * dsp::hash_uniform(seed, kRows, i);
    for (int k = 0; k < kRows; ++k) {
      const std::uint64_t block = i >> k;
      if (block != row_block[k]) {
        row_block[k] = block;
        row_value[k] = dsp::hash_uniform(seed, k, block);
      }
      sum += weights[k] * row_value[k];
    }
    out[j] = static_cast<float>(sum * scale);
  }
  return out;
}

}  // namespace vla::audio
