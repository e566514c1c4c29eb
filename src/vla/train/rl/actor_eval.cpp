#include "vla/train/rl/actor_eval.h"

#include <string>
#include <vector>

#include "vla/core/error.h"

namespace vla::train::rl {

EvalResult evaluate_actor(sim::RlTask& task, const sim::MlpActor& actor, int episodes,
                          std::uint64_t seed) {
  const sim::RlSpec& spec = task.spec();
  if (episodes <= 0) throw_invalid_argument("evaluate_actor: episodes must be > 0");
  if (actor.observation_dim() != spec.observation_dim || actor.action_dim() != spec.action_dim) {
    throw_invalid_argument(
        "evaluate_actor: the actor maps " + std::to_string(actor.observation_dim()) +
        " observations to " + std::to_string(actor.action_dim()) + " actions, the task has " +
        std::to_string(spec.observation_dim) + " and " + std::to_string(spec.action_dim));
  }
  if (spec.max_episode_steps <= 0) {
    throw_invalid_argument("evaluate_actor: the task has no step budget (max_episode_steps)");
  }
  const int envs = task.num_envs();
  const int per_env = (episodes + envs - 1) / envs;
  std::vector<double> running(envs, 0.0);
  std::vector<int> length(envs, 0), done(envs, 0);
  // [env][k]: return, length and ending of environment env's k-th episode.
  std::vector<std::vector<EvalResult>> finished(envs);
  std::vector<float> obs = task.reset(seed);
  sim::RlStepResult result;
  int complete_envs = 0;
  while (complete_envs < envs) {
    task.step(actor.act(obs), result);
    for (int e = 0; e < envs; ++e) {
      running[e] += result.rewards[e];
      ++length[e];
      if (!result.terminated[e] && !result.truncated[e]) continue;
      if (done[e] < per_env) {
        finished[e].push_back(
            {running[e], static_cast<double>(length[e]), 1, result.terminated[e] ? 1 : 0});
        if (++done[e] == per_env) ++complete_envs;
      }
      running[e] = 0;
      length[e] = 0;
    }
    obs.swap(result.observations);
  }
  EvalResult total;
  for (int k = 0; k < per_env; ++k) {
    for (int e = 0; e < envs && total.episodes < episodes; ++e) {
      total.mean_return += finished[e][k].mean_return;
      total.mean_length += finished[e][k].mean_length;
      total.terminated += finished[e][k].terminated;
      ++total.episodes;
    }
  }
  total.mean_return /= total.episodes;
  total.mean_length /= total.episodes;
  return total;
}

EvalResult evaluate_actor(sim::RlTask& task, const std::filesystem::path& actor_file, int episodes,
                          std::uint64_t seed) {
  return evaluate_actor(task, sim::MlpActor::load(actor_file), episodes, seed);
}

}  // namespace vla::train::rl
