// Diffusion action head: DDPM ε-prediction (Octo / GR00T style, seed 000 §3.2).
//
// Training: t ~ U{0..T−1}, x_t = √ᾱ_t x_0 + √(1−ᾱ_t) ε; the loss is DDPM's ε MSE, each sample
// weighted by min(1, 5 / SNR_t) (Min-SNR-γ, γ = 5) so the near-clean steps cannot spike it.
// Since the ε error is √SNR_t times the x̂_0 error, that is an x̂_0 MSE weighted by min(SNR_t, 5):
// at the noisiest steps (SNR ≈ 0.01 and below) the x̂_0 estimate, which is where the observation
// picks the chunk's coarse shape (turn in place or drive), is barely trained. `loss_weight:
// snr_clamp` weights the x̂_0 MSE by clamp(SNR_t, 1, 5) instead (the "truncated SNR" weighting
// of Salimans & Ho 2022, capped as Min-SNR): the noisy steps count as much as in flow matching.
// The ε estimate keeps an exact skip from x_t: the expert's output is read as a denoised chunk
// x̂_0 and ε̂ = (x_t − √ᾱ_t x̂_0) / √(1−ᾱ_t). Why: the expert ends in an RMSNorm, so its raw
// output cannot grow with its input; as a direct ε regressor it under-shot noise draws in the
// tails (|ε| ≈ 3.6), and since DDIM is deterministic that bias never washed out: the chunk row
// drawn there ended at the clip bound (a tiny image+text overfit missed one of four examples at
// 10, 50 or 100 DDIM steps; DDPM's fresh noise hid it). x̂_0 stays in the bounded data range.
// Sampling: "ddpm" runs all T ancestral steps; "ddim" runs `sample_steps` deterministic DDIM
// (η = 0) steps over an evenly spaced subset of the T training steps.
// Schedules: "cosine" (Nichol & Dhariwal, squaredcos_cap_v2) or "linear" (β from 1e-4 to 0.02,
// rescaled by 1000 / T so short schedules still end near pure noise).
// Actions are min/max-normalized to [−1, 1] by default for this head and x̂_0 is clipped to
// ±clip_sample (Diffusion Policy), ε̂ recomputed from the clipped x̂_0: at the noisiest steps
// (cosine ᾱ_{T−1} ≈ 2e-7) any x_0 read back from ε̂ would amplify its error by 1/√ᾱ_t.
#pragma once

#include <string>

#include "vla/policy/heads/action_expert.h"
#include "vla/policy/heads/action_head.h"

namespace vla::policy {

struct DiffusionConfig {
  std::int64_t train_steps = 100;       // T
  std::string schedule = "cosine";      // "cosine" | "linear"
  std::string sampler = "ddim";         // "ddim" | "ddpm"
  std::int64_t sample_steps = 10;       // DDIM steps (ddpm always uses T)
  double clip_sample = 1.0;             // > 0: clamp the x_0 estimate to ±clip_sample (0 = off)
  double noise_scale = 1.0;             // sampling temperature: x_T = noise_scale · ε (as flow's)
  std::string loss_weight = "min_snr";  // "min_snr" | "snr_clamp" (x̂_0 MSE weight, see above)
  template <class V>
  void visit(V& v) {
    v("train_steps", train_steps);
    v("schedule", schedule);
    v("sampler", sampler);
    v("sample_steps", sample_steps);
    v("clip_sample", clip_sample);
    v("noise_scale", noise_scale);
    v("loss_weight", loss_weight);
  }
  void validate() const;
};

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
  // Expert call at step t: the clipped x̂_0 [B, H, D] and the ε̂ consistent with it and x.
  std::pair<torch::Tensor, torch::Tensor> denoise(const HeadContext& c, const torch::Tensor& x,
                                                  std::int64_t t);

  DiffusionConfig config_;
  std::int64_t horizon_, action_dim_;
  std::vector<double> abar_;  // ᾱ_t
  ActionExpert expert_{nullptr};
};

}  // namespace vla::policy
