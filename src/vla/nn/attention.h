// Multi-head self-attention with grouped-query heads, RoPE, a KV cache and arbitrary boolean
// masks, written from matmul/softmax (the C++ frontend's TransformerEncoder lacks PyTorch's fused
// fast path and was measured slower; see NOTES.md).
//
// Parameter names follow Hugging Face: q_proj, k_proj, v_proj, o_proj. The q/k/v weights are
// separate parameters (checkpoints keep their names and shapes) but live in three adjacent slices
// of one [(H + 2 Hkv)·Dh, C] buffer, so the inference kernel projects them with one product.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <initializer_list>
#include <vector>

#include "vla/nn/linear.h"

namespace vla::nn {

struct AttentionOptions {
  std::int64_t hidden_size = 256;
  std::int64_t num_heads = 4;
  std::int64_t num_kv_heads = 4;  // divides num_heads; fewer = grouped-query attention
  std::int64_t head_dim = 0;      // 0 = hidden_size / num_heads
  bool use_rope = true;
  double rope_theta = 10000.0;
  bool bias = false;  // Llama: none; ViT: biases on q/k/v/o
  std::int64_t resolved_head_dim() const { return head_dim ? head_dim : hidden_size / num_heads; }
};

// Keys and values of earlier tokens for one layer, after RoPE: [B, Hkv, S, Dh].
struct LayerKV {
  torch::Tensor key;
  torch::Tensor value;
  bool empty() const { return !key.defined(); }
  std::int64_t length() const { return key.defined() ? key.size(2) : 0; }
};

// Per-layer keys/values of a sequence plus which key positions are real tokens.
struct KVCache {
  std::vector<LayerKV> layers;
  torch::Tensor key_valid;  // [B, S] bool
  std::int64_t length() const { return layers.empty() ? 0 : layers.front().length(); }
  // Repeats a batch-1 cache n times along the batch (views; no copy).
  KVCache expand(std::int64_t n) const;
};

class AttentionImpl : public torch::nn::Module {
 public:
  explicit AttentionImpl(const AttentionOptions& options);

  // x [B, T, C]; positions [B, T] int64 (ignored without RoPE); past: cached keys/values of S
  // earlier tokens or nullptr; mask [B or 1, T, S + T] bool (true = attend) or undefined (all).
  // When `present` is given it receives past + this call's keys/values ([B, Hkv, S + T, Dh]).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& positions, const LayerKV* past,
                        const torch::Tensor& mask, LayerKV* present);

  // Only the keys/values forward() would put in `present` (past + this call's, after RoPE),
  // without the attention itself: for a layer whose output nobody reads.
  LayerKV project_kv(const torch::Tensor& x, const torch::Tensor& positions, const LayerKV* past);

  const AttentionOptions& options() const { return options_; }

  Linear q_proj{nullptr}, k_proj{nullptr}, v_proj{nullptr}, o_proj{nullptr};

 private:
  // forward() in training (training_ops.h): fused q/k/v product, head split + RoPE and attention
  // as single autograd ops.
  torch::Tensor forward_fused(const torch::Tensor& x, const torch::Tensor& positions,
                              const LayerKV* past, const torch::Tensor& mask, LayerKV* present);
  AttentionOptions options_;
};
TORCH_MODULE(Attention);

// Whether a module may run `l` through the fused training ops now (training_ops.h): the
// switch is on, grad mode is on, float CPU weights, no LoRA adapter.
bool fused_training_applies(const LinearImpl& l);

// Moves the weights of `linears` (same input width) into adjacent rows of one new buffer, in
// order, keeping their values and their parameter objects.
void fuse_weights(std::initializer_list<LinearImpl*> linears);

// Scaled dot-product attention with grouped heads: q [B, H, T, Dh], k/v [B, Hkv, S, Dh],
// mask [B or 1, T, S] bool or undefined -> [B, H, T, Dh]. Fully masked rows give zeros' average
// (uniform weights) rather than NaN.
torch::Tensor grouped_attention(const torch::Tensor& q, const torch::Tensor& k,
                                const torch::Tensor& v, const torch::Tensor& mask);

}  // namespace vla::nn
