// Deterministic evaluation of an exported actor on an RlTask: the Gaussian's mean as the
// action, no exploration noise, every environment run from reset(seed). Torch-free.
//
// Which episodes count: each environment contributes its first ceil(K / N) episodes; of those,
// every environment's first episode comes before any second one, in environment order, until K.
// Taking "the first K to finish" instead would favour short episodes, i.e. early falls.
#pragma once

#include <cstdint>
#include <filesystem>

#include "vla/sim/mlp_actor.h"
#include "vla/sim/rl_task.h"

namespace vla::train::rl {

struct EvalResult {
  double mean_return = 0;
  double mean_length = 0;  // steps
  int episodes = 0;
  int terminated = 0;  // of those, how many ended by termination (a fall), not truncation
};

// Runs `episodes` (> 0) episodes. Throws vla::Error (kInvalidArgument) when the actor's
// dimensions differ from the task's or the task has no step budget (max_episode_steps <= 0: an
// episode might never end).
EvalResult evaluate_actor(sim::RlTask& task, const sim::MlpActor& actor, int episodes,
                          std::uint64_t seed);
EvalResult evaluate_actor(sim::RlTask& task, const std::filesystem::path& actor_file, int episodes,
                          std::uint64_t seed);

}  // namespace vla::train::rl
