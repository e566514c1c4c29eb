// ActorCritic: the PPO networks. Two separate MLPs (no shared trunk, so the value loss cannot
// pull the policy's features around): the actor maps a normalised observation to the mean of a
// Gaussian over actions, whose log standard deviation is one learnable vector (state-independent,
// the usual choice for locomotion: exploration noise shrinks as the policy grows sure); the
// critic maps the same input to a value. ELU between layers, nothing after the last.
//
// Actions are sampled unbounded; the task clamps them to [-1, 1]. Log-probabilities are of the
// sampled (unclamped) action, which is what the Gaussian assigned probability to.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

namespace vla::train::rl {

// An MLP: Linear layers "layers.{i}" with ELU between them.
class MlpImpl : public torch::nn::Module {
 public:
  MlpImpl(int in, const std::vector<int>& hidden, int out);
  torch::Tensor forward(torch::Tensor x);
  const std::vector<torch::nn::Linear>& layers() const { return layers_; }

 private:
  std::vector<torch::nn::Linear> layers_;
};
TORCH_MODULE(Mlp);

// What the actor made of a batch: the Gaussian's mean [B, A] and log-std [A].
struct ActionDistribution {
  torch::Tensor mean, log_std;
  // [B]: sum over the action dimensions of log N(actions | mean, exp(log_std)).
  torch::Tensor log_prob(const torch::Tensor& actions) const;
  // [B]: the entropy (it does not depend on the state, but has the batch's shape).
  torch::Tensor entropy() const;
};

class ActorCriticImpl : public torch::nn::Module {
 public:
  // Weights drawn from `generator` (not libtorch's global one), so a seed fixes them; the
  // actor's last layer is scaled down so the first actions stay near zero whatever the input.
  ActorCriticImpl(int obs_dim, int action_dim, const std::vector<int>& actor_hidden,
                  const std::vector<int>& critic_hidden, double init_noise_std,
                  at::Generator generator);

  // Inputs are normalised observations [B, obs_dim].
  ActionDistribution distribution(const torch::Tensor& obs);
  torch::Tensor value(const torch::Tensor& obs);  // [B]
  Mlp& actor() { return actor_; }
  const torch::Tensor& log_std() const { return log_std_; }

 private:
  Mlp actor_{nullptr}, critic_{nullptr};
  torch::Tensor log_std_;
};
TORCH_MODULE(ActorCritic);

}  // namespace vla::train::rl
