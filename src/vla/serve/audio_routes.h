// The console's microphone panel and "play a sound" (docs/serve.md, "Microphone"):
//   GET  /v1/audio   the robot's last 1 s microphone window (runtime::Robot::audio), light
//                    enough to poll a few times a second: {"available", "sample_rate_hz",
//                    "samples" (count), "duration_s", "time_s" (episode time of its end),
//                    "rms", "peak", "peaks" [[min, max] × kAudioPeaks] (the waveform),
//                    "mel": {"bands", "frames", "hop_s", "db": [frame][band] integers,
//                    10·log10 power, low bands first}, "db_range" [lo, hi] (a colour scale)}.
//                    "available" false (and no samples) when the world or episode has no sound.
//   GET  /v1/sounds  {"kinds": every sound kind a microphone can play (sim/sound_kinds.h; speech
//                    too when the robot has a speech bank, robot.speech_bank), "cue":
//                    "bell", "distractors": [...], "unplayable": known kinds left out (speech,
//                    silence), "microphone": whether the session's world has one
//                    (sim::Features::audio)}
//   POST /v1/sound   {"kind": "bell", "gain"?: 0.5} → plays it into the episode now
//                    (Robot::play_sound): 400 for an unknown kind (listing the known ones) or a
//                    gain outside (0, 1]; 422 naming the problem when the robot cannot hear
//                    (a world or episode without a microphone) or, for "speech", has no
//                    speech bank to play it from (`--set robot.speech_bank=DIR`).
// All answer 404 on a server without a session, like the other session endpoints.
#pragma once

#include <memory>

#include "vla/runtime/session.h"
#include "vla/serve/router.h"

namespace vla::serve {

inline constexpr int kAudioPeaks = 256;  // waveform buckets per /v1/audio
inline constexpr int kAudioMelBands = 32;

void add_audio_routes(Router& router, std::shared_ptr<runtime::Session> session);

}  // namespace vla::serve
