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
  std::vector<float> out;
  switch (kind) {
    case SoundKind::kBell:
      out = detail::synth_bell(rng, sample_rate_hz);
      break;
    case SoundKind::kPiano:
      out = detail::synth_piano(rng, sample_rate_hz);
      break;
    case SoundKind::kBark:
      out = detail::synth_bark(rng, sample_rate_hz);
      break;
    case SoundKind::kClap:
      out = detail::synth_clap(rng, sample_rate_hz);
      break;
    case SoundKind::kBabble:
      out = detail::synth_babble(rng, sample_rate_hz);
      break;
    default:
      throw_invalid_argument("audio::synthesize: unknown SoundKind");
  }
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
