#include "vla/sim/paraphrase_split.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace vla::sim {
namespace {

TEST(ParaphraseSplit, EveryFourthIsHeldOutInListOrder) {
  std::vector<std::string> all;
  for (int i = 0; i < 9; ++i) all.push_back("p" + std::to_string(i));
  const ParaphraseSplits s = make_paraphrase_splits(all);
  EXPECT_EQ(s.all, all);
  EXPECT_EQ(s.held_out, (std::vector<std::string>{"p3", "p7"}));
  EXPECT_EQ(s.train, (std::vector<std::string>{"p0", "p1", "p2", "p4", "p5", "p6", "p8"}));
  EXPECT_EQ(&s.get(InstructionSplit::kTrain), &s.train);
  EXPECT_EQ(&s.get(InstructionSplit::kHeldOut), &s.held_out);
  EXPECT_EQ(&s.get(InstructionSplit::kAll), &s.all);
  EXPECT_FALSE(is_held_out_index(0));
  EXPECT_TRUE(is_held_out_index(3));
  EXPECT_TRUE(is_held_out_index(47));
  EXPECT_FALSE(is_held_out_index(48));
}

}  // namespace
}  // namespace vla::sim
