// ActionHead: the one interface every action-generation strategy implements (seed 000 §3):
// token bins (token_head.h), DDPM diffusion (diffusion_head.h), flow matching (flow_head.h) and
// grammar-constrained JSON commands (json_head.h). Adding a head: see "Adding a head" in
// docs/models.md.
//
// A head sees the backbone only through a HeadContext: the prefix (images + state + instruction)
// is encoded once per chunk into per-layer keys/values; heads then run as often as they need
// (10 Euler steps, K denoising steps, H·D autoregressive tokens) without re-encoding it.
#pragma once

#include <ATen/core/Generator.h>
#include <torch/torch.h>

#include <cstdint>
#include <optional>
#include <string>

#include "vla/nn/attention.h"
#include "vla/nn/llama.h"

namespace vla::policy {

struct HeadContext {
  // [B, P, W] backbone output (final norm) over the prefix tokens; undefined when the context
  // was encoded for a loss that reads only the cache (Policy::loss in training).
  torch::Tensor prefix;
  nn::KVCache prefix_kv;  // per backbone layer keys/values [B, Hkv, P, Dh]; key_valid [B, P]
  nn::LlamaForCausalLMImpl* backbone = nullptr;  // for heads that keep decoding with the LM

  std::int64_t batch() const {
    return prefix.defined() ? prefix.size(0) : prefix_kv.key_valid.size(0);
  }
  std::int64_t length() const {
    return prefix.defined() ? prefix.size(1) : prefix_kv.key_valid.size(1);
  }
  // A batch-1 context repeated n times (views; the prefix is not recomputed).
  HeadContext expand(std::int64_t n) const;
  // RoPE positions [B, t] of t tokens that follow the prefix, `offset` tokens after its end.
  // Positions count only valid prefix tokens (padding takes none), so a padded training batch
  // and a batch-1 call at inference see the same relative positions.
  torch::Tensor suffix_positions(std::int64_t t, std::int64_t offset = 0) const;
};

class ActionHead : public torch::nn::Module {
 public:
  // Training loss (scalar). Continuous heads take normalized actions [B, H, D]; the JSON head
  // takes command token ids [B, T] int64 padded with -1.
  virtual torch::Tensor loss(const HeadContext& context, const torch::Tensor& targets) = 0;

  // n samples for a batch-1 context -> [n, H, D]: normalized actions for continuous heads; for
  // the JSON head [n, 1, 2] = (distance m, signed angle rad, counter-clockwise positive).
  // `generator` may be undefined (libtorch's default generator is used then).
  virtual torch::Tensor sample(const HeadContext& context, std::int64_t n,
                               c10::optional<at::Generator> generator) = 0;

  virtual std::string kind() const = 0;  // "flow", "diffusion", "token", "json"
  virtual std::int64_t horizon() const = 0;
  virtual std::int64_t action_dim() const = 0;
};

}  // namespace vla::policy
