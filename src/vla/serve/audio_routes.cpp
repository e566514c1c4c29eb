#include "vla/serve/audio_routes.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "vla/audio/sound.h"
#include "vla/audio/spectrogram.h"
#include "vla/core/error.h"
#include "vla/serve/episode_view_json.h"
#include "vla/serve/json_body.h"
#include "vla/sim/sound_kinds.h"
#include "vla/sim/world.h"

namespace vla::serve {
namespace {

constexpr int kMelHop = 320;  // 20 ms frames: 51 per second, enough to see onsets
constexpr double kDbLo = -30.0, kDbHi = 40.0;

Response no_store_json(const nlohmann::json& j) {
  Response r = json_value_response(j);
  r.headers["Cache-Control"] = "no-store";
  return r;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string known_kinds() {
  return joined(sim::playable_sounds().kinds);
}

nlohmann::json audio_json(const AudioClip& clip, double time_s) {
  nlohmann::json j = {
      {"available", !clip.samples.empty()},
      {"sample_rate_hz", clip.sample_rate_hz},
      {"samples", clip.samples.size()},
      {"duration_s", clip.sample_rate_hz > 0
                         ? static_cast<double>(clip.samples.size()) / clip.sample_rate_hz
                         : 0.0},
      {"time_s", time_s},
      {"db_range", {kDbLo, kDbHi}}};
  double energy = 0.0, peak = 0.0;
  for (float s : clip.samples) {
    energy += static_cast<double>(s) * s;
    peak = std::max(peak, std::abs(static_cast<double>(s)));
  }
  j["rms"] = clip.samples.empty() ? 0.0 : std::sqrt(energy / clip.samples.size());
  j["peak"] = peak;
  nlohmann::json peaks = nlohmann::json::array();
  nlohmann::json db = nlohmann::json::array();
  if (!clip.samples.empty()) {
    for (const auto& p : waveform_peaks(clip.samples, kAudioPeaks)) {
      peaks.push_back({std::round(p[0] * 1e4) / 1e4, std::round(p[1] * 1e4) / 1e4});
    }
    for (const auto& frame : audio::log_mel(clip, kAudioMelBands, 640, kMelHop)) {
      nlohmann::json row = nlohmann::json::array();
      for (float ln_power : frame) row.push_back(std::lround(ln_power * 10.0 / std::log(10.0)));
      db.push_back(std::move(row));
    }
  }
  j["peaks"] = std::move(peaks);
  j["mel"] = {{"bands", kAudioMelBands},
              {"frames", db.size()},
              {"hop_s", clip.sample_rate_hz > 0 ? double(kMelHop) / clip.sample_rate_hz : 0.0},
              {"db", std::move(db)}};
  return j;
}

Response get_audio(const runtime::Session& session) {
  const std::shared_ptr<runtime::Robot> robot = session.robot();
  const AudioClip clip = robot->audio();
  return no_store_json(audio_json(clip, robot->status().time_s));
}

Response get_sounds(const runtime::Session& session) {
  sim::PlayableSounds playable = sim::playable_sounds();
  if (!session.config().robot.speech_bank.empty()) {  // the robot plays speech from its bank
    const std::string speech = audio::to_string(audio::SoundKind::kSpeech);
    auto& left_out = playable.unplayable;
    if (const auto it = std::find(left_out.begin(), left_out.end(), speech); it != left_out.end()) {
      left_out.erase(it);
      playable.kinds.push_back(speech);
      playable.distractors.push_back(speech);
    }
  }
  bool microphone = false;
  try {
    microphone = session.config().sim_world().features().audio;
  } catch (const Error&) {
    microphone = !session.robot()->audio().samples.empty();  // not a registered world
  }
  return no_store_json({{"kinds", playable.kinds},
                        {"cue", audio::to_string(audio::SoundKind::kBell)},
                        {"distractors", playable.distractors},
                        {"unplayable", playable.unplayable},
                        {"microphone", microphone}});
}

Response post_sound(const runtime::Session& session, const Request& request) {
  const nlohmann::json j = parse_json_object(request.body, {"kind", "gain"});
  const auto kind = j.find("kind");
  if (kind == j.end() || !kind->is_string()) {
    throw_invalid_argument("\"kind\" must be a sound kind name (known: " + known_kinds() + ")");
  }
  const std::string name = kind->get<std::string>();
  const sim::PlayableSounds& playable = sim::playable_sounds();
  // Speech is not synthesised: the robot plays it from its speech bank, or refuses (422) saying
  // one is needed (robot.speech_bank).
  const bool speech = name == audio::to_string(audio::SoundKind::kSpeech);
  if (!speech &&
      std::find(playable.kinds.begin(), playable.kinds.end(), name) == playable.kinds.end()) {
    const bool known = std::find(playable.unplayable.begin(), playable.unplayable.end(), name) !=
                       playable.unplayable.end();
    throw_invalid_argument((known ? "sound kind '" + name + "' cannot be played into a microphone"
                                  : "unknown sound kind '" + name + "'") +
                           "; known: " + known_kinds());
  }
  double gain = 0.5;
  if (const auto g = j.find("gain"); g != j.end()) {
    if (!g->is_number()) throw_invalid_argument("\"gain\" must be a number in (0, 1]");
    gain = g->get<double>();
  }
  if (!(gain > 0.0 && gain <= 1.0)) throw_invalid_argument("\"gain\" must be in (0, 1]");
  const std::shared_ptr<runtime::Robot> robot = session.robot();
  robot->play_sound(name, gain);
  return no_store_json(
      {{"ok", true}, {"kind", name}, {"gain", gain}, {"time_s", robot->status().time_s}});
}

}  // namespace

void add_audio_routes(Router& router, std::shared_ptr<runtime::Session> session) {
  auto guarded = [session](auto body) {
    return [session, body](const Request& request) -> Response {
      if (!session) {
        return error_response(404, "this server runs without a robot session (policy server only)");
      }
      return body(*session, request);
    };
  };
  router.add({"GET", "/v1/audio",
              guarded([](const runtime::Session& s, const Request&) { return get_audio(s); }),
              false, true});
  router.add({"GET", "/v1/sounds",
              guarded([](const runtime::Session& s, const Request&) { return get_sounds(s); }),
              false, true});
  router.add({"POST", "/v1/sound", guarded(post_sound), false, true});
}

}  // namespace vla::serve
