// The fixed train / held-out split of paraphrase lists, shared by every world's instruction and
// question generators (nav, tabletop).
//
// Contract: the split is fixed by position — every fourth paraphrase (indices 3, 7, 11, …) is
// held out, 25 % of a list whose length is a multiple of four — so training never sees a
// held-out paraphrase, and adding paraphrases at the end in groups of four keeps every existing
// index in its split.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace vla::sim {

enum class InstructionSplit { kTrain, kHeldOut, kAll };

// True for the held-out positions (index % 4 == 3).
bool is_held_out_index(std::size_t index);

// One paraphrase list cut into its splits, each in list order.
struct ParaphraseSplits {
  std::vector<std::string> all, train, held_out;
  const std::vector<std::string>& get(InstructionSplit split) const;
};
ParaphraseSplits make_paraphrase_splits(const std::vector<std::string>& all);

}  // namespace vla::sim
