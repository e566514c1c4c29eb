// The sounds a simulated microphone can play (Env::inject_sound, TaskSpec::sounds), by their
// audio::SoundKind names: every kind of audio::all_sound_kinds() that audio::synthesize makes
// into an audible waveform — not kinds it refuses (speech, rendered by espeak-ng into a speech
// bank instead: an env plays it only with EnvOptions::speech_bank) nor labels without sound
// (silence). Kinds the audio module adds join by
// themselves. Empty in a build without vla_audio.
#pragma once

#include <string>
#include <vector>

namespace vla::sim {

struct PlayableSounds {
  std::vector<std::string> kinds;        // in all_sound_kinds() order
  std::vector<std::string> distractors;  // those that are audio::is_distractor
  std::vector<std::string> unplayable;   // known kinds left out
};

// Computed once (a synthesis of each kind) and cached; thread-safe.
const PlayableSounds& playable_sounds();

}  // namespace vla::sim
