// LatentActionModel: a VQ-VAE over frame pairs (seed 004, WholeBodyVLA stage I). It learns a
// discrete token for "what changed between these two frames" from action-free video:
//
//   action encoder   [current ‖ future] (channels stacked) -> stride-2 convs -> mean pool
//                    -> Linear -> T latent tokens z [B, T, D]
//   codebook         VqCodebook: each token -> nearest code (straight-through), indices [B, T]
//   decoder          current -> stride-2 convs (skip features per level); from the coarsest level
//                    up, FiLM(features; code), then conv-transposes over
//                    [features ‖ skip ‖ code broadcast over the grid] -> the change Δ [B, C, H, W]
//   prediction       current + Δ (not clamped), the predicted future frame
//   loss             MSE(prediction, future) + codebook loss + commitment loss (vq_codebook.h)
//
// The code is the decoder's only view of the future, so the reconstruction loss makes it carry
// the motion. Frames are float in [0, 1], [B, C, H, W], H = W = image_size. The defaults
// (64 × 64 RGB, widths 16/32/64, K = 16, D = 32, one token) have 170,771 parameters.
// Saving: every parameter and buffer (the EMA codebook included) is in named_parameters() /
// named_buffers(), so torch::save or the safetensors helpers round-trip the model.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "vla/nn/film.h"
#include "vla/nn/vq_codebook.h"

namespace vla::nn {

struct LatentActionConfig {
  std::int64_t image_size = 64;                       // H = W; divisible by 2^channels.size()
  std::int64_t image_channels = 3;                    // C of each frame
  std::vector<std::int64_t> channels = {16, 32, 64};  // one stride-2 level each, fine to coarse
  std::int64_t latent_tokens = 1;                     // T codes per frame pair
  VqCodebookOptions codebook;  // K, D (the width of one token), β, EMA, restarts

  // Throws vla::Error (invalid argument) naming the field to fix.
  void validate() const;
};

struct LatentActionOutput {
  torch::Tensor reconstruction;       // [B, C, H, W] current + predicted change, not clamped
  torch::Tensor indices;              // [B, T] int64
  torch::Tensor reconstruction_loss;  // scalar MSE
  torch::Tensor codebook_loss;        // scalar (no gradient with the EMA codebook)
  torch::Tensor commitment_loss;      // scalar, β applied
  torch::Tensor loss;                 // the sum of the three
  double perplexity = 0.0;            // of this batch's codes
};

class LatentActionModelImpl : public torch::nn::Module {
 public:
  explicit LatentActionModelImpl(const LatentActionConfig& config = {});

  // current, future [B, C, H, W] float in [0, 1].
  LatentActionOutput forward(const torch::Tensor& current, const torch::Tensor& future);
  // Continuous latents before quantisation, [B, T, D].
  torch::Tensor encode(const torch::Tensor& current, const torch::Tensor& future);
  // The tokens of each pair, [B, T] int64, for labelling videos: no gradient, and the codebook
  // is not updated even in training mode (usage statistics still accumulate).
  torch::Tensor encode_indices(const torch::Tensor& current, const torch::Tensor& future);
  // The future frame predicted from `current` and code vectors [B, T, D].
  torch::Tensor decode(const torch::Tensor& current, const torch::Tensor& codes);
  // The same from tokens [B, T] int64 (a policy's predicted latent actions).
  torch::Tensor predict(const torch::Tensor& current, const torch::Tensor& indices);

  const LatentActionConfig& config() const { return config_; }
  VqCodebook codebook{nullptr};

 private:
  void check_frames(const torch::Tensor& frames, const char* name) const;

  LatentActionConfig config_;
  torch::nn::ModuleList action_convs{nullptr};  // [current ‖ future] -> coarsest features
  torch::nn::Linear to_latent{nullptr};         // pooled features -> T · D
  torch::nn::ModuleList frame_convs{nullptr};   // current -> skip features per level
  torch::nn::ModuleList up_convs{nullptr};      // coarse to fine, the last one to C channels
  torch::nn::ModuleList films{nullptr};         // code -> FiLM of each up level's input
};
TORCH_MODULE(LatentActionModel);

}  // namespace vla::nn
