// Token action head (RT-2 / OpenVLA, seed 000 §3.1): each action dimension is cut into K uniform
// bins (K = 256) over [-1, 1]: the policy's normalizer maps each dimension's dataset bounds
// (min/max, or the 1st/99th percentile as OpenVLA does) to ±1, and values outside are clipped.
// The K bin tokens are rows appended to the backbone's vocabulary (own embedding and output
// rows); the chunk is decoded autoregressively, dimension by dimension, step by step
// (H·D tokens), continuing the backbone's KV cache after the prefix. De-tokenization maps a bin
// to its centre, so the quantization error is at most 1/K in normalized units.
// Loss: cross-entropy over the H·D teacher-forced tokens. With `first_step_weight` w > 1 the D
// tokens of the chunk's first step count w times. Why: a smooth chunk's later tokens follow from
// the tokens before them, so most of a uniform loss teaches copying; only the first step must be
// read from the observation, and it is the step a policy that re-plans every step executes.
#pragma once

#include <functional>

#include "vla/nn/linear.h"
#include "vla/policy/heads/action_head.h"

namespace vla::policy {

struct TokenConfig {
  std::int64_t bins = 256;         // K
  double temperature = 1.0;        // sampling temperature; 0 = greedy (argmax)
  double first_step_weight = 1.0;  // loss weight of the first step's D tokens (others 1)
  template <class V>
  void visit(V& v) {
    v("bins", bins);
    v("temperature", temperature);
    v("first_step_weight", first_step_weight);
  }
  void validate() const;
};

class TokenHead : public ActionHead {
 public:
  TokenHead(const TokenConfig& config, const nn::LlamaConfig& backbone, std::int64_t horizon,
            std::int64_t action_dim);

  torch::Tensor loss(const HeadContext& context, const torch::Tensor& actions) override;
  torch::Tensor sample(const HeadContext& context, std::int64_t n,
                       c10::optional<at::Generator> generator) override;
  std::string kind() const override { return "token"; }
  std::int64_t horizon() const override { return horizon_; }
  std::int64_t action_dim() const override { return action_dim_; }

  // Greedy decoding without a KV cache: before every token the prefix is encoded again
  // (`encode` returns a fresh batch-1 context) and the whole suffix so far is re-run. The
  // baseline that the cached sample() is measured against (`vla bench`); at temperature 0 it
  // yields the same bins as sample(). -> [1, H, D] normalized actions.
  torch::Tensor sample_recompute(const std::function<HeadContext()>& encode);

  // Normalized actions [..] -> bin ids (int64), and bin ids -> bin centres.
  torch::Tensor tokenize(const torch::Tensor& actions) const;
  torch::Tensor detokenize(const torch::Tensor& bins) const;
  // Max and mean |a − centre(bin(a))| over `actions` (normalized units, clipped to ±1 first).
  std::pair<double, double> quantization_error(const torch::Tensor& actions) const;

 private:
  torch::Tensor embed_inputs(const torch::Tensor& bins);  // teacher-forced inputs [B, N, W]

  TokenConfig config_;
  std::int64_t horizon_, action_dim_;
  torch::nn::Embedding action_embed_{nullptr};  // the K appended vocabulary rows
  torch::Tensor begin_;                         // [W] "start of actions" input
  torch::nn::Embedding slot_embed_{nullptr};    // which (step, dimension) comes next
  nn::Linear action_lm_head_{nullptr};          // W -> K logits
};

}  // namespace vla::policy
