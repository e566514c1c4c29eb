// actor.safetensors: the trained policy in a layout any program can run without torch
// (sim/mlp_actor.h reads it back; a controller on the robot can do the same in a few lines):
//   "layers.{i}.weight" [out, in], "layers.{i}.bias" [out]   float32, i = 0..L−1
//   "obs_mean", "obs_std" [observation_dim]                   float32
//   metadata "activation" = "elu", "obs_clip" (e.g. "5"), "observation_dim", "action_dim",
//            "num_layers"
// action = layers applied to clamp((obs − obs_mean) / obs_std, −obs_clip, obs_clip), ELU between
// layers and none after the last: the Gaussian's mean, the deterministic action (the task
// clamps it to [-1, 1]).
#pragma once

#include <filesystem>

#include "vla/train/rl/actor_critic.h"
#include "vla/train/rl/obs_normalizer.h"

namespace vla::train::rl {

// Writes the file atomically.
void export_actor(const std::filesystem::path& path, ActorCritic& model,
                  const ObsNormalizer& normalizer);

}  // namespace vla::train::rl
