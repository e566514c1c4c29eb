// The policy a training run starts from when it is not resumed: the weights of an `init`
// checkpoint (same architecture, the recipe's JSON decoding settings), or a fresh one from the
// recipe (tokenizer trained on the datasets' texts unless tokenizer.path names one, normalizers
// fitted to the training halves of the continuous sources).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vla/policy/policy.h"
#include "vla/train/example_source.h"
#include "vla/train/train_config.h"

namespace vla::train {

// Throws kBadConfig naming the first key whose value differs from the recipe's.
std::shared_ptr<policy::Policy> load_init_policy(const std::string& dir,
                                                 policy::PolicyConfig wanted);

// `sources`: per stage, per data-mix entry (the Trainer's); `spec` as they were opened with.
std::shared_ptr<policy::Policy> create_fresh_policy(
    const TrainConfig& config, const std::vector<std::vector<SplitSources>>& sources,
    const SampleSpec& spec);

}  // namespace vla::train
