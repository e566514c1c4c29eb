// Procedural sound synthesis: bells, adversarial distractors and room noise.
//
// Contract: synthesize() is a pure function of (kind, seed, sample_rate_hz): same arguments, same
// samples, bit for bit. The result lasts 0.1 s (one clap) to 1.5 s, peaks at exactly
// 1.0 in absolute value (scale it with SoundEvent::gain) and starts and ends near zero.
//   bell   — inharmonic partials (bell_partials.h) with exponential decay, pitch chosen by seed
//   piano  — harmonic tone with a hammer attack; its notes avoid the bell partials
//   bark   — one to three short noisy bursts through moving formant filters
//   clap   — one to four short filtered noise transients
//   babble — speech-like syllables: noise through moving formant filters
//   the corpus classes (bicycle_bell ... phone_ring) — see docs/audio.md and synth_kinds.h
// Two kinds are not synthesised: kSilence gives one second of zeros (peak 0: a label for "room
// noise only"), and kSpeech throws vla::Error (kInvalidArgument): speech is real speech from
// espeak-ng, rendered into a speech bank (speech_bank.h).
// Throws vla::Error (kInvalidArgument) when sample_rate_hz is outside 4000..192000.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "vla/audio/sound.h"

namespace vla::audio {

std::vector<float> synthesize(SoundKind kind, std::uint64_t seed, int sample_rate_hz = kSampleRate);

// Pink/brown-ish room noise with RMS about `level`: n samples starting at sample 0.
std::vector<float> room_noise(std::uint64_t seed, std::size_t n, float level);
// The same stream from sample `first` on: room_noise_segment(s, k, n, l) equals samples k..k+n-1
// of room_noise(s, k + n, l). Stateless (each sample is a hash of its index), so a microphone can
// cut any window out of an endless stream without remembering what came before.
std::vector<float> room_noise_segment(std::uint64_t seed, std::size_t first, std::size_t n,
                                      float level);

}  // namespace vla::audio
