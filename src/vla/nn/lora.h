// Parameter-efficient fine-tuning: attach LoRA / MoE-LoRA adapters to the Linear layers of a
// model chosen by name pattern, freeze everything else, merge/unmerge, and report counts.
//
// Target patterns (seed 001 Table 4.2):
//   "q_proj", "self_attn.q_proj"   a name without '*' matches a module whose dotted path ends
//                                  with it (component-wise: "q_proj" never matches "xq_proj")
//   "model.layers.*.mlp.*"         a pattern with '*' is a glob over the whole dotted path
//                                  ('*' matches any characters, dots included)
//   "attention_modules"            q_proj, k_proj, v_proj, o_proj
//   "mlp_modules"                  gate_proj, up_proj, down_proj (and fc1, fc2 of ViT MLPs)
//   "language_layers"              every Linear under a "model.layers." path (the decoder)
//   "vision_layers"                every Linear under a "vision." path (the image encoder)
// Group names combine with each other by intersection when both a group of layers
// (language_layers / vision_layers) and a group of modules are given, as PEFT's
// finetune_vision_layers / finetune_attention_modules flags do.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "vla/nn/linear.h"

namespace vla::nn {

enum class LoraBias { kNone, kAll, kLoraOnly };  // which bias terms train alongside adapters

struct LoraConfig {
  std::int64_t rank = 16;     // r, typically 4..64; 0 = no adapters (see disabled())
  double alpha = 32.0;        // lora_alpha, usually 2 r
  double dropout = 0.0;       // lora_dropout
  std::string bias = "none";  // "none" | "all" | "lora_only" (parse_lora_bias)
  std::vector<std::string> target_modules = {"q_proj", "v_proj"};
  std::int64_t num_experts = 1;  // > 1: MoE-LoRA with a per-token scale head

  bool enabled() const { return rank > 0; }
  static LoraConfig disabled() {
    LoraConfig c;
    c.rank = 0;
    return c;
  }
  template <class V>
  void visit(V& v) {
    v("rank", rank);
    v("alpha", alpha);
    v("dropout", dropout);
    v("bias", bias);
    v("target_modules", target_modules);
    v("num_experts", num_experts);
  }

  void validate() const;  // throws kBadConfig naming the bad field
};

LoraBias parse_lora_bias(const std::string& name);  // "none" | "all" | "lora_only"
std::string to_string(LoraBias bias);

// True when the module at dotted `path` is selected by `patterns` (rules above).
bool matches_target(const std::string& path, const std::vector<std::string>& patterns);

// Attaches adapters to every matching Linear under `root`, then sets requires_grad: adapter
// parameters (and biases per `config.bias`) train, everything else is frozen. Returns the
// dotted paths of the adapted layers; throws kBadConfig if none matched.
std::vector<std::string> apply_lora(torch::nn::Module& root, const LoraConfig& config,
                                    std::uint64_t seed = 0);

// InstructVLA stage 2: beside the action adapter of every matching Linear that has a plain
// LoRA adapter, a language adapter and the per-token gate between the two ("gated" in
// linear.h). Then only the language adapters and gates train; everything else, the action
// adapters included, is frozen. Returns the adapted paths; throws kBadConfig if none matched or
// `config` asks for several experts or a bias mode.
std::vector<std::string> add_language_lora(torch::nn::Module& root, const LoraConfig& config,
                                           std::uint64_t seed = 0);

// Merge / unmerge every adapted Linear under `root` that can be (not MoE-LoRA, not gated).
void merge_lora(torch::nn::Module& root);
void unmerge_lora(torch::nn::Module& root);

// Trainable parameters one adapted Linear(in, out) adds: r (in + out) for LoRA;
// E r (in + out) + E (in + 1) for MoE-LoRA (the scale head).
std::int64_t lora_parameter_count(std::int64_t in_features, std::int64_t out_features,
                                  const LoraConfig& config);

// Total and trainable parameter counts (seed 001 Table 5.2).
struct ParameterReport {
  std::int64_t total = 0;
  std::int64_t trainable = 0;
  std::int64_t adapter = 0;  // parameters whose name contains "lora_"
  double trainable_percent() const { return total ? 100.0 * trainable / total : 0.0; }
  std::string to_string() const;  // "total 1.23M, trainable 45.6K (3.70%), adapter 45.6K"
};
ParameterReport parameter_report(const torch::nn::Module& root);

// "12.3M" / "45.6K" / "789".
std::string human_count(std::int64_t n);

}  // namespace vla::nn
