// RlRecipe: a reinforcement-learning recipe (configs/loco_lmo.yaml): which world's RL task to
// train, how many environments on how many threads, the task's settings, the protocol
// evaluation after training, and the PPO settings (`ppo:`, ppo_config.h). Torch-free.
//
//   out: runs/loco_lmo
//   rl: {world: loco, task: lmo, num_envs: 64, env_threads: 2, settings: {}, eval_episodes: 8}
//   ppo: {...}
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "vla/train/rl/ppo_config.h"

namespace vla::train::rl {

struct RlSection {
  std::string world;
  std::string task;
  int num_envs = 64;
  int env_threads = 2;
  std::map<std::string, double> settings;
  // After training: episodes of the task's test protocol (RlTask::metrics), with and without
  // disturbances (settings "protocol" = 1, "disturb" = 1 / 0); 0 = none.
  int eval_episodes = 8;

  template <class V>
  void visit(V& v) {
    v("world", world);
    v("task", task);
    v("num_envs", num_envs);
    v("env_threads", env_threads);
    v("settings", settings);
    v("eval_episodes", eval_episodes);
  }
  // Throws vla::Error (kBadConfig) naming the key.
  void validate() const;
};

struct RlRecipe {
  std::string out;
  RlSection rl;
  PpoConfig ppo;
};

// True when the recipe (after its `base:` chain) has an `rl:` section.
bool is_rl_recipe(const std::filesystem::path& path);
// Throws vla::Error (kBadConfig) naming the file and the key for an unknown or bad key.
RlRecipe load_rl_recipe(const std::filesystem::path& path,
                        const std::vector<std::string>& overrides = {});

}  // namespace vla::train::rl
