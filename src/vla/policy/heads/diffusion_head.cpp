#include "vla/policy/heads/diffusion_head.h"

#include <algorithm>
#include <cmath>

#include "vla/core/error.h"
#include "vla/core/rng_torch.h"

namespace vla::policy {

void DiffusionConfig::validate() const {
  if (train_steps < 2 || train_steps > 100000) {
    throw_bad_config("policy.diffusion.train_steps must be in [2, 100000], got " +
                     std::to_string(train_steps));
  }
  if (schedule != "cosine" && schedule != "linear") {
    throw_bad_config("policy.diffusion.schedule must be cosine or linear, got '" + schedule + "'");
  }
  if (sampler != "ddim" && sampler != "ddpm") {
    throw_bad_config("policy.diffusion.sampler must be ddim or ddpm, got '" + sampler + "'");
  }
  if (sample_steps < 1 || sample_steps > train_steps) {
    throw_bad_config("policy.diffusion.sample_steps must be in [1, train_steps]");
  }
  if (loss_weight != "min_snr" && loss_weight != "snr_clamp") {
    throw_bad_config("policy.diffusion.loss_weight must be min_snr or snr_clamp, got '" +
                     loss_weight + "'");
  }
  if (!(noise_scale >= 0) || noise_scale > 10) {
    throw_bad_config("policy.diffusion.noise_scale must be in [0, 10], got " +
                     std::to_string(noise_scale));
  }
}

namespace {
constexpr double kMinSnrGamma = 5.0;

std::vector<double> abar_table(const DiffusionConfig& c) {
  const std::int64_t t_max = c.train_steps;
  std::vector<double> betas(static_cast<std::size_t>(t_max));
  if (c.schedule == "cosine") {
    auto f = [&](double t) {
      const double s = 0.008;
      const double v = std::cos((t / t_max + s) / (1 + s) * M_PI / 2);
      return v * v;
    };
    for (std::int64_t i = 0; i < t_max; ++i) betas[i] = std::min(1.0 - f(i + 1.0) / f(i), 0.999);
  } else {
    const double scale = 1000.0 / static_cast<double>(t_max);
    const double lo = 1e-4 * scale, hi = std::min(0.02 * scale, 0.999);
    for (std::int64_t i = 0; i < t_max; ++i) betas[i] = lo + (hi - lo) * i / (t_max - 1.0);
  }
  std::vector<double> abar(betas.size());
  double prod = 1.0;
  for (std::size_t i = 0; i < betas.size(); ++i) abar[i] = (prod *= 1.0 - betas[i]);
  return abar;
}
}  // namespace

torch::Tensor diffusion_alphas_cumprod(const DiffusionConfig& config) {
  auto a = abar_table(config);
  return torch::tensor(a, torch::kDouble).to(torch::kFloat);
}

DiffusionHead::DiffusionHead(const DiffusionConfig& config, const ExpertConfig& expert,
                             const nn::LlamaConfig& backbone, std::int64_t horizon,
                             std::int64_t action_dim)
    : config_(config), horizon_(horizon), action_dim_(action_dim) {
  config_.validate();
  abar_ = abar_table(config_);
  expert_ = register_module("expert", ActionExpert(expert, backbone, horizon, action_dim));
}

torch::Tensor DiffusionHead::loss(const HeadContext& ctx, const torch::Tensor& x0) {
  const std::int64_t b = x0.size(0);
  const auto gen = scoped_torch_generator();  // Policy::loss's generator
  torch::Tensor t = torch::randint(0, config_.train_steps, {b}, gen, torch::kLong);
  torch::Tensor abar = diffusion_alphas_cumprod(config_).index_select(0, t).view({b, 1, 1});
  torch::Tensor eps = torch::randn(x0.sizes(), gen, x0.options());
  torch::Tensor xt = abar.sqrt() * x0 + (1.0 - abar).sqrt() * eps;
  torch::Tensor x0_hat = expert_->forward(ctx, xt, t.to(torch::kFloat) / config_.train_steps);
  torch::Tensor snr = abar / (1.0 - abar);
  if (config_.loss_weight == "snr_clamp") {
    // x̂_0 MSE weighted by clamp(SNR, 1, γ): noisy steps keep weight 1 (see the header).
    torch::Tensor weight = snr.clamp(1.0, kMinSnrGamma).detach();
    return (weight * (x0_hat - x0).pow(2)).mean();
  }
  torch::Tensor eps_hat = (xt - abar.sqrt() * x0_hat) / (1.0 - abar).sqrt();
  // Min-SNR-γ truncation (Hang et al. 2023): the ε error equals √SNR_t·(x̂_0 − x_0), so at the
  // cleanest steps (cosine 1 − ᾱ_0 ≈ 1e-4, SNR ≈ 1e4) one batch could spike the loss by 10⁴;
  // weighting by min(1, γ / SNR_t) caps it at γ·|x̂_0 − x_0|² and leaves noisy steps unchanged.
  torch::Tensor weight = (kMinSnrGamma / snr).clamp_max(1.0).detach();
  return (weight * (eps_hat - eps).pow(2)).mean();
}

std::pair<torch::Tensor, torch::Tensor> DiffusionHead::denoise(const HeadContext& c,
                                                               const torch::Tensor& x,
                                                               std::int64_t t) {
  torch::Tensor time = torch::full({x.size(0)}, static_cast<double>(t) / config_.train_steps);
  torch::Tensor x0 = expert_->forward(c, x, time);
  if (config_.clip_sample > 0) x0 = x0.clamp(-config_.clip_sample, config_.clip_sample);
  const double abar = abar_[static_cast<std::size_t>(t)];
  return {x0, (x - std::sqrt(abar) * x0) / std::sqrt(1.0 - abar)};
}

torch::Tensor DiffusionHead::sample(const HeadContext& ctx, std::int64_t n,
                                    c10::optional<at::Generator> generator) {
  HeadContext c = ctx.batch() == n ? ctx : ctx.expand(n);
  torch::Tensor x = torch::randn({n, horizon_, action_dim_}, generator, torch::kFloat);
  if (config_.noise_scale != 1.0) x.mul_(config_.noise_scale);
  const std::int64_t t_max = config_.train_steps;
  if (config_.sampler == "ddpm") {
    for (std::int64_t t = t_max - 1; t >= 0; --t) {
      const double abar = abar_[static_cast<std::size_t>(t)];
      const double abar_prev = t > 0 ? abar_[t - 1] : 1.0;
      const double beta = 1.0 - abar / abar_prev;
      auto [x0, eps] = denoise(c, x, t);
      // Posterior q(x_{t−1} | x_t, x_0) mean and variance.
      torch::Tensor mean = (std::sqrt(abar_prev) * beta / (1.0 - abar)) * x0 +
                           (std::sqrt(1.0 - beta) * (1.0 - abar_prev) / (1.0 - abar)) * x;
      if (t > 0) {
        const double var = beta * (1.0 - abar_prev) / (1.0 - abar);
        x = mean + std::sqrt(var) * torch::randn(x.sizes(), generator, torch::kFloat);
      } else {
        x = mean;
      }
    }
    return x;
  }
  // DDIM (η = 0) over evenly spaced training steps, from T−1 down to 0.
  const std::int64_t s = config_.sample_steps;
  for (std::int64_t i = 0; i < s; ++i) {
    const std::int64_t t = s == 1 ? t_max - 1 : (t_max - 1) - i * (t_max - 1) / (s - 1);
    const std::int64_t t_next = i + 1 < s ? (t_max - 1) - (i + 1) * (t_max - 1) / (s - 1) : -1;
    const double abar_next = t_next >= 0 ? abar_[static_cast<std::size_t>(t_next)] : 1.0;
    auto [x0, eps] = denoise(c, x, t);
    x = std::sqrt(abar_next) * x0 + std::sqrt(1.0 - abar_next) * eps;
  }
  return x;
}

}  // namespace vla::policy
