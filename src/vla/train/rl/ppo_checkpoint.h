// PPO checkpoints: one safetensors file per checkpoint holding everything a run needs to go on
// exactly where it stopped. Layout under the run directory OUT:
//   OUT/checkpoints/iter_000050.safetensors
//     tensors   "model/<parameter>"            actor, critic and log_std
//               "optim/exp_avg/model/<p>", "optim/exp_avg_sq/model/<p>"   Adam's moments
//               "obs_norm/mean", "obs_norm/var", "obs_norm/count"         float64
//               "rng/torch"                    the trainer's torch generator state (uint8)
//               "episodes/returns", "episodes/lengths"   the logged episode window (float64)
//     metadata  iteration, step, lr, phase, optimizer_steps, episodes_finished (decimal text)
//   OUT/checkpoints/latest                     the newest file's name
// One file is written atomically (temp + rename) before `latest` is rewritten atomically, so a
// crash leaves `latest` naming a complete checkpoint; older files beyond `keep` are removed.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "vla/core/safetensors_torch.h"

namespace vla::train::rl {

struct PpoProgress {
  std::int64_t iteration = 0;  // iterations done
  std::int64_t step = 0;       // environment steps done (iterations × T × N)
  double lr = 0;
  int phase = 1;
  std::int64_t optimizer_steps = 0;
  std::int64_t episodes_finished = 0;
};

struct PpoCheckpoint {
  PpoProgress progress;
  std::map<std::string, torch::Tensor> tensors;
  std::filesystem::path path;
};

// Writes OUT/checkpoints/iter_<iteration>.safetensors and points `latest` at it. Returns its path.
std::filesystem::path write_ppo_checkpoint(const std::filesystem::path& out_dir,
                                           const PpoProgress& progress,
                                           const safetensors::NamedTensors& tensors, int keep);

// The checkpoint `latest` names; nullopt when OUT has none. Throws vla::Error (kBadFile) on a
// file that is not a PPO checkpoint.
std::optional<PpoCheckpoint> read_latest_ppo_checkpoint(const std::filesystem::path& out_dir);

}  // namespace vla::train::rl
