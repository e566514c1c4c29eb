// Natural-language instructions for the `nav` targets, in the spirit of seed 001's prompts.
//
// Each target has 48 paraphrases. The split is fixed by position: every fourth paraphrase
// (indices 3, 7, 11, ...) is held out — 12 of 48, i.e. 25% — and training never sees it.
// Changing a list changes the split: add new paraphrases at the end, in groups of four.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vla/sim/paraphrase_split.h"

namespace vla::sim::nav {

// The shared split (paraphrase_split.h: every fourth paraphrase is held out).
using sim::InstructionSplit;
using sim::is_held_out_index;

// Paraphrases for `target` ("ball", "medkit", "trash_bin") in the given split, in list order.
const std::vector<std::string>& instructions(const std::string& target,
                                             InstructionSplit split = InstructionSplit::kAll);

// A deterministic choice from the split.
const std::string& sample_instruction(const std::string& target, InstructionSplit split,
                                      std::uint64_t seed);

}  // namespace vla::sim::nav
