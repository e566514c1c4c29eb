#include "vla/audio/microphone.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "vla/audio/synth.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

std::int64_t to_sample(double time_s, int rate) {
  return static_cast<std::int64_t>(std::llround(time_s * rate));
}

}  // namespace

Microphone::Microphone(std::uint64_t seed, std::vector<SoundEvent> events, float noise_level,
                       double window_s, int sample_rate_hz,
                       std::shared_ptr<const SpeechBank> speech)
    : seed_(seed),
      events_(std::move(events)),
      noise_level_(noise_level),
      window_s_(window_s),
      sample_rate_hz_(sample_rate_hz) {
  if (sample_rate_hz < 4000 || sample_rate_hz > 192000) {
    throw_invalid_argument("audio::Microphone: sample_rate_hz " + std::to_string(sample_rate_hz) +
                           " is outside 4000..192000");
  }
  if (!(window_s > 0.0) || !std::isfinite(window_s) || window_s > 600.0) {
    throw_invalid_argument("audio::Microphone: window_s must be in (0, 600] s, got " +
                           std::to_string(window_s));
  }
  if (!(noise_level >= 0.0f) || !std::isfinite(noise_level)) {
    throw_invalid_argument("audio::Microphone: noise_level must be finite and >= 0, got " +
                           std::to_string(noise_level));
  }
  // Every waveform is synthesized once: windows are then cheap cuts of a fixed signal.
  for (std::size_t i = 0; i < events_.size(); ++i) {
    const SoundEvent& e = events_[i];
    if (!std::isfinite(e.start_s) || !std::isfinite(e.gain)) {
      throw_invalid_argument("audio::Microphone: event " + std::to_string(i) + " (" +
                             to_string(e.kind) + ") has a non-finite start_s or gain");
    }
    std::vector<float> s;
    if (e.kind == SoundKind::kSpeech) {
      if (!speech) {
        throw Error(ErrorCategory::kUnsupported,
                    "audio::Microphone: event " + std::to_string(i) +
                        " is speech, which needs a speech bank (`vla sounds --speech N --out "
                        "DIR` writes DIR/speech_bank; give it with --speech-bank DIR)");
      }
      s = speech_waveform(*speech, e.seed, sample_rate_hz_);
    } else {
      s = synthesize(e.kind, e.seed, sample_rate_hz_);
    }
    for (float& v : s) v *= e.gain;
    starts_.push_back(to_sample(e.start_s, sample_rate_hz_));
    sounds_.push_back(std::move(s));
  }
}

std::vector<float> Microphone::segment(std::int64_t first, std::int64_t n) const {
  std::vector<float> out(static_cast<std::size_t>(std::max<std::int64_t>(n, 0)), 0.0f);
  if (n <= 0) return out;
  // The signal starts at sample 0; everything before is silence.
  const std::int64_t lo = std::max<std::int64_t>(first, 0);
  const std::int64_t hi = first + n;
  if (hi <= lo) return out;
  if (noise_level_ > 0.0f) {
    const std::vector<float> noise = room_noise_segment(
        seed_, static_cast<std::size_t>(lo), static_cast<std::size_t>(hi - lo), noise_level_);
    std::copy(noise.begin(), noise.end(), out.begin() + (lo - first));
  }
  for (std::size_t e = 0; e < sounds_.size(); ++e) {
    const std::int64_t s0 = starts_[e];
    const std::int64_t s1 = s0 + static_cast<std::int64_t>(sounds_[e].size());
    const std::int64_t a = std::max({lo, s0}), b = std::min(hi, s1);
    for (std::int64_t i = a; i < b; ++i) out[i - first] += sounds_[e][i - s0];
  }
  for (float& v : out) v = std::clamp(v, -1.0f, 1.0f);
  return out;
}

AudioClip Microphone::window(double time_s) const {
  if (!std::isfinite(time_s)) {
    throw_invalid_argument("audio::Microphone::window: time_s is not finite");
  }
  const std::int64_t n = to_sample(window_s_, sample_rate_hz_);
  const std::int64_t end = to_sample(time_s, sample_rate_hz_);
  AudioClip clip;
  clip.sample_rate_hz = sample_rate_hz_;
  clip.samples = segment(end - n, n);
  return clip;
}

AudioClip Microphone::render(double duration_s) const {
  if (!std::isfinite(duration_s) || duration_s < 0.0 || duration_s > 24.0 * 3600.0) {
    throw_invalid_argument("audio::Microphone::render: duration_s must be in [0, 86400] s, got " +
                           std::to_string(duration_s));
  }
  AudioClip clip;
  clip.sample_rate_hz = sample_rate_hz_;
  clip.samples = segment(0, to_sample(duration_s, sample_rate_hz_));
  return clip;
}

}  // namespace vla::audio
