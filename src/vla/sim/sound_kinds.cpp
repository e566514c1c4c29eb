#include "vla/sim/sound_kinds.h"

#include <algorithm>
#include <cmath>

#include "vla/core/error.h"

#if VLA_SIM_HAS_AUDIO
#include "vla/audio/sound.h"
#include "vla/audio/synth.h"
#endif

namespace vla::sim {
namespace {

PlayableSounds find_playable() {
  PlayableSounds p;
#if VLA_SIM_HAS_AUDIO
  for (audio::SoundKind k : audio::all_sound_kinds()) {
    const std::string name = audio::to_string(k);
    bool audible = false;
    try {
      const std::vector<float> wave = audio::synthesize(k, 1);
      audible = std::any_of(wave.begin(), wave.end(), [](float s) { return std::abs(s) > 0; });
    } catch (const Error&) {
      audible = false;  // not synthesised (speech)
    }
    if (!audible) {
      p.unplayable.push_back(name);
      continue;
    }
    p.kinds.push_back(name);
    if (audio::is_distractor(k)) p.distractors.push_back(name);
  }
#endif
  return p;
}

}  // namespace

const PlayableSounds& playable_sounds() {
  static const PlayableSounds p = find_playable();
  return p;
}

}  // namespace vla::sim
