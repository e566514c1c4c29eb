#include "vla/train/rl/actor_critic.h"

#include <cmath>
#include <numbers>

#include "vla/core/rng_torch.h"

namespace vla::train::rl {
namespace {

// The actor's output layer starts this much smaller than the default initialisation: a policy
// that begins by commanding large actions from random features wastes its first iterations
// undoing them.
constexpr double kActorOutputInitScale = 0.01;

}  // namespace

MlpImpl::MlpImpl(int in, const std::vector<int>& hidden, int out) {
  // A ModuleList names its children 0, 1, …: parameters "layers.{i}.weight", as exported.
  auto list = register_module("layers", torch::nn::ModuleList());
  int width = in;
  std::vector<int> outs = hidden;
  outs.push_back(out);
  for (int next : outs) {
    layers_.emplace_back(width, next);
    list->push_back(layers_.back());
    width = next;
  }
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    x = layers_[i]->forward(x);
    if (i + 1 < layers_.size()) x = torch::elu(x);
  }
  return x;
}

torch::Tensor ActionDistribution::log_prob(const torch::Tensor& actions) const {
  const double log_sqrt_2pi = 0.5 * std::log(2.0 * std::numbers::pi);
  const torch::Tensor z = (actions - mean) * torch::exp(-log_std);
  return (-0.5 * z.square() - log_std - log_sqrt_2pi).sum(-1);
}

torch::Tensor ActionDistribution::entropy() const {
  const double half_log_2pie = 0.5 * std::log(2.0 * std::numbers::pi * std::numbers::e);
  return (log_std + half_log_2pie).sum().expand({mean.size(0)});
}

ActorCriticImpl::ActorCriticImpl(int obs_dim, int action_dim, const std::vector<int>& actor_hidden,
                                 const std::vector<int>& critic_hidden, double init_noise_std,
                                 at::Generator generator) {
  actor_ = register_module("actor", Mlp(obs_dim, actor_hidden, action_dim));
  critic_ = register_module("critic", Mlp(obs_dim, critic_hidden, 1));
  log_std_ = register_parameter(
      "log_std", torch::full({action_dim}, std::log(init_noise_std), torch::kFloat32));
  // Each network on its own (this module is still being constructed, not yet in a shared_ptr);
  // both draw from the one generator, actor first.
  redraw_torch_default_init(*actor_, generator);
  redraw_torch_default_init(*critic_, generator);
  torch::NoGradGuard no_grad;
  actor_->layers().back()->weight.mul_(kActorOutputInitScale);
  actor_->layers().back()->bias.zero_();
}

ActionDistribution ActorCriticImpl::distribution(const torch::Tensor& obs) {
  return {actor_->forward(obs), log_std_};
}

torch::Tensor ActorCriticImpl::value(const torch::Tensor& obs) {
  return critic_->forward(obs).squeeze(-1);
}

}  // namespace vla::train::rl
