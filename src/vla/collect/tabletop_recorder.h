// Records closed-loop expert episodes of the `tabletop` world into an episode dataset (HDF5,
// the same writer and crash safety as nav). Resumable: episode i uses seed mix_seed(seed, i)
// and family families[i % n], and a re-run starts at the first index not yet on disk.
//
// Per episode: obs/front (Episode::front, as nav), obs/overhead (+ obs/wrist) RGB, obs/state
// [q1..q6, opening], actions = joint-position targets [q*_1..q*_6, s], actions_joint_delta =
// [Δq_1..Δq_6, s] (seed 000's q̇), actions_ee_delta = [Δx, Δy, Δz, Δrx, Δry, Δrz, s], timestamps,
// the bell family's sound track ("audio", 16 kHz; the observation at time t heard the last second
// before t), the instruction, and the annotations (JSON attr: caption, qa, rewritten_commands,
// context_instruction) — see docs/tabletop.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "vla/data/episode_dataset.h"
#include "vla/sim/worlds/tabletop/tabletop_env.h"

namespace vla::collect {

struct TabletopRecorderOptions {
  int episodes = 10;  // total wanted in DIR (existing ones count)
  std::uint64_t seed = 0;
  std::vector<std::string> families = {"pick_place"};
  sim::tabletop::TabletopConfig env;
  std::function<void(int index, const data::Episode&)> on_episode;  // optional
};

// Runs one expert episode (no file I/O).
data::Episode run_tabletop_episode(sim::tabletop::TabletopEnv& env, std::uint64_t seed,
                                   const std::string& family);

// Returns the number of episodes in DIR afterwards.
int record_tabletop_episodes(const std::filesystem::path& dir,
                             const TabletopRecorderOptions& options);

}  // namespace vla::collect
