// Built-in baselines of cued benchmark suites (sim::BenchmarkSuite::cued; the tabletop "bell"
// suite), beside the scripted expert (run_suite_expert): non-privileged drivers whose start
// comes from what the robot hears, so their false-start rates measure the cue detector.
//
//   detector   audio::detect_bell(obs.audio) — the hand-written DSP bell detector on the last
//              1 s microphone window — gating the world's uncued expert (run_suite_gated_expert):
//              the robot holds still until the detector first fires, then does the task.
#pragma once

#include "vla/eval/suite_eval.h"

namespace vla::eval {

// What `vla eval --suite NAME --policy detector` names.
inline constexpr const char* kBellDetectorPolicy = "detector";

// True once audio::detect_bell(obs.audio).rang. Throws vla::Error (kUnsupported) in a build
// without vla_audio.
CueGate bell_detector_gate();

SuiteResult run_suite_bell_detector(const SuiteEvalConfig& config,
                                    const SuiteProgress& on_episode = {});

}  // namespace vla::eval
