// PpoState: everything a PPO run carries from one iteration to the next — networks, Adam's
// moments, observation statistics, the torch generator (exploration noise, minibatch order),
// the logged episode window and the counters — and its round trip through a checkpoint. What
// it does not hold is the environments' state: the task cannot save it, so a resumed run
// restarts them (PpoConfig::exact_resume says how a run keeps that exact).
#pragma once

#include <torch/torch.h>

#include "vla/sim/rl_task.h"
#include "vla/train/adamw.h"
#include "vla/train/rl/actor_critic.h"
#include "vla/train/rl/episode_stats.h"
#include "vla/train/rl/obs_normalizer.h"
#include "vla/train/rl/ppo_checkpoint.h"
#include "vla/train/rl/ppo_config.h"

namespace vla::train::rl {

struct PpoState {
  // A fresh run: weights from the config's seed.
  PpoState(const sim::RlSpec& spec, int envs, const PpoConfig& config);

  at::Generator generator;
  ActorCritic model;
  AdamW optimizer;
  ObsNormalizer normalizer;
  EpisodeStats episodes;
  PpoProgress progress;

  safetensors::NamedTensors checkpoint_tensors();
  // Restores a checkpoint of a run with the same networks; throws vla::Error (kBadFile) naming
  // the file and the tensor when a shape differs (a changed actor_hidden, another task).
  void restore(const PpoCheckpoint& checkpoint);
};

}  // namespace vla::train::rl
