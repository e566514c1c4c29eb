// `vla train` for reinforcement-learning recipes (an `rl:` section; configs/loco_lmo.yaml):
// PPO on a world's RL task (train/rl/), then the task's test protocol with and without
// disturbances, written to OUT/protocol.json and printed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace vla::app {

struct RlTrainArgs {
  std::filesystem::path recipe;
  std::vector<std::string> overrides;
  std::filesystem::path out;  // empty: the recipe's `out`, else runs/<recipe name>
  bool resume = false;
  bool quiet = false;
};

void run_rl_train(const RlTrainArgs& args);

}  // namespace vla::app
