#include "vla/train/rl/ppo_update.h"

#include "vla/train/rl/adaptive_lr.h"

namespace vla::train::rl {
namespace {

// One minibatch of the rollout, gathered by row index.
struct Minibatch {
  torch::Tensor obs, actions, old_log_probs, old_values, old_means, advantages, returns;
};

Minibatch gather_rows(const Rollout& r, const torch::Tensor& advantages,
                      const torch::Tensor& returns, const torch::Tensor& index) {
  return {r.obs.index_select(0, index),          r.actions.index_select(0, index),
          r.log_probs.index_select(0, index),    r.values.index_select(0, index),
          r.action_means.index_select(0, index), advantages.index_select(0, index),
          returns.index_select(0, index)};
}

// Mean over the batch of KL(old ‖ new) between diagonal Gaussians.
double mean_kl(const torch::Tensor& old_mean, const torch::Tensor& old_log_std,
               const ActionDistribution& now) {
  torch::NoGradGuard no_grad;
  const torch::Tensor var_ratio = (2.0 * (old_log_std - now.log_std)).exp();
  const torch::Tensor mean_term =
      (old_mean - now.mean.detach()).square() * (-2.0 * now.log_std.detach()).exp();
  const torch::Tensor kl =
      (now.log_std.detach() - old_log_std + 0.5 * (var_ratio + mean_term) - 0.5).sum(-1);
  return kl.mean().item<double>();
}

torch::Tensor value_loss(const torch::Tensor& value, const Minibatch& mb, const PpoConfig& c) {
  const torch::Tensor plain = (value - mb.returns).square();
  if (!c.clip_value_loss) return plain.mean();
  const torch::Tensor clipped =
      mb.old_values + (value - mb.old_values).clamp(-c.clip_ratio, c.clip_ratio);
  return torch::max(plain, (clipped - mb.returns).square()).mean();
}

}  // namespace

UpdateStats ppo_update(ActorCritic& model, AdamW& optimizer, const Rollout& rollout,
                       const GaeOutput& gae, const PpoConfig& c, double& lr,
                       at::Generator& generator) {
  const std::int64_t rows = rollout.obs.size(0);
  const torch::Tensor advantages = torch::tensor(gae.advantages);
  const torch::Tensor returns = torch::tensor(gae.returns);
  const std::int64_t per_batch = (rows + c.minibatches - 1) / c.minibatches;
  UpdateStats stats;
  int updates = 0;
  for (int epoch = 0; epoch < c.epochs; ++epoch) {
    const torch::Tensor order = torch::randperm(rows, generator, torch::kLong);
    for (std::int64_t start = 0; start < rows; start += per_batch) {
      const Minibatch mb = gather_rows(rollout, advantages, returns,
                                       order.narrow(0, start, std::min(per_batch, rows - start)));
      const ActionDistribution dist = model->distribution(mb.obs);
      const double kl = mean_kl(mb.old_means, rollout.log_std, dist);
      if (c.adaptive_lr()) lr = adapt_lr(lr, kl, c.desired_kl, c.lr_min, c.lr_max);

      torch::Tensor adv = mb.advantages;
      if (c.normalize_advantages && adv.size(0) > 1) adv = (adv - adv.mean()) / (adv.std() + 1e-8);
      const torch::Tensor ratio = (dist.log_prob(mb.actions) - mb.old_log_probs).exp();
      const torch::Tensor surrogate =
          -torch::min(ratio * adv, ratio.clamp(1.0 - c.clip_ratio, 1.0 + c.clip_ratio) * adv)
               .mean();
      const torch::Tensor v_loss = value_loss(model->value(mb.obs), mb, c);
      const torch::Tensor entropy = dist.entropy().mean();
      const torch::Tensor loss = surrogate + c.value_loss_coef * v_loss - c.entropy_coef * entropy;

      optimizer.zero_grad();
      loss.backward();
      stats.grad_norm += clip_grad_norm(optimizer.params(), c.max_grad_norm);
      optimizer.step(lr);

      stats.policy_loss += surrogate.item<double>();
      stats.value_loss += v_loss.item<double>();
      stats.entropy += entropy.item<double>();
      stats.kl += kl;
      stats.clip_fraction +=
          ((ratio.detach() - 1.0).abs() > c.clip_ratio).to(torch::kFloat32).mean().item<double>();
      ++updates;
    }
  }
  for (double* s : {&stats.policy_loss, &stats.value_loss, &stats.entropy, &stats.kl,
                    &stats.clip_fraction, &stats.grad_norm}) {
    *s /= updates;
  }
  return stats;
}

}  // namespace vla::train::rl
