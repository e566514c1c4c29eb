#include "vla/data/episode_recorder.h"

#include <algorithm>
#include <cmath>

#include "vla/core/rng.h"
#include "vla/sim/worlds/nav/nav_expert.h"

namespace vla::data {

Episode run_expert_episode(sim::nav::NavEnv& env, std::uint64_t seed, const std::string& target,
                           sim::ActionInterface interface) {
  sim::TaskSpec task;
  task.target = target;
  task.action_interface = interface;
  Observation obs = env.reset(seed, task);
  Episode e;
  e.instruction = env.task().instruction;
  e.seed = seed;
  e.target = target;
  e.action_interface = sim::to_string(interface);
  while (true) {
    // The observation the action was chosen from is stored with it (robomimic convention).
    if (obs.images.count("front")) {
      e.front.push_back(obs.images.at("front"));
      const auto& depth = env.last_depth().metres;
      std::vector<std::uint16_t> mm(depth.size());
      for (std::size_t i = 0; i < depth.size(); ++i) {
        mm[i] = static_cast<std::uint16_t>(std::clamp(std::lround(depth[i] * 1000.0), 0L, 65535L));
      }
      if (!mm.empty()) e.depth_mm.push_back(std::move(mm));
    }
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
      e.actions.push_back({t.v, t.omega});
      r = env.step(sim::Action::twist(t.v, t.omega));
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

int record_episodes(const std::filesystem::path& dir, const EpisodeRecorderOptions& options) {
  nlohmann::json env_args = {{"env_name", "nav"},
                             {"action_interface", sim::to_string(options.action_interface)},
                             {"seed", options.seed},
                             {"targets", options.targets},
                             {"env_kwargs",
                              {{"image_width", options.env.image_width},
                               {"image_height", options.env.image_height},
                               {"physics_hz", options.env.physics_hz},
                               {"control_hz", options.env.control_hz},
                               {"stop_radius_m", options.env.stop_radius_m}}}};
  EpisodeWriter writer(dir, env_args);
  if (writer.num_episodes() >= options.episodes) return writer.num_episodes();
  sim::nav::NavEnv env(options.env);
  for (int i = writer.num_episodes(); i < options.episodes; ++i) {
    const std::string& target =
        options.targets[static_cast<std::size_t>(i) % options.targets.size()];
    const Episode e = run_expert_episode(env, mix_seed(options.seed, static_cast<std::uint64_t>(i)),
                                         target, options.action_interface);
    writer.append(e);
    if (options.on_episode) options.on_episode(i, e);
  }
  return writer.num_episodes();
}

}  // namespace vla::data
