// Generalised advantage estimation (Schulman et al. 2016) over a rollout of T steps × N
// environments, with the two ways an episode ends kept apart:
//   terminated (a fall): the state has no future, the target is the reward alone;
//   truncated (the step budget ran out): the episode was cut, not finished, so the target
//     bootstraps from the value of the state it was cut in (RlStepResult::final_observations).
// Either way the advantage does not run on across the end into the next episode, whose first
// observation is what the task returned in that step. Torch-free: plain row-major arrays.
#pragma once

#include <cstdint>
#include <vector>

namespace vla::train::rl {

struct GaeInput {
  int steps = 0, envs = 0;     // T, N; every array below is T × N, row t = step t
  std::vector<float> rewards;  // r_t
  std::vector<float> values;   // V(s_t), the critic at collection time
  std::vector<std::uint8_t> terminated, truncated;
  std::vector<float> final_values;  // V(final observation) where truncated (others ignored)
  std::vector<float> last_values;   // N: V(s_T), the observation after the last step
};

struct GaeOutput {
  std::vector<float> advantages;  // T × N
  std::vector<float> returns;     // advantages + values: the critic's targets
};

// δ_t = r_t + γ·next_t − V(s_t), with next_t = 0 if terminated, V(final_t) if truncated,
// V(s_{t+1}) otherwise (V(s_T) = last_values); A_t = δ_t + γλ·A_{t+1}, the sum stopping at an
// episode's end. Throws vla::Error (kInvalidArgument) on mismatched sizes.
GaeOutput compute_gae(const GaeInput& in, double gamma, double lam);

}  // namespace vla::train::rl
