#include "vla/train/rl/ppo_state.h"

#include <ATen/CPUGeneratorImpl.h>

#include <mutex>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/core/rng_torch.h"

namespace vla::train::rl {
namespace {

// Stream of the seed the weights are drawn from, apart from the generator the run goes on with.
constexpr std::uint64_t kInitStream = 0x1417;

AdamW::Named model_parameters(ActorCritic& model) {
  AdamW::Named named;
  for (const auto& item : model->named_parameters()) {
    named.emplace_back("model/" + item.key(), item.value());
  }
  return named;
}

AdamW::Options adam_options() {
  AdamW::Options o;
  o.weight_decay = 0;  // plain Adam, as PPO is usually run
  return o;
}

const torch::Tensor& checkpoint_tensor(const PpoCheckpoint& c, const std::string& name) {
  const auto it = c.tensors.find(name);
  if (it == c.tensors.end()) throw_bad_file(c.path.string() + ": tensor '" + name + "' is missing");
  return it->second;
}

torch::Tensor window_tensor(const std::deque<double>& values) {
  return torch::tensor(std::vector<double>(values.begin(), values.end()), torch::kFloat64);
}

std::vector<double> window_values(const torch::Tensor& t) {
  const torch::Tensor d = t.to(torch::kFloat64).contiguous();
  return {d.data_ptr<double>(), d.data_ptr<double>() + d.numel()};
}

}  // namespace

PpoState::PpoState(const sim::RlSpec& spec, int envs, const PpoConfig& c)
    : generator(make_torch_generator(c.seed)),
      model(spec.observation_dim, spec.action_dim, c.actor_hidden, c.critic_hidden,
            c.init_noise_std, make_torch_generator(mix_seed(c.seed, kInitStream))),
      optimizer(model_parameters(model), adam_options()),
      normalizer(spec.observation_dim, c.obs_clip),
      episodes(envs, c.episode_window) {
  progress.lr = c.lr;
}

safetensors::NamedTensors PpoState::checkpoint_tensors() {
  safetensors::NamedTensors out;
  for (const auto& [name, p] : optimizer.params()) out.emplace_back(name, p.detach());
  for (auto& [name, t] : optimizer.state()) out.emplace_back("optim/" + name, t);
  for (auto& t : normalizer.state("obs_norm/")) out.push_back(std::move(t));
  {
    std::lock_guard<std::mutex> lock(generator.mutex());
    out.emplace_back("rng/torch", generator.get_state().clone());
  }
  out.emplace_back("episodes/returns", window_tensor(episodes.window_returns()));
  out.emplace_back("episodes/lengths", window_tensor(episodes.window_lengths()));
  progress.optimizer_steps = optimizer.steps();
  progress.episodes_finished = episodes.finished();
  return out;
}

void PpoState::restore(const PpoCheckpoint& c) {
  const std::string source = c.path.string();
  {
    torch::NoGradGuard no_grad;
    for (const auto& [name, p] : optimizer.params()) {
      const torch::Tensor& saved = checkpoint_tensor(c, name);
      if (saved.sizes() != p.sizes()) {
        throw_bad_file(source + ": '" + name + "' has shape " + c10::str(saved.sizes()) +
                       ", this run's network has " + c10::str(p.sizes()) +
                       " (another task or other actor_hidden / critic_hidden?)");
      }
      p.copy_(saved);
    }
  }
  std::map<std::string, torch::Tensor> moments;
  for (const auto& [name, t] : c.tensors) {
    if (name.starts_with("optim/")) moments[name.substr(6)] = t;
  }
  optimizer.load_state(moments, c.progress.optimizer_steps, source);
  normalizer.load_state(c.tensors, "obs_norm/", source);
  {
    std::lock_guard<std::mutex> lock(generator.mutex());
    generator.set_state(checkpoint_tensor(c, "rng/torch"));
  }
  episodes.restore(window_values(checkpoint_tensor(c, "episodes/returns")),
                   window_values(checkpoint_tensor(c, "episodes/lengths")),
                   c.progress.episodes_finished);
  progress = c.progress;
}

}  // namespace vla::train::rl
