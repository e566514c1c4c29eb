// Diffusion action head: DDPM ε-prediction (Octo / GR00T style, seed 000 §3.2).
//
// Training: t ~ U{0..T−1}, x_t = √ᾱ_t x_0 + √(1−ᾱ_t) ε; the expert predicts ε (MSE).
// Sampling: "ddpm" runs all T ancestral steps; "ddim" runs `sample_steps` deterministic DDIM
// (η = 0) steps over an evenly spaced subset of the T training steps.
// Schedules: "cosine" (Nichol & Dhariwal, squaredcos_cap_v2) or "linear" (β from 1e-4 to 0.02,
// rescaled by 1000 / T so short schedules still end near pure noise).
// Actions are min/max-normalized to [−1, 1] by default for this head and the x_0 estimate is
// clipped to ±1 (Diffusion Policy): at the noisiest steps √ᾱ_t is tiny and an unclipped
// x_0 = (x_t − √(1−ᾱ_t) ε̂) / √ᾱ_t amplifies any error in ε̂ by orders of magnitude.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vla/policy/heads/action_expert.h"
#include "vla/policy/heads/action_head.h"

namespace vla::policy {

struct DiffusionConfig {
  std::int64_t train_steps = 100;   // T
  std::string schedule = "cosine";  // "cosine" | "linear"
  std::string sampler = "ddim";     // "ddim" | "ddpm"
  std::int64_t sample_steps = 10;   // DDIM steps (ddpm always uses T)
  double clip_sample = 1.0;         // > 0: clamp the x_0 estimate to ±clip_sample (0 = off)
  void validate() const;
};
void to_json(nlohmann::json& j, const DiffusionConfig& c);
void from_json(const nlohmann::json& j, DiffusionConfig& c);

// ᾱ_t for t = 0..T−1 ([T] float64 → float32).
torch::Tensor diffusion_alphas_cumprod(const DiffusionConfig& config);

class DiffusionHead : public ActionHead {
 public:
  DiffusionHead(const DiffusionConfig& config, const ExpertConfig& expert,
                const nn::LlamaConfig& backbone, std::int64_t horizon, std::int64_t action_dim);

  torch::Tensor loss(const HeadContext& context, const torch::Tensor& actions) override;
  torch::Tensor sample(const HeadContext& context, std::int64_t n,
                       c10::optional<at::Generator> generator) override;
  std::string kind() const override { return "diffusion"; }
  std::int64_t horizon() const override { return horizon_; }
  std::int64_t action_dim() const override { return action_dim_; }

 private:
  torch::Tensor predict_eps(const HeadContext& c, const torch::Tensor& x, std::int64_t t);
  // x_0 estimate (clipped) and the noise consistent with it.
  std::pair<torch::Tensor, torch::Tensor> estimate_x0(const torch::Tensor& x,
                                                      const torch::Tensor& eps, double abar) const;

  DiffusionConfig config_;
  std::int64_t horizon_, action_dim_;
  std::vector<double> abar_;  // ᾱ_t
  ActionExpert expert_{nullptr};
};

}  // namespace vla::policy
