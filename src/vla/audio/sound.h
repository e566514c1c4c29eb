// Sound kinds and timed sound events: the vocabulary the synthesizer, the microphone and the bell
// task share. A SoundEvent is fully described by (kind, seed, gain, start), so an episode's sound
// track is reproducible from a handful of numbers.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vla::audio {

// Seed 003 records mono audio at 16 kHz; libvla uses that rate everywhere and converts other
// rates on the way in (resample.h, read_wav(path, rate)).
inline constexpr int kSampleRate = 16000;

// The first five are the bell task's sounds (their numbering and synthesis are frozen: recorded
// episodes name them). The rest widen the sound corpus (corpus.h) for audio-text alignment.
// kSpeech is real speech rendered by espeak-ng (speech_bank.h), not synthesised here; kSilence
// is a label only (room noise and nothing else).
enum class SoundKind {
  kBell,
  kPiano,
  kBark,
  kClap,
  kBabble,  // the bell task's five: keep first, in this order
  kBicycleBell,
  kDoorbell,
  kChurchBell,
  kSpeech,
  kKnock,
  kAlarm,
  kSiren,
  kWater,
  kMachinery,
  kWhistle,
  kFootsteps,
  kGlass,
  kWind,
  kRain,
  kTyping,
  kPhoneRing,
  kSilence,
};

// lower_snake names: "bell", "piano", "bark", "clap", "babble", "bicycle_bell", ... "silence".
std::string to_string(SoundKind kind);
// Inverse of to_string; throws vla::Error (kInvalidArgument) listing the known names.
SoundKind parse_sound_kind(const std::string& name);
// Every kind except kBell (plan_bell_episode draws from its own fixed list of the original four).
bool is_distractor(SoundKind kind);
// Every SoundKind, in enum order.
const std::vector<SoundKind>& all_sound_kinds();

// One sound placed on an episode timeline. The waveform is synthesize(kind, seed) (peak 1.0)
// scaled by gain, starting at start_s seconds after reset.
struct SoundEvent {
  SoundKind kind = SoundKind::kBell;
  double start_s = 0.0;
  std::uint64_t seed = 0;
  float gain = 0.5f;
};

}  // namespace vla::audio
