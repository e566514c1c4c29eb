// Training checkpoints. Layout of a run directory OUT:
//   OUT/config.yaml                       the effective TrainConfig (defaults + overrides)
//   OUT/metrics.jsonl, OUT/loss.png, OUT/lr.png
//   OUT/checkpoints/step_000200/          a policy directory (Policy::save: config.json,
//                                         model.safetensors, tokenizer.json, normalization.json;
//                                         EMA weights when ema.enabled) plus
//       trainer_state.json                step, stage, stage_step, loader cursor, trainable names
//       trainer_state.safetensors         optimizer moments ("exp_avg/<param>", …), the torch
//                                         RNG state ("rng/torch"), EMA/live weights
//       loss.png, lr.png                  the curves up to this step
//   OUT/checkpoints/latest                the name of the newest complete checkpoint
// Atomicity: a checkpoint is written into a temporary directory and renamed into place, then
// `latest` is rewritten atomically; a crash at any point leaves `latest` naming a complete one.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "vla/core/safetensors_torch.h"

namespace vla::train {

inline constexpr const char* kCheckpointDir = "checkpoints";
inline constexpr const char* kLatestName = "latest";
inline constexpr int kTrainerStateVersion = 1;

struct TrainerState {
  std::int64_t step = 0;   // optimizer steps done over all stages
  std::int64_t stage = 0;  // index into resolved_stages()
  std::string stage_name;
  std::int64_t stage_step = 0;  // optimizer steps done in `stage`
  std::int64_t cursor = 0;      // loader batches consumed in `stage`
  std::int64_t optimizer_steps = 0;
  std::vector<std::string> trainable;  // parameter names the stage's optimizer holds
  int world_size = 1;  // data-parallel ranks that wrote it (absent in older checkpoints: 1)
};

// Writes OUT/checkpoints/step_<step>: `save_policy(dir)` fills the policy files, then the trainer
// state is added, the directory renamed into place and `latest` updated; keeps the newest
// `keep` step directories. Returns the checkpoint directory.
std::filesystem::path write_checkpoint(
    const std::filesystem::path& out_dir,
    const std::function<void(const std::filesystem::path&)>& save_policy, const TrainerState& state,
    const safetensors::NamedTensors& tensors, int keep);

// The checkpoint `latest` names; throws vla::Error (kIo) when OUT has none.
std::filesystem::path latest_checkpoint(const std::filesystem::path& out_dir);
bool has_checkpoint(const std::filesystem::path& out_dir);

struct LoadedTrainerState {
  TrainerState state;
  std::map<std::string, torch::Tensor> tensors;
};
LoadedTrainerState read_trainer_state(const std::filesystem::path& checkpoint_dir);

}  // namespace vla::train
