// ObsNormalizer: running mean and variance of the observations, so the networks see inputs of
// unit scale whatever the task's units (joint angles in rad beside velocities in rad/s).
//
// The statistics are merged batch by batch (Chan et al.'s parallel update, in float64 so that
// millions of samples do not drown new ones in rounding) from each rollout's raw observations,
// once per iteration: within an iteration every observation is normalised with the same
// statistics, so the log-probabilities stored at collection time stay those of the update.
// normalize() is clamp((obs − mean) / std, −clip, clip) with the float32 mean and std that the
// exported actor carries (actor_export.h), so the export reproduces the torch actor exactly.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <string>

#include "vla/core/safetensors_torch.h"

namespace vla::train::rl {

class ObsNormalizer {
 public:
  ObsNormalizer(int dim, double clip);

  // Merges the rows of `raw` [B, dim] (float32) into the statistics.
  void update(const torch::Tensor& raw);
  // [B, dim] float32: clamp((raw − mean) / std, −clip, clip).
  torch::Tensor normalize(const torch::Tensor& raw) const;

  // float32 [dim]: what normalize() uses (std = sqrt(var + 1e-8); before any update 0 and 1).
  const torch::Tensor& mean() const { return mean_f32_; }
  const torch::Tensor& stddev() const { return std_f32_; }
  double count() const { return count_; }
  double clip() const { return clip_; }

  // "<prefix>mean", "<prefix>var" (float64) and "<prefix>count" (float64 scalar in [1]).
  safetensors::NamedTensors state(const std::string& prefix) const;
  // Restores state(); throws vla::Error (kBadFile) naming a missing or mis-shaped tensor.
  void load_state(const std::map<std::string, torch::Tensor>& tensors, const std::string& prefix,
                  const std::string& source);

 private:
  void refresh_f32();

  double clip_;
  double count_ = 0;
  torch::Tensor mean_, var_;          // float64 [dim]
  torch::Tensor mean_f32_, std_f32_;  // float32 [dim], derived
};

}  // namespace vla::train::rl
