// `vla eval --suite NAME`: a world's benchmark suite (sim/benchmark_suite.h) in closed loop,
// driven by a checkpoint or, with `--policy expert`, by the world's scripted expert (`--policy
// detector`: the bell-detector baseline of cued suites, eval/cue_baselines.h); writes
// results.json, report.md (the per-category table) and failures/*.gif into the out directory.
#pragma once

#include <string>

#include "vla/eval/suite_eval.h"

namespace vla::app {

// What `--policy` says when it means the world's scripted expert rather than a checkpoint (a
// checkpoint directory of that name is reached as ./expert). `detector` (eval::kBellDetectorPolicy,
// eval/cue_baselines.h) is the bell detector gating the world's uncued expert, likewise.
inline constexpr const char* kExpertPolicy = "expert";

// Runs the suite with a progress bar, prints the per-category table and writes the report.
void run_suite_eval(const std::string& policy, const eval::SuiteEvalConfig& config,
                    const std::string& out_dir);

}  // namespace vla::app
