#include "vla/policy/heads/flow_head.h"

#include "vla/core/error.h"

namespace vla::policy {

void FlowConfig::validate() const {
  if (steps <= 0)
    throw_bad_config("head.flow.steps must be positive, got " + std::to_string(steps));
  if (beta_a <= 0 || beta_b <= 0) throw_bad_config("head.flow.beta_a/beta_b must be positive");
  if (time_scale <= 0 || time_scale > 1) throw_bad_config("head.flow.time_scale must be in (0, 1]");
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
  torch::Tensor ga = torch::_standard_gamma(torch::full({n}, config_.beta_a));
  torch::Tensor gb = torch::_standard_gamma(torch::full({n}, config_.beta_b));
  torch::Tensor x = ga / (ga + gb);
  return config_.time_scale * (1.0 - x);
}

torch::Tensor FlowMatchingHead::loss(const HeadContext& ctx, const torch::Tensor& actions) {
  const std::int64_t b = actions.size(0);
  torch::Tensor eps = torch::randn_like(actions);
  torch::Tensor tau = sample_time(b);
  torch::Tensor t3 = tau.view({b, 1, 1});
  torch::Tensor noisy = t3 * actions + (1.0 - t3) * eps;
  torch::Tensor v = expert_->forward(ctx, noisy, tau);
  return torch::mse_loss(v, actions - eps);
}

torch::Tensor FlowMatchingHead::integrate(const HeadContext& ctx, torch::Tensor a) {
  const double dt = 1.0 / static_cast<double>(config_.steps);
  const std::int64_t n = a.size(0);
  for (std::int64_t k = 0; k < config_.steps; ++k) {
    torch::Tensor tau = torch::full({n}, static_cast<double>(k) * dt);
    a = a + dt * expert_->forward(ctx, a, tau);
  }
  return a;
}

torch::Tensor FlowMatchingHead::sample(const HeadContext& ctx, std::int64_t n,
                                       c10::optional<at::Generator> generator) {
  HeadContext c = ctx.batch() == n ? ctx : ctx.expand(n);
  torch::Tensor noise = torch::randn({n, horizon_, action_dim_}, generator, torch::kFloat);
  return integrate(c, noise);
}

}  // namespace vla::policy
