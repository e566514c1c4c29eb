// Deterministic inputs shared by `vla bench` and tests/bench: a small BPE tokenizer that covers
// instructions and JSON commands, tiny policy configs (random weights, fast enough for CI), a
// synthetic observation for any config, and a policy with fitted (non-identity) normalizers.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "harness/tiny_configs.h"
#include "vla/core/observation.h"
#include "vla/policy/policy.h"

namespace vla::bench {

// The source tree this build came from (configs/, models/, bench/reference/ live there).
std::string source_dir();

// tokenizer.json text (vocab 512), trained once per process on a fixed corpus.
const std::string& bench_tokenizer_json();

// tiny_config(head), tiny_tabletop_config(): harness/tiny_configs.h.

// An image per camera (fixed pattern), state 0.1·(i+1), a nav instruction.
Observation bench_observation(const policy::PolicyConfig& config);

// Policy::create(config) with normalizers fitted to fixed random samples, in eval mode.
std::shared_ptr<policy::Policy> make_bench_policy(const policy::PolicyConfig& config,
                                                  std::uint64_t seed = 1);

}  // namespace vla::bench
