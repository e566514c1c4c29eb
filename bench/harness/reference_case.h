// A reference case: a policy saved as a checkpoint directory plus the exact tensors one
// Policy::act call consumed, written so the PyTorch reference (bench/reference/vla_reference.py)
// can recompute the same actions.
//
// dir/model/             config.json, model.safetensors, tokenizer.json (Policy::save)
// dir/inputs.safetensors images [1, N_cam, 3, S, S] f32, state [1, D_s] f32 (raw), text_ids
//                        [1, T] i64, text_valid [1, T] bool (each only if the config uses it),
//                        noise [1, H, D] f32 (flow head: the draw act() made), expected_actions
//                        [H, D] f32 (what act() returned), expected_kv.<layer>.key|value
//                        [1, Hkv, P, Dh] (the backbone's prefix cache)
//
// Parity needs deterministic heads: flow (any), token with temperature 0. Others throw.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <vector>

#include "vla/core/observation.h"
#include "vla/policy/policy.h"

namespace vla::bench {

struct ReferenceCase {
  std::filesystem::path model_dir;
  std::filesystem::path inputs;
  torch::Tensor actions;  // [H, D] from Policy::act with new_episode(seed)
};

// Saves `policy` and the inputs of act(observation, new_episode(seed)) under `dir` (created).
// The policy must be in eval mode.
ReferenceCase write_reference_case(const policy::Policy& policy, const Observation& observation,
                                   std::uint64_t seed, const std::filesystem::path& dir);

// The training batch of the reference's training step: one observation each (instructions
// padded to the batch's longest, as make_batch does) with fixed random action chunks. Writes
// `file`: the batch's inputs (images, state, text_ids, text_valid as in inputs.safetensors, with
// batch B; the reference trains on these), actions_norm [B, H, D] f32 (the chunks after the
// policy's action normalizer, what the loss reads) and expected_loss [1] f32 (Policy::loss on that
// batch, grad mode on: the training path). Returns the loss. Only the token loss is deterministic
// (flow draws noise and times).
double write_train_case(const policy::Policy& policy, const std::vector<Observation>& observations,
                        const std::filesystem::path& file);
// The same for `batch` copies of `observation` (what `vla bench` trains on).
double write_train_case(const policy::Policy& policy, const Observation& observation,
                        std::int64_t batch, const std::filesystem::path& file);

}  // namespace vla::bench
