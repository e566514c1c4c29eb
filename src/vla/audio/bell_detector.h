// A hand-written bell detector: the ground truth that the synthesized sound set is separable,
// and a baseline to compare learned audio encoders against.
//
// Method: short-time spectra (Blackman-Harris, ~128 ms frames, 75% overlap); in each frame and
// for each bell pitch, every bell partial (bell_partials.h) must stand out as a narrow peak above
// the median of its neighbourhood (47..195 Hz away at 16 kHz). score = the largest, over frames
// and pitches, of the weakest partial's peak-to-neighbourhood ratio in dB; rang = score >=
// kBellThresholdDb. Broadband sounds (claps, barks, babble, noise) have no narrow peaks; piano
// harmonics miss two of the three partials of every bell pitch. Sample rates 16..192 kHz (others
// throw vla::Error kInvalidArgument); an empty clip scores 0.
#pragma once

#include "vla/core/observation.h"

namespace vla::audio {

inline constexpr double kBellThresholdDb = 18.0;

struct BellDetection {
  bool rang = false;
  double score = 0.0;  // dB; see above
};

BellDetection detect_bell(const AudioClip& clip);

}  // namespace vla::audio
