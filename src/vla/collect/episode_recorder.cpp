#include "vla/collect/episode_recorder.h"

#include <algorithm>
#include <cmath>

#include "vla/collect/resumable_recording.h"
#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/nav/nav_expert.h"

namespace vla::collect {

void ExpertNoise::validate() const {
  auto bad = [](const std::string& what) {
    throw Error(ErrorCategory::kBadConfig, "expert noise: " + what);
  };
  if (!(fraction >= 0.0 && fraction <= 1.0)) bad("fraction must be in [0, 1]");
  if (!(burst_prob >= 0.0 && burst_prob <= 1.0)) bad("burst_prob must be in [0, 1]");
  if (burst_steps < 1) bad("burst_steps must be >= 1");
  if (!(v_std_mps >= 0.0) || !(omega_std_rps >= 0.0)) bad("v_std_mps, omega_std_rps must be >= 0");
}

data::Episode run_expert_episode(sim::nav::NavEnv& env, std::uint64_t seed,
                                 const std::string& target, sim::ActionInterface interface,
                                 const ExpertNoise& noise,
                                 std::optional<std::uint64_t> noise_seed) {
  const bool perturbed = noise_seed.has_value() && interface == sim::ActionInterface::kTwist;
  Rng noise_rng(noise_seed.value_or(0));
  int burst_left = 0;
  sim::Twist offset;
  sim::TaskSpec task;
  task.target = target;
  task.action_interface = interface;
  Observation obs = env.reset(seed, task);
  data::Episode e;
  e.instruction = env.task().instruction;
  e.seed = seed;
  e.target = target;
  e.action_interface = sim::to_string(interface);
  while (true) {
    // The observation the action was chosen from is stored with it (robomimic convention).
    append_nav_frame(e, obs, env);
    e.states.push_back(obs.state);
    sim::StepResult r;
    if (interface == sim::ActionInterface::kJsonCommand) {
      const sim::NavCommand command = sim::nav::json_expert(env);
      // Numeric form: [is_rotate, distance_m, signed yaw change rad (CCW +)].
      e.actions.push_back({command.kind == sim::NavCommand::Kind::kRotate ? 1.0 : 0.0,
                           command.distance_m, command.signed_angle_rad()});
      e.action_texts.push_back(sim::to_json(command));
      r = env.step(sim::Action::command(e.action_texts.back()));
    } else {
      const sim::Twist t = sim::nav::twist_expert(env);
      e.actions.push_back({t.v, t.omega});  // the label: always the expert's own choice
      sim::Twist executed = t;
      if (perturbed) {
        if (burst_left == 0 && noise_rng.bernoulli(noise.burst_prob)) {
          burst_left = noise.burst_steps;
          offset = {noise_rng.normal(0.0, noise.v_std_mps),
                    noise_rng.normal(0.0, noise.omega_std_rps)};
        }
        if (burst_left > 0) {
          --burst_left;
          // The env's drive controller still enforces the velocity and acceleration limits.
          const auto& limits = env.config().drive;
          executed.v = std::clamp(t.v + offset.v, -limits.max_speed_mps, limits.max_speed_mps);
          executed.omega =
              std::clamp(t.omega + offset.omega, -limits.max_yaw_rate_rps, limits.max_yaw_rate_rps);
        }
      }
      r = env.step(sim::Action::twist(executed.v, executed.omega));
    }
    e.rewards.push_back(r.reward);
    e.dones.push_back(r.done ? 1 : 0);
    obs = std::move(r.observation);
    if (r.done) {
      e.success = r.info.value("success", false);
      break;
    }
  }
  return e;
}

void append_nav_frame(data::Episode& e, const Observation& obs, const sim::nav::NavEnv& env) {
  if (!obs.images.count("front")) return;
  e.front.push_back(obs.images.at("front"));
  const auto& depth = env.last_depth().metres;
  std::vector<std::uint16_t> mm(depth.size());
  for (std::size_t i = 0; i < depth.size(); ++i) {
    mm[i] = static_cast<std::uint16_t>(std::clamp(std::lround(depth[i] * 1000.0), 0L, 65535L));
  }
  if (!mm.empty()) e.depth_mm.push_back(std::move(mm));
}

nlohmann::json nav_env_kwargs(const sim::nav::NavConfig& env) {
  return {{"image_width", env.image_width},
          {"image_height", env.image_height},
          {"physics_hz", env.physics_hz},
          {"control_hz", env.control_hz},
          {"stop_radius_m", env.stop_radius_m}};
}

int record_episodes(const std::filesystem::path& dir, const EpisodeRecorderOptions& options) {
  options.noise.validate();
  nlohmann::json env_args = {{"env_name", "nav"},
                             {"action_interface", sim::to_string(options.action_interface)},
                             {"seed", options.seed},
                             {"targets", options.targets},
                             {"env_kwargs", nav_env_kwargs(options.env)},
                             {"expert_noise", config::to_json(options.noise)}};
  std::optional<sim::nav::NavEnv> env;  // built on the first missing episode
  ResumableRecording recording;
  recording.episodes = options.episodes;
  recording.seed = options.seed;
  recording.names = options.targets;
  recording.on_episode = options.on_episode;
  // Datasets from before perturbed episodes existed were all clean.
  recording.absent_settings = {{"expert_noise", config::to_json(ExpertNoise{})}};
  recording.run = [&](const EpisodeSlot& slot) {
    if (!env) env.emplace(options.env);
    // The perturbation draw has its own stream, so a clean episode i is the same episode with
    // or without noise enabled for the dataset.
    const std::uint64_t noise_seed = mix_seed(slot.seed, 0xda27);
    const bool perturbed = Rng(noise_seed).uniform() < options.noise.fraction;
    return run_expert_episode(
        *env, slot.seed, slot.task, options.action_interface, options.noise,
        perturbed ? std::optional<std::uint64_t>(mix_seed(noise_seed, 1)) : std::nullopt);
  };
  return record_resumable(dir, env_args, recording);
}

}  // namespace vla::collect
