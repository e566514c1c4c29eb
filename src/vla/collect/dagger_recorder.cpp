#include "vla/collect/dagger_recorder.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "vla/collect/episode_recorder.h"
#include "vla/collect/resumable_recording.h"
#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/policy/heads/registry.h"

namespace vla::collect {

void DaggerOptions::validate() const {
  auto bad = [](const std::string& what) {
    throw Error(ErrorCategory::kBadConfig, "dagger: " + what);
  };
  if (episodes < 1) bad("episodes must be >= 1");
  if (!(beta >= 0.0 && beta <= 1.0)) bad("beta must be in [0, 1]");
  if (replan_every < 0) bad("replan_every must be >= 0 (0 = whole chunk)");
  if (max_steps < 0) bad("max_steps must be >= 0 (0 = the world's budget)");
  if (stop_hold_steps < 1) bad("stop_hold_steps must be >= 1");
  if (!(stop_speed_mps >= 0.0) || !(stop_yaw_rate_rps >= 0.0)) {
    bad("stop_speed_mps and stop_yaw_rate_rps must be >= 0");
  }
}

data::Episode run_dagger_episode(const sim::World& world, sim::Env& env,
                                 const policy::Policy& policy, std::uint64_t seed,
                                 const std::string& target, const DaggerOptions& options) {
  if (policy::describe_head(policy.config().head).emits_commands ||
      policy.config().action_dim != 2) {
    throw_invalid_argument(
        "dagger needs a twist policy (action_dim 2, not the json head); got head \"" +
        policy.config().head + "\" with action_dim " + std::to_string(policy.config().action_dim));
  }
  if (policy.model()->is_training()) {
    throw_invalid_argument("dagger needs the policy in eval mode (model()->eval())");
  }
  sim::TaskSpec task;
  task.target = target;
  task.action_interface = sim::ActionInterface::kTwist;
  task.max_steps = options.max_steps;
  Observation obs = env.reset(seed, task);
  const std::unique_ptr<sim::Expert> expert = world.make_expert(sim::ActionInterface::kTwist);
  const sim::Recording& recording = world.recording();
  policy::EpisodeState state = policy.new_episode(mix_seed(seed, 0xda99e7));
  Rng beta_rng(mix_seed(seed, 0xbe7a));

  data::Episode e;
  e.instruction = env.task().instruction;
  e.seed = seed;
  e.target = target;
  e.action_interface = "twist";
  std::vector<std::array<double, 2>> plan;  // the policy's current chunk rows
  std::size_t next_row = 0;
  int still = 0;
  while (true) {
    // The observation the label belongs to is stored with it (robomimic convention).
    append_frame(e, obs, env, recording);
    e.states.push_back(obs.state);
    const sim::Action label = expert->next(env);
    e.actions.push_back(recording.label(env, sim::ActionInterface::kTwist, label).values);

    const std::size_t rows_per_plan =
        options.replan_every > 0 ? static_cast<std::size_t>(options.replan_every) : SIZE_MAX;
    if (next_row >= plan.size() || next_row >= rows_per_plan) {
      policy::PolicyOutput out = policy.act(obs, state);
      torch::Tensor a = out.chunk.actions.to(torch::kDouble).contiguous();
      plan.clear();
      for (std::int64_t i = 0; i < a.size(0); ++i) {
        plan.push_back({a[i][0].item<double>(), a[i][1].item<double>()});
      }
      next_row = 0;
      if (plan.empty())
        throw Error(ErrorCategory::kInternal, "dagger: the policy's chunk is empty");
    }
    const auto [pv, pw] = plan[next_row++];
    // The policy's own stop counts even when beta hands a step to the expert.
    const bool slow =
        std::abs(pv) < options.stop_speed_mps && std::abs(pw) < options.stop_yaw_rate_rps;
    still = slow ? still + 1 : 0;
    const bool expert_turn = options.beta > 0.0 && beta_rng.bernoulli(options.beta);
    const sim::StepResult r = env.step(expert_turn ? label : sim::Action::vector({pv, pw}));
    const bool policy_stopped = still >= options.stop_hold_steps;
    e.rewards.push_back(r.reward);
    e.dones.push_back(r.done || policy_stopped ? 1 : 0);
    obs = r.observation;
    if (r.done || policy_stopped) {
      e.success = r.success;
      break;
    }
  }
  return e;
}

int record_dagger_episodes(const std::filesystem::path& dir, const sim::World& world,
                           const policy::Policy& policy, const DaggerOptions& options) {
  options.validate();
  world.features().action(sim::ActionInterface::kTwist);  // throws naming what it takes
  const std::vector<std::string> targets =
      options.targets.empty() ? world.targets() : options.targets;
  for (const auto& t : targets) world.check_target(t);
  const sim::Recording& recording = world.recording();
  const sim::EnvOptions env_options = recording_env_options(world, options.env);
  nlohmann::json env_args = {{"env_name", world.name()},
                             {"action_interface", "twist"},
                             {"seed", options.seed},
                             {recording.task_list_key(), targets},
                             {"env_kwargs", recording.env_kwargs(env_options)},
                             {"dagger",
                              {{"policy", options.policy_dir},
                               {"beta", options.beta},
                               {"replan_every", options.replan_every},
                               {"max_steps", options.max_steps},
                               {"stop_speed_mps", options.stop_speed_mps},
                               {"stop_yaw_rate_rps", options.stop_yaw_rate_rps},
                               {"stop_hold_steps", options.stop_hold_steps},
                               {"labels", "twist_expert"}}}};
  std::unique_ptr<sim::Env> env;  // built on the first missing episode
  ResumableRecording resumable;
  resumable.episodes = options.episodes;
  resumable.seed = options.seed;
  resumable.names = targets;
  resumable.on_episode = options.on_episode;
  resumable.run = [&](const EpisodeSlot& slot) {
    if (!env) env = world.make_env(env_options);
    return run_dagger_episode(world, *env, policy, slot.seed, slot.task, options);
  };
  return record_resumable(dir, env_args, resumable);
}

}  // namespace vla::collect
