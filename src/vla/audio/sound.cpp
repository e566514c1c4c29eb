#include "vla/audio/sound.h"

#include <array>
#include <utility>

#include "vla/core/error.h"

namespace vla::audio {
namespace {

constexpr std::array<std::pair<SoundKind, const char*>, 22> kNames = {{
    {SoundKind::kBell, "bell"},
    {SoundKind::kPiano, "piano"},
    {SoundKind::kBark, "bark"},
    {SoundKind::kClap, "clap"},
    {SoundKind::kBabble, "babble"},
    {SoundKind::kBicycleBell, "bicycle_bell"},
    {SoundKind::kDoorbell, "doorbell"},
    {SoundKind::kChurchBell, "church_bell"},
    {SoundKind::kSpeech, "speech"},
    {SoundKind::kKnock, "knock"},
    {SoundKind::kAlarm, "alarm"},
    {SoundKind::kSiren, "siren"},
    {SoundKind::kWater, "water"},
    {SoundKind::kMachinery, "machinery"},
    {SoundKind::kWhistle, "whistle"},
    {SoundKind::kFootsteps, "footsteps"},
    {SoundKind::kGlass, "glass"},
    {SoundKind::kWind, "wind"},
    {SoundKind::kRain, "rain"},
    {SoundKind::kTyping, "typing"},
    {SoundKind::kPhoneRing, "phone_ring"},
    {SoundKind::kSilence, "silence"},
}};

}  // namespace

std::string to_string(SoundKind kind) {
  for (const auto& [k, name] : kNames) {
    if (k == kind) return name;
  }
  throw Error(ErrorCategory::kInternal,
              "audio: unknown SoundKind value " + std::to_string(static_cast<int>(kind)));
}

SoundKind parse_sound_kind(const std::string& name) {
  std::string known;
  for (const auto& [k, n] : kNames) {
    if (name == n) return k;
    known += known.empty() ? n : std::string(", ") + n;
  }
  throw_invalid_argument("audio: unknown sound kind '" + name + "' (known: " + known + ")");
}

bool is_distractor(SoundKind kind) {
  return kind != SoundKind::kBell;
}

const std::vector<SoundKind>& all_sound_kinds() {
  static const std::vector<SoundKind> kinds = [] {
    std::vector<SoundKind> all;
    for (const auto& [k, name] : kNames) all.push_back(k);
    return all;
  }();
  return kinds;
}

}  // namespace vla::audio
