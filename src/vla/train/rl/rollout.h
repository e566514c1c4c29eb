// Rollout: T steps of every environment under the current policy, stored flat (row t·N + e)
// for the update, and the collector that fills it.
//
// The stored observations are the normalised ones the policy saw, and the log-probabilities,
// values and action means are those of collection time, so the update's first ratio is exactly
// 1. The raw observations go to ObsNormalizer::update after the rollout. A truncated step's
// final observation is valued right away (with the same networks and statistics), which is
// what GAE bootstraps from.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "vla/sim/rl_task.h"
#include "vla/train/rl/actor_critic.h"
#include "vla/train/rl/episode_stats.h"
#include "vla/train/rl/gae.h"
#include "vla/train/rl/obs_normalizer.h"

namespace vla::train::rl {

struct Rollout {
  torch::Tensor obs;                    // [T·N, obs_dim] normalised
  torch::Tensor raw_obs;                // [T·N, obs_dim] as the task gave them
  torch::Tensor actions;                // [T·N, action_dim] sampled, unclamped
  torch::Tensor log_probs;              // [T·N]
  torch::Tensor values;                 // [T·N]
  torch::Tensor action_means;           // [T·N, action_dim]
  torch::Tensor log_std;                // [action_dim] at collection time
  GaeInput gae;                         // rewards, values, episode ends, bootstrap values
  std::map<std::string, double> terms;  // RlStepResult::terms averaged over the T steps
};

// Steps the task `steps` times from `observations` (the current one of each environment,
// replaced by the one after the last step). Draws the exploration noise from `generator`.
class RolloutCollector {
 public:
  RolloutCollector(sim::RlTask& task, int steps);

  Rollout collect(ActorCritic& model, const ObsNormalizer& normalizer,
                  std::vector<float>& observations, at::Generator& generator, EpisodeStats& stats);

 private:
  void value_final_observations(ActorCritic& model, const ObsNormalizer& normalizer,
                                std::size_t row, Rollout& out) const;

  sim::RlTask& task_;
  int steps_, envs_, obs_dim_, action_dim_;
  sim::RlStepResult result_;  // reused: the task may keep its buffers' capacity
  std::vector<float> action_buffer_;
};

}  // namespace vla::train::rl
