// MlpActor: an actor.safetensors (the policy a reinforcement-learning run exports; layout in
// train/rl/actor_export.h) loaded and run without torch, in plain loops: what the simulator's
// worlds run as a learned low-level controller (loco's LMO), what evaluation uses, and the proof
// that the file alone defines the policy. A 256-128 MLP on 50 inputs is ~50 k multiply-adds per
// environment, far below a 50 Hz control period.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace vla::sim {

class MlpActor {
 public:
  // Throws vla::Error (kBadFile) naming the file and what is wrong: a missing tensor, a shape
  // that does not chain, an activation other than "elu".
  static MlpActor load(const std::filesystem::path& path);

  int observation_dim() const { return observation_dim_; }
  int action_dim() const { return action_dim_; }
  float obs_clip() const { return obs_clip_; }

  // The deterministic actions [batch × action_dim] for observations [batch × observation_dim],
  // row-major. Throws vla::Error (kInvalidArgument) when obs.size() is not a multiple of
  // observation_dim.
  std::vector<float> act(const std::vector<float>& obs) const;

 private:
  struct Layer {
    int in = 0, out = 0;
    std::vector<float> weight;  // [out, in]
    std::vector<float> bias;    // [out]
  };
  std::vector<Layer> layers_;
  std::vector<float> obs_mean_, obs_std_;
  int observation_dim_ = 0, action_dim_ = 0;
  float obs_clip_ = 5.0f;
};

}  // namespace vla::sim
