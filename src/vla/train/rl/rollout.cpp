#include "vla/train/rl/rollout.h"

#include <algorithm>
#include <cstring>

#include "vla/core/error.h"

namespace vla::train::rl {
namespace {

// A [rows, cols] float tensor over `data` (not owned: copy before `data` changes).
torch::Tensor float_view(const std::vector<float>& data, std::int64_t rows, std::int64_t cols) {
  return torch::from_blob(const_cast<float*>(data.data()), {rows, cols}, torch::kFloat32);
}

// The task broke RlTask's contract: a bug in the task, not a user mistake.
[[noreturn]] void task_contract_broken(const std::string& message) {
  throw Error(ErrorCategory::kInternal, "RlTask::step " + message);
}

void check_step_sizes(const sim::RlStepResult& r, std::size_t envs, std::size_t obs_dim) {
  if (r.observations.size() != envs * obs_dim || r.rewards.size() != envs ||
      r.terminated.size() != envs || r.truncated.size() != envs) {
    task_contract_broken("returned buffers of the wrong size (observations " +
                         std::to_string(r.observations.size()) + ", rewards " +
                         std::to_string(r.rewards.size()) + " for " + std::to_string(envs) +
                         " environments)");
  }
}

}  // namespace

RolloutCollector::RolloutCollector(sim::RlTask& task, int steps)
    : task_(task),
      steps_(steps),
      envs_(task.num_envs()),
      obs_dim_(task.spec().observation_dim),
      action_dim_(task.spec().action_dim),
      action_buffer_(static_cast<std::size_t>(envs_) * action_dim_) {}

Rollout RolloutCollector::collect(ActorCritic& model, const ObsNormalizer& normalizer,
                                  std::vector<float>& observations, at::Generator& generator,
                                  EpisodeStats& stats) {
  torch::NoGradGuard no_grad;
  const std::int64_t n = envs_, rows = static_cast<std::int64_t>(steps_) * envs_;
  const std::size_t un = static_cast<std::size_t>(envs_);
  Rollout out;
  out.obs = torch::empty({rows, obs_dim_});
  out.raw_obs = torch::empty({rows, obs_dim_});
  out.actions = torch::empty({rows, action_dim_});
  out.log_probs = torch::empty({rows});
  out.values = torch::empty({rows});
  out.action_means = torch::empty({rows, action_dim_});
  out.log_std = model->log_std().detach().clone();
  GaeInput& g = out.gae;
  g.steps = steps_;
  g.envs = envs_;
  g.rewards.resize(rows);
  g.terminated.resize(rows);
  g.truncated.resize(rows);
  g.final_values.assign(rows, 0.0f);
  const torch::Tensor noise_scale = out.log_std.exp();
  for (int t = 0; t < steps_; ++t) {
    const std::int64_t row = static_cast<std::int64_t>(t) * n;
    torch::Tensor raw = out.raw_obs.narrow(0, row, n);
    raw.copy_(float_view(observations, n, obs_dim_));
    torch::Tensor x = out.obs.narrow(0, row, n);
    x.copy_(normalizer.normalize(raw));
    const ActionDistribution dist = model->distribution(x);
    torch::Tensor actions = out.actions.narrow(0, row, n);
    actions.copy_(dist.mean + noise_scale * torch::randn({n, action_dim_}, generator));
    out.action_means.narrow(0, row, n).copy_(dist.mean);
    out.log_probs.narrow(0, row, n).copy_(dist.log_prob(actions));
    out.values.narrow(0, row, n).copy_(model->value(x));
    std::memcpy(action_buffer_.data(), actions.data_ptr<float>(),
                action_buffer_.size() * sizeof(float));

    task_.step(action_buffer_, result_);
    check_step_sizes(result_, un, static_cast<std::size_t>(obs_dim_));
    std::copy(result_.rewards.begin(), result_.rewards.end(), g.rewards.begin() + row);
    std::copy(result_.terminated.begin(), result_.terminated.end(), g.terminated.begin() + row);
    std::copy(result_.truncated.begin(), result_.truncated.end(), g.truncated.begin() + row);
    value_final_observations(model, normalizer, static_cast<std::size_t>(row), out);
    for (const auto& [name, value] : result_.terms) out.terms[name] += value / steps_;
    stats.record(result_.rewards, result_.terminated, result_.truncated);
    observations.swap(result_.observations);
  }
  const torch::Tensor values = out.values.contiguous();
  g.values.assign(values.data_ptr<float>(), values.data_ptr<float>() + rows);
  const torch::Tensor last =
      model->value(normalizer.normalize(float_view(observations, n, obs_dim_))).contiguous();
  g.last_values.assign(last.data_ptr<float>(), last.data_ptr<float>() + n);
  return out;
}

void RolloutCollector::value_final_observations(ActorCritic& model, const ObsNormalizer& normalizer,
                                                std::size_t row, Rollout& out) const {
  std::vector<std::int64_t> cut;
  for (int e = 0; e < envs_; ++e) {
    if (result_.truncated[e] && !result_.terminated[e]) cut.push_back(e);
  }
  if (cut.empty()) return;
  if (result_.final_observations.size() != static_cast<std::size_t>(envs_) * obs_dim_) {
    task_contract_broken("truncated an episode but returned " +
                         std::to_string(result_.final_observations.size()) +
                         " final observation values, expected " + std::to_string(envs_ * obs_dim_));
  }
  const torch::Tensor index = torch::tensor(cut, torch::kLong);
  const torch::Tensor finals = float_view(result_.final_observations, envs_, obs_dim_);
  const torch::Tensor v = model->value(normalizer.normalize(finals.index_select(0, index)));
  const torch::Tensor dense = v.contiguous();
  const float* values = dense.data_ptr<float>();
  for (std::size_t k = 0; k < cut.size(); ++k) {
    out.gae.final_values[row + static_cast<std::size_t>(cut[k])] = values[k];
  }
}

}  // namespace vla::train::rl
