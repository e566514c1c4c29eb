// The PPO update (Schulman et al. 2017) of one rollout: `epochs` passes over the T × N
// transitions in a fresh random order, each split into `minibatches` gradient steps of
//   clipped surrogate + value_loss_coef · value loss − entropy_coef · entropy,
// Adam with the gradient norm clipped. With lr_schedule "adaptive" the learning rate follows
// the KL divergence between the rollout's policy and the current one, measured before each
// step (adaptive_lr.h), so the step size tracks how far the policy actually moves.
#pragma once

#include <torch/torch.h>

#include "vla/train/adamw.h"
#include "vla/train/rl/actor_critic.h"
#include "vla/train/rl/gae.h"
#include "vla/train/rl/ppo_config.h"
#include "vla/train/rl/rollout.h"

namespace vla::train::rl {

// Means over the update's gradient steps.
struct UpdateStats {
  double policy_loss = 0, value_loss = 0, entropy = 0, kl = 0, clip_fraction = 0, grad_norm = 0;
};

// Updates `model` through `optimizer`; `lr` is the current learning rate, changed in place by
// the adaptive schedule. Minibatch order is drawn from `generator`.
UpdateStats ppo_update(ActorCritic& model, AdamW& optimizer, const Rollout& rollout,
                       const GaeOutput& gae, const PpoConfig& config, double& lr,
                       at::Generator& generator);

}  // namespace vla::train::rl
