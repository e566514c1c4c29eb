// Fused training ops: autograd functions with hand-written backward passes for the pieces of a
// decoder/ViT layer that eager libtorch runs as many small ops (RMSNorm, SwiGLU, the q/k/v head
// split with RoPE, masked grouped-query attention). They exist because at the policies' widths a
// training step spends as much time in dispatch, temporaries and elementwise passes as in the
// matrix products; each op here is one pass forward and one backward (plus BLAS products on raw
// buffers for attention, no per-head select/copy).
//
// Contract: the same values and gradients as the eager ops (llama.cpp, attention.cpp, rope.h)
// within float rounding — tests/nn/training_ops_test.cpp compares each op, and
// tests/bench/fused_training_parity_test.cpp whole policies' losses and gradients. Float CPU
// tensors only; the modules use these only when fused_training() is on, grad mode is on and no
// LoRA adapter is attached (fused_training_applies in attention.h), and keep the eager ops
// otherwise (inference has its own kernels: decoder_kernel.h, vit_kernel.h).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <initializer_list>
#include <utility>

namespace vla::nn {

// Process-wide switch, default on: off makes every module use its eager ops again (the
// reference the fused path is checked and measured against).
bool fused_training();
void set_fused_training(bool on);

// x [..., C] / sqrt(mean(x², -1) + eps) · weight [C].
torch::Tensor rms_norm_fused(const torch::Tensor& x, const torch::Tensor& weight, double eps);

// silu(gate) · up for gate_up [..., 2I] holding gate in its first I columns, up in the last I:
// the output of the fused gate/up projection -> [..., I].
torch::Tensor swiglu_fused(const torch::Tensor& gate_up);

// RoPE tables cos/sin [B or 1, T, head_dim / 2] (float) for positions [B or 1, T] (integer or
// float), the frequencies of rope.h.
std::pair<torch::Tensor, torch::Tensor> rope_tables(const torch::Tensor& positions,
                                                    std::int64_t head_dim, double theta);

struct Heads {
  torch::Tensor q, k, v;  // [B, H, T, Dh], [B, Hkv, T, Dh], [B, Hkv, T, Dh], contiguous
};
// Splits the fused projection qkv [B, T, (H + 2·Hkv)·Dh] (q heads, then k, then v) into heads,
// rotating q and k with the tables of rope_tables() when cos is defined.
Heads split_heads_fused(const torch::Tensor& qkv, std::int64_t num_heads, std::int64_t num_kv_heads,
                        std::int64_t head_dim, const torch::Tensor& cos, const torch::Tensor& sin);

// softmax(scale · q kᵀ, masked) v with grouped heads (query head i reads kv head i / (H / Hkv)):
// q [B, H, T, Dh], k/v [B, Hkv, S, Dh], mask [B or 1, T, S] bool (true = attend) or undefined.
// -> [B, H, T, Dh]. A fully masked row attends uniformly, as grouped_attention does.
torch::Tensor attention_fused(const torch::Tensor& q, const torch::Tensor& k,
                              const torch::Tensor& v, const torch::Tensor& mask, double scale);

// One weight for several projections with the same input: their weights concatenated along
// the output rows (gradients flow back to each parameter).
torch::Tensor fused_weight(std::initializer_list<torch::Tensor> weights);

}  // namespace vla::nn
