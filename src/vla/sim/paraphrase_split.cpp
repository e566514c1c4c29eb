#include "vla/sim/paraphrase_split.h"

namespace vla::sim {

bool is_held_out_index(std::size_t index) {
  return index % 4 == 3;
}

const std::vector<std::string>& ParaphraseSplits::get(InstructionSplit split) const {
  switch (split) {
    case InstructionSplit::kTrain:
      return train;
    case InstructionSplit::kHeldOut:
      return held_out;
    case InstructionSplit::kAll:
      break;
  }
  return all;
}

ParaphraseSplits make_paraphrase_splits(const std::vector<std::string>& all) {
  ParaphraseSplits s;
  s.all = all;
  for (std::size_t i = 0; i < all.size(); ++i) {
    (is_held_out_index(i) ? s.held_out : s.train).push_back(all[i]);
  }
  return s;
}

}  // namespace vla::sim
