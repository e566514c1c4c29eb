// Records closed-loop expert episodes of the `nav` world into an episode dataset (HDF5).
// Resumable: episode i always uses seed mix_seed(seed, i) and target targets[i % n], and a
// re-run starts at the first index not yet on disk.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "vla/data/episode_dataset.h"
#include "vla/sim/env.h"
#include "vla/sim/worlds/nav/nav_env.h"

namespace vla::data {

struct EpisodeRecorderOptions {
  int episodes = 10;  // total wanted in DIR (existing ones count)
  std::uint64_t seed = 0;
  std::vector<std::string> targets = {"ball", "medkit", "trash_bin"};
  sim::ActionInterface action_interface = sim::ActionInterface::kJsonCommand;
  sim::nav::NavConfig env;
  std::function<void(int index, const Episode&)> on_episode;  // optional
};

// Runs one expert episode (no file I/O).
Episode run_expert_episode(sim::nav::NavEnv& env, std::uint64_t seed, const std::string& target,
                           sim::ActionInterface interface);

// Returns the number of episodes in DIR afterwards.
int record_episodes(const std::filesystem::path& dir, const EpisodeRecorderOptions& options);

}  // namespace vla::data
