// Sound kinds and timed sound events: the vocabulary the synthesizer, the microphone and the bell
// task share. A SoundEvent is fully described by (kind, seed, gain, start), so an episode's sound
// track is reproducible from a handful of numbers.
#pragma once

#include <cstdint>
#include <string>

namespace vla::audio {

// Seed 003 records mono audio; libvla resamples nothing and uses 16 kHz everywhere.
inline constexpr int kSampleRate = 16000;

enum class SoundKind { kBell, kPiano, kBark, kClap, kBabble };

// "bell", "piano", "bark", "clap", "babble".
std::string to_string(SoundKind kind);
// Inverse of to_string; throws vla::Error (kInvalidArgument) listing the known names.
SoundKind parse_sound_kind(const std::string& name);
// Every kind except kBell: the adversarial sounds the bell task must ignore.
bool is_distractor(SoundKind kind);

// One sound placed on an episode timeline. The waveform is synthesize(kind, seed) (peak 1.0)
// scaled by gain, starting at start_s seconds after reset.
struct SoundEvent {
  SoundKind kind = SoundKind::kBell;
  double start_s = 0.0;
  std::uint64_t seed = 0;
  float gain = 0.5f;
};

}  // namespace vla::audio
