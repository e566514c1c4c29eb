// Linear: a dense layer y = x Wᵀ + b that can carry a LoRA adapter or a MoE-LoRA adapter.
//
// Every projection in vla::nn is this class, so LoRA can be attached to any of them by name
// (see lora.h). Parameter names follow PyTorch / PEFT: "weight", "bias", "lora_A", "lora_B",
// and for MoE-LoRA "lora_scale_head.weight/bias".
//
//   plain     y = x Wᵀ + b
//   LoRA      y = x Wᵀ + b + (α/r) · B A dropout(x)              A [r, in], B [out, r]
//   MoE-LoRA  y = x Wᵀ + b + (α/r) · Σ_i λ_i(x) B_i A_i dropout(x) A [E, r, in], B [E, out, r]
//             λ(x) = softmax(scale_head(x)) over the E experts, per token.
//   gated     y = x Wᵀ + b + λ_a(x) (α/r) B A x + λ_l(x) (α'/r') B' A' dropout(x)
//             (InstructVLA stage 2): a LoRA layer (the action adapter, A/B) given a second,
//             language adapter "lora_lang_A/B" and a scale head "lora_gate": λ = 2 σ(gate(x)),
//             per token. The gate starts at zero weights, so λ = 1 and (with B' = 0) the layer
//             computes exactly what the action adapter did: stage 2 starts at the Expert, which
//             a softmax over the two adapters cannot (it would halve the action adapter).
#pragma once

#include <torch/torch.h>

#include <cstdint>

namespace vla::nn {

// The adapter settings of one layer (seed 001 Table 4.2). `num_experts` > 1 makes it MoE-LoRA.
struct AdapterOptions {
  std::int64_t rank = 16;
  double alpha = 32.0;   // scaling numerator: the update is multiplied by alpha / rank
  double dropout = 0.0;  // on the adapter input only, training mode only
  std::int64_t num_experts = 1;
};

class LinearImpl : public torch::nn::Module {
 public:
  LinearImpl(std::int64_t in_features, std::int64_t out_features, bool bias = true);

  // x [..., in] -> [..., out].
  torch::Tensor forward(const torch::Tensor& x);

  // Adds a (MoE-)LoRA adapter: A gets Kaiming-uniform values, B zeros, so the layer's output is
  // unchanged until the adapter trains. Throws if an adapter is already present.
  void add_adapter(const AdapterOptions& options);
  bool has_adapter() const { return lora_A_.defined(); }
  bool is_moe() const { return !scale_head_.is_empty(); }
  // Adds the language adapter and the gate to a layer with a plain LoRA adapter (see "gated"
  // above); throws if the layer has none, has a MoE one, is merged or is gated already.
  void add_language_adapter(const AdapterOptions& options);
  bool is_gated() const { return !gate_.is_empty(); }
  const AdapterOptions& adapter_options() const { return adapter_; }

  // Folds (α/r)·B A into W so inference pays nothing; unmerge subtracts it again. MoE-LoRA
  // cannot be merged (its gates depend on the input) and throws.
  void merge();
  void unmerge();
  bool merged() const { return merged_; }

  // Per-token gates λ [..., E] of a MoE-LoRA layer for input x [..., in]; of a gated layer,
  // [..., 2] = (λ_action, λ_language).
  torch::Tensor gates(const torch::Tensor& x);

  std::int64_t in_features() const { return in_; }
  std::int64_t out_features() const { return out_; }

  torch::Tensor weight;  // [out, in]
  torch::Tensor bias;    // [out] or undefined

  torch::Tensor lora_A() const { return lora_A_; }
  torch::Tensor lora_B() const { return lora_B_; }

 private:
  torch::Tensor delta_weight() const;  // (α/r)·B A, [out, in]

  std::int64_t in_;
  std::int64_t out_;
  AdapterOptions adapter_;
  torch::Tensor lora_A_;  // [r, in] or [E, r, in]
  torch::Tensor lora_B_;  // [out, r] or [E, out, r]
  torch::nn::Linear scale_head_{nullptr};
  AdapterOptions language_;
  torch::Tensor lang_A_;  // [r', in]
  torch::Tensor lang_B_;  // [out, r']
  torch::nn::Linear gate_{nullptr};
  bool merged_ = false;
};
TORCH_MODULE(Linear);

}  // namespace vla::nn
