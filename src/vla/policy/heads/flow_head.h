// Flow-matching action head (π0, seed 000 §3.3).
//
// Training: A^τ = τ A + (1 − τ) ε with ε ~ N(0, I); the expert regresses the velocity A − ε.
// τ follows π0's noise-emphasising Beta: τ = s · (1 − x), x ~ Beta(beta_a, beta_b), defaults
// Beta(1.5, 1) and s = 0.999, so τ is densest near 0 (pure noise), where the velocity is hardest
// to predict, and never reaches 1 (clean actions carry no learning signal).
// Inference: forward Euler from A^0 = noise_scale · ε to τ = 1 with δ = 1 / steps (δ = 0.1,
// 10 steps).
#pragma once

#include "vla/policy/heads/action_expert.h"
#include "vla/policy/heads/action_head.h"

namespace vla::policy {

struct FlowConfig {
  std::int64_t steps = 10;  // Euler steps; δ = 1 / steps
  double beta_a = 1.5;
  double beta_b = 1.0;
  double time_scale = 0.999;  // s
  // Sampling temperature: A^0 = noise_scale · ε. Below 1 the samples concentrate on the
  // trajectory from ε = 0; a policy whose action distribution is multi-modal (search turn vs
  // approach) then stops jumping between modes from one re-plan to the next (docs/training.md).
  double noise_scale = 1.0;
  template <class V>
  void visit(V& v) {
    v("steps", steps);
    v("beta_a", beta_a);
    v("beta_b", beta_b);
    v("time_scale", time_scale);
    v("noise_scale", noise_scale);
  }
  void validate() const;
};

class FlowMatchingHead : public ActionHead {
 public:
  FlowMatchingHead(const FlowConfig& config, const ExpertConfig& expert,
                   const nn::LlamaConfig& backbone, std::int64_t horizon, std::int64_t action_dim);

  torch::Tensor loss(const HeadContext& context, const torch::Tensor& actions) override;
  torch::Tensor sample(const HeadContext& context, std::int64_t n,
                       c10::optional<at::Generator> generator) override;
  std::string kind() const override { return "flow"; }
  std::int64_t horizon() const override { return horizon_; }
  std::int64_t action_dim() const override { return action_dim_; }

  // τ draws of the training distribution ([n] in (0, s]); public so the choice is testable.
  torch::Tensor sample_time(std::int64_t n) const;
  // The Euler integration on an expanded context, from given noise (for per-step timing). The
  // noise is not modified. Per step it runs one expert forward and an in-place update: the
  // action and time buffers are allocated once per chunk, the RoPE positions and the mask too.
  torch::Tensor integrate(const HeadContext& expanded, torch::Tensor noise);
  // One expert evaluation: velocity [n, H, D] at actions a [n, H, D] and times tau [n].
  torch::Tensor velocity(const HeadContext& expanded, const torch::Tensor& a,
                         const torch::Tensor& tau);
  // a += dt · v in place, allocation-free for contiguous float tensors (the hot loop's update).
  static void euler_update(torch::Tensor& a, const torch::Tensor& v, double dt);
  // tau[:] = value in place, allocation-free for contiguous float tensors.
  static void fill_time(torch::Tensor& tau, double value);
  // The per-chunk state of integrate() and one of its steps (τ = t, then a += dt · v(a, τ)), for
  // the allocation test and per-step timing: allocation-free after the first step of a chunk
  // when grad mode is off (the expert's kernel path, action_expert.h).
  ActionExpertImpl::Prepared prepare(const HeadContext& expanded) const;
  torch::Tensor step(const HeadContext& expanded, torch::Tensor& a, torch::Tensor& tau, double t,
                     double dt, ActionExpertImpl::Prepared& prepared);

 private:
  FlowConfig config_;
  std::int64_t horizon_, action_dim_;
  ActionExpert expert_{nullptr};
};

}  // namespace vla::policy
