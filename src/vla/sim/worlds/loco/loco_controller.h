// GaitController: runs a trained low-level controller (the actor that `vla train --task loco
// --recipe lmo` exports as actor.safetensors) inside the simulator, without libtorch: the
// world's physics loop calls it at 50 Hz, so it must be a plain, allocation-free MLP.
//
// actor.safetensors layout (train/rl writes it): float32 "layers.{i}.weight" [out, in] and
// "layers.{i}.bias" [out] for i = 0..L-1, "obs_mean" and "obs_std" [observation_dim]; metadata
// "activation" = "elu", "obs_clip" (a number), "observation_dim", "action_dim". The action is
// the last layer's output for clamp((obs - obs_mean) / obs_std, ±obs_clip), ELU between layers.
#pragma once

#include <filesystem>
#include <vector>

#include "vla/sim/worlds/loco/loco_gait_io.h"

namespace vla::sim::loco {

class GaitController {
 public:
  // Throws vla::Error (bad file) naming the file and what is wrong: a missing tensor, a shape
  // that does not chain, an activation other than ELU, or dimensions that are not this world's
  // gait observation (kGaitObservationDim) and action (kGaitActionDim).
  static GaitController load(const std::filesystem::path& path);

  GaitAction act(const GaitObservation& observation) const;
  int layers() const { return static_cast<int>(weights_.size()); }

 private:
  std::vector<std::vector<float>> weights_, biases_;  // row-major [out][in]
  std::vector<int> in_, out_;
  std::vector<float> mean_, std_;
  float clip_ = 5.0f;
  mutable std::vector<float> a_, b_;  // scratch
};

}  // namespace vla::sim::loco
