// write_test_actor: an actor.safetensors in the layout a reinforcement-learning run exports
// (train/rl/actor_export.h, read by sim/mlp_actor.h) with a small hidden layer and a zero output
// layer, so the controller it defines always answers 0 — for tests that need a controller file
// without training one (the loco world's loco_command interface walks through it).
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "vla/core/safetensors.h"

namespace vla::testing {

inline void write_test_actor(const std::filesystem::path& path, int observation_dim, int action_dim,
                             int hidden = 8) {
  const std::vector<float> w0(static_cast<std::size_t>(hidden) * observation_dim, 0.01f),
      b0(hidden, 0.0f), w1(static_cast<std::size_t>(action_dim) * hidden, 0.0f),
      b1(action_dim, 0.0f), mean(observation_dim, 0.0f), stdv(observation_dim, 1.0f);
  auto bytes = [](const std::vector<float>& v) {
    return std::span<const std::byte>(reinterpret_cast<const std::byte*>(v.data()),
                                      v.size() * sizeof(float));
  };
  using safetensors::Dtype;
  const std::vector<safetensors::TensorData> tensors = {
      {"layers.0.weight", Dtype::kF32, {hidden, observation_dim}, bytes(w0)},
      {"layers.0.bias", Dtype::kF32, {hidden}, bytes(b0)},
      {"layers.1.weight", Dtype::kF32, {action_dim, hidden}, bytes(w1)},
      {"layers.1.bias", Dtype::kF32, {action_dim}, bytes(b1)},
      {"obs_mean", Dtype::kF32, {observation_dim}, bytes(mean)},
      {"obs_std", Dtype::kF32, {observation_dim}, bytes(stdv)}};
  safetensors::write(path, tensors,
                     {{"activation", "elu"},
                      {"obs_clip", "5"},
                      {"observation_dim", std::to_string(observation_dim)},
                      {"action_dim", std::to_string(action_dim)}});
}

}  // namespace vla::testing
