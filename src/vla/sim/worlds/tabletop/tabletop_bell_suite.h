// The tabletop world's "bell" benchmark suite (seed 003's audio cue, closed loop): does the
// policy start the bell task when — and only when — the bell rings? Every episode is a bell
// family episode ("If the bell rings, pick up the tape and put it in the bin.") with an
// explicit sound track (TaskSpec::sounds), so the evaluator knows each bell onset (cue_s).
//
//   category               sound track                                       the robot must
//   positive               the bell alone (onset 0.5 .. episode_s / 2)        do the task after it
//   positive_distractors   the bell plus 1..2 distractors of mixed kinds      do the task after it
//   silence                room noise only                                    not move
//   distractors            1..3 distractors of mixed kinds, no bell           not move
//   adversarial_<kind>     one distractor kind only, 1..3 times (gain         not move
//                          0.3..0.9): one category per audio::SoundKind that
//                          is_distractor(), from all_sound_kinds(), so new
//                          kinds join by themselves — those the microphone
//                          can play (sim/sound_kinds.h: not the silence
//                          label), then adversarial_speech when
//                          request.speech_bank names a speech bank (the
//                          env's EnvOptions::speech_bank: utterances of the
//                          bank); without one it is left out and
//                          suite.notes says so
//
// The first four take their tracks from audio::plan_bell_episode (the recorder's distribution):
// seeds of the stream mix_seed(mix_seed(request.seed, "bellsuite"), hash(category)) in order,
// keeping those whose plan is of the category. request.episodes_per_template episodes in each
// of them, request.episodes_per_class in each adversarial class. The timeline length is the
// env's bell_episode_s (request.settings, as make_env reads it; default 24 s).
#pragma once

#include "vla/sim/benchmark_suite.h"

namespace vla::sim::tabletop {

inline constexpr const char* kBellSuite = "bell";

// False in a build without vla_audio (the suite then is not listed).
bool bell_suite_available();

// Throws vla::Error (invalid argument) for episodes_per_template < 1, episodes_per_class < 0 or
// a setting the tabletop env does not know; kUnsupported without vla_audio.
BenchmarkSuite bell_suite(const SuiteRequest& request);

}  // namespace vla::sim::tabletop
