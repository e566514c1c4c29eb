#include "vla/policy/heads/flow_head.h"

#include "vla/core/error.h"
#include "vla/core/rng_torch.h"

namespace vla::policy {

void FlowConfig::validate() const {
  // The upper limit: far above use, low enough to catch a typo before the first sample.
  if (steps <= 0 || steps > 10000)
    throw_bad_config("policy.flow.steps must be in [1, 10000], got " + std::to_string(steps));
  if (beta_a <= 0 || beta_b <= 0) throw_bad_config("policy.flow.beta_a/beta_b must be positive");
  if (time_scale <= 0 || time_scale > 1)
    throw_bad_config("policy.flow.time_scale must be in (0, 1]");
  if (!(noise_scale >= 0) || noise_scale > 10) {
    throw_bad_config("policy.flow.noise_scale must be in [0, 10], got " +
                     std::to_string(noise_scale));
  }
}

FlowMatchingHead::FlowMatchingHead(const FlowConfig& config, const ExpertConfig& expert,
                                   const nn::LlamaConfig& backbone, std::int64_t horizon,
                                   std::int64_t action_dim)
    : config_(config), horizon_(horizon), action_dim_(action_dim) {
  config_.validate();
  expert_ = register_module("expert", ActionExpert(expert, backbone, horizon, action_dim));
}

torch::Tensor FlowMatchingHead::sample_time(std::int64_t n) const {
  // Beta(a, b) as a ratio of Gamma draws.
  const auto gen = scoped_torch_generator();  // Policy::loss's generator
  torch::Tensor ga = torch::_standard_gamma(torch::full({n}, config_.beta_a), gen);
  torch::Tensor gb = torch::_standard_gamma(torch::full({n}, config_.beta_b), gen);
  torch::Tensor x = ga / (ga + gb);
  return config_.time_scale * (1.0 - x);
}

torch::Tensor FlowMatchingHead::loss(const HeadContext& ctx, const torch::Tensor& actions) {
  const std::int64_t b = actions.size(0);
  // Noise from Policy::loss's generator (vla/core/rng_torch.h).
  torch::Tensor eps = torch::randn(actions.sizes(), scoped_torch_generator(), actions.options());
  torch::Tensor tau = sample_time(b);
  torch::Tensor t3 = tau.view({b, 1, 1});
  torch::Tensor noisy = t3 * actions + (1.0 - t3) * eps;
  torch::Tensor v = expert_->forward(ctx, noisy, tau);
  return torch::mse_loss(v, actions - eps);
}

torch::Tensor FlowMatchingHead::velocity(const HeadContext& ctx, const torch::Tensor& a,
                                         const torch::Tensor& tau) {
  return expert_->forward(ctx, a, tau);
}

void FlowMatchingHead::euler_update(torch::Tensor& a, const torch::Tensor& v, double dt) {
  if (a.scalar_type() == torch::kFloat && v.scalar_type() == torch::kFloat && a.is_contiguous() &&
      v.is_contiguous() && a.numel() == v.numel() && !a.requires_grad() && !v.requires_grad()) {
    // A plain loop: the dispatcher's in-place add costs more than these few values.
    float* pa = a.data_ptr<float>();
    const float* pv = v.data_ptr<float>();
    const auto d = static_cast<float>(dt);
    for (std::int64_t i = 0, n = a.numel(); i < n; ++i) pa[i] += d * pv[i];
    return;
  }
  a = a + dt * v;
}

void FlowMatchingHead::fill_time(torch::Tensor& tau, double value) {
  if (tau.scalar_type() == torch::kFloat && tau.is_contiguous() && !tau.requires_grad()) {
    float* p = tau.data_ptr<float>();  // fill_ goes through the dispatcher and allocates
    for (std::int64_t i = 0, n = tau.numel(); i < n; ++i) p[i] = static_cast<float>(value);
    return;
  }
  tau.fill_(value);
}

ActionExpertImpl::Prepared FlowMatchingHead::prepare(const HeadContext& expanded) const {
  return expert_->prepare(expanded, horizon_);
}

torch::Tensor FlowMatchingHead::step(const HeadContext& expanded, torch::Tensor& a,
                                     torch::Tensor& tau, double t, double dt,
                                     ActionExpertImpl::Prepared& prepared) {
  fill_time(tau, t);
  euler_update(a, expert_->forward(expanded, a, tau, prepared), dt);
  return a;
}

torch::Tensor FlowMatchingHead::integrate(const HeadContext& ctx, torch::Tensor noise) {
  const double dt = 1.0 / static_cast<double>(config_.steps);
  const std::int64_t n = noise.size(0);
  torch::Tensor a = noise.to(torch::kFloat).contiguous().clone();  // the one action buffer
  torch::Tensor tau = torch::empty({n}, torch::kFloat);
  ActionExpertImpl::Prepared prepared = expert_->prepare(ctx, horizon_);
  for (std::int64_t k = 0; k < config_.steps; ++k) {
    fill_time(tau, static_cast<double>(k) * dt);
    euler_update(a, expert_->forward(ctx, a, tau, prepared), dt);
  }
  return a;
}

torch::Tensor FlowMatchingHead::sample(const HeadContext& ctx, std::int64_t n,
                                       c10::optional<at::Generator> generator) {
  HeadContext c = ctx.batch() == n ? ctx : ctx.expand(n);
  torch::Tensor noise = torch::randn({n, horizon_, action_dim_}, generator, torch::kFloat);
  if (config_.noise_scale != 1.0) noise.mul_(config_.noise_scale);
  return integrate(c, noise);
}

}  // namespace vla::policy
