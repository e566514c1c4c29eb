// Microphone: the simulated sound stream of one episode, cut into windows for observations.
//
// Contract: the signal is room noise (from `seed`, RMS ~ noise_level) plus every event's waveform
// (synthesize(kind, seed) * gain, starting at start_s; for speech, which is not synthesised, an
// utterance of the speech bank picked by the event seed, speech_waveform), zero before t = 0,
// clipped to [-1, 1]. A speech event without a bank throws vla::Error (kUnsupported) saying a
// speech bank is needed.
// Sample i sits at time i / sample_rate_hz; a window ending at time t holds samples
// [round(t * rate) - n, round(t * rate)) with n = round(window_s * rate). The object is immutable
// after construction: window() and render() are const, thread-safe and deterministic whatever
// was asked before. Throws vla::Error (kInvalidArgument) on a non-positive window or rate, a
// negative noise level, or an event with non-finite start.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "vla/audio/sound.h"
#include "vla/audio/speech_bank.h"
#include "vla/core/observation.h"

namespace vla::audio {

class Microphone {
 public:
  Microphone(std::uint64_t seed, std::vector<SoundEvent> events, float noise_level = 0.01f,
             double window_s = 1.0, int sample_rate_hz = kSampleRate,
             std::shared_ptr<const SpeechBank> speech = nullptr);

  // The last window_s seconds of signal ending at time_s (zeros before t = 0).
  AudioClip window(double time_s) const;
  // The whole signal from 0 to duration_s (for WAV export of an episode).
  AudioClip render(double duration_s) const;

  const std::vector<SoundEvent>& events() const { return events_; }
  int sample_rate_hz() const { return sample_rate_hz_; }
  double window_s() const { return window_s_; }

 private:
  // Samples [first, first + n) of the signal; negative indices are silence.
  std::vector<float> segment(std::int64_t first, std::int64_t n) const;

  std::uint64_t seed_;
  std::vector<SoundEvent> events_;
  float noise_level_;
  double window_s_;
  int sample_rate_hz_;
  std::vector<std::int64_t> starts_;        // first sample of each event
  std::vector<std::vector<float>> sounds_;  // each event's waveform, gain applied
};

}  // namespace vla::audio
