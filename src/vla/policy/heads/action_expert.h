// ActionExpert: the small transformer shared by the flow-matching and diffusion heads (π0's
// "action expert"). Its H action tokens attend to the backbone's cached prefix keys/values
// (layer i of the expert reads backbone layer ⌊i·Lb/Le⌋) and to each other bidirectionally;
// the prefix never attends to them, so it is encoded once per chunk. Each action token also gets
// a learned step embedding: with bidirectional attention and identical inputs at τ = 0, RoPE
// alone left the tokens of a chunk barely distinguishable (they came out permuted).
//
// Widths: the expert has its own (smaller) hidden and MLP sizes but must use the backbone's head
// count, kv-head count and head dimension, since its queries meet the backbone's keys.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "vla/nn/decoder_kernel.h"
#include "vla/nn/linear.h"
#include "vla/nn/llama.h"
#include "vla/policy/heads/action_head.h"

namespace vla::policy {

struct ExpertConfig {
  std::int64_t hidden_size = 128;
  std::int64_t intermediate_size = 256;
  std::int64_t num_layers = 0;  // 0 = as many as the backbone
  template <class V>
  void visit(V& v) {
    v("hidden_size", hidden_size);
    v("intermediate_size", intermediate_size);
    v("num_layers", num_layers);
  }
  void validate() const;
};

// Sinusoidal embedding of a scalar time in [0, 1] (scaled ×1000 like DDPM steps): t [B] -> [B,
// dim].
torch::Tensor time_embedding(const torch::Tensor& t, std::int64_t dim);

class ActionExpertImpl : public torch::nn::Module {
 public:
  ActionExpertImpl(const ExpertConfig& config, const nn::LlamaConfig& backbone,
                   std::int64_t horizon, std::int64_t action_dim);

  // actions [B, H, D] (noisy), time [B] in [0, 1] -> [B, H, D] (velocity or noise estimate).
  torch::Tensor forward(const HeadContext& context, const torch::Tensor& actions,
                        const torch::Tensor& time);

  // What every step of one chunk shares (RoPE positions, the suffix mask, the time-embedding
  // frequencies): computed once per chunk by the samplers instead of once per step. With grad
  // mode off and plain float weights it also holds the inference kernel's state (RoPE tables,
  // workspace, the output buffer), and forward() then runs decoder_kernel.h: no dispatch and no
  // allocation per step once the first step has grown the workspace.
  struct Prepared {
    torch::Tensor positions, mask, freqs;
    bool kernel = false;            // whether forward() may take the kernel path
    std::int64_t batch = 0;         // context batch the state was built for
    std::vector<float> cos, sin;    // [B, H, Dh/2] RoPE tables of the action tokens
    torch::Tensor mask_rows;        // contiguous bool [B or 1, H, P + H]
    std::vector<float> x, in, hid;  // [H, W], [H, 2W], [H, W] per-row activations
    nn::KernelWorkspace workspace;
    torch::Tensor out;  // [B, H, D]: the kernel's result, reused every step
  };
  Prepared prepare(const HeadContext& context, std::int64_t horizon) const;
  // The returned tensor is prepared.out on the kernel path: valid until the next call with the
  // same `prepared` (the samplers consume it before that).
  torch::Tensor forward(const HeadContext& context, const torch::Tensor& actions,
                        const torch::Tensor& time, Prepared& prepared);

 private:
  bool kernel_supported(const HeadContext& context) const;
  void forward_kernel(const HeadContext& context, const torch::Tensor& actions,
                      const torch::Tensor& time, Prepared& prepared);

  ExpertConfig config_;
  std::int64_t backbone_layers_;
  std::int64_t horizon_;
  nn::Linear action_in_proj_{nullptr}, time_mlp_in_{nullptr}, time_mlp_out_{nullptr};
  nn::Linear action_out_proj_{nullptr};
  torch::Tensor step_embed_;  // [H, W]: which step of the chunk a token is
  std::vector<nn::DecoderLayer> layers_;
  nn::RMSNorm norm_{nullptr};
};
TORCH_MODULE(ActionExpert);

}  // namespace vla::policy
