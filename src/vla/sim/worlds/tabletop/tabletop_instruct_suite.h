// The tabletop world's "instruct" benchmark suite, modelled on SimplerEnv-Instruct (seed 002):
// atomic pick-and-place plus instruction categories that need reasoning, each a set of task
// templates run from seeds whose episode uses exactly that template.
//
//   category             family (templates)                          what it asks for
//   atomic               pick_place (6 training templates)           "put the red cube in the bin"
//   attribute            attribute (6)                               superlatives, colour only
//                                                                    (its negations are skipped)
//   relational           relational (6)                              "the cube left of the bowl"
//   negation             negation (6)                                "the block that is not red"
//   context              context (6)                                 a situation implies the need
//   tool_use             tool_use (6)                                a use implies the tool
//   subtask              subtask (6)                                 a goal; do its first step
//   novel_combination    novel_combo (6)                             a held-out (kind, colour)
//   held_out_paraphrase  pick_place, attribute, relational, context  2 held-out templates each
//
// 56 templates. Training templates are spread over each family's list (every sixth training
// template); held-out ones are never in a training set. Seeds: per template, the stream
// mix_seed(mix_seed(request.seed, "instruct"), hash(template id)), taking in order the seeds
// whose episode (episode_scene + make_task_draft, as TabletopEnv::reset does) uses the template
// (attribute and held-out paraphrase episodes: and names nothing by a negation, which is the
// negation category's).
#pragma once

#include "vla/sim/benchmark_suite.h"

namespace vla::sim::tabletop {

inline constexpr const char* kInstructSuite = "instruct";

// Throws vla::Error (invalid argument) for a request with episodes_per_template < 1 or
// templates_per_category < 0.
BenchmarkSuite instruct_suite(const SuiteRequest& request);

}  // namespace vla::sim::tabletop
