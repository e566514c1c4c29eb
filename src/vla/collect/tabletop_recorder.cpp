#include "vla/collect/tabletop_recorder.h"

#include <optional>

#include "vla/collect/resumable_recording.h"
#include "vla/core/error.h"
#include "vla/sim/worlds/tabletop/tabletop_expert.h"
#include "vla/sim/worlds/tabletop/tabletop_task_source.h"

namespace vla::collect {

data::Episode run_tabletop_episode(sim::tabletop::TabletopEnv& env, std::uint64_t seed,
                                   const std::string& family) {
  sim::TaskSpec task;
  task.target = family;
  task.action_interface = sim::ActionInterface::kJointPosition;
  Observation obs = env.reset(seed, task);
  sim::tabletop::TabletopExpert expert;
  expert.reset(env);
  data::Episode e;
  e.instruction = env.task().instruction;
  e.seed = seed;
  e.target = family;
  e.action_interface = sim::to_string(sim::ActionInterface::kJointPosition);
  e.annotations = sim::tabletop::annotation_json(env.scene(), env.tabletop_task(), seed).dump();
  auto& joint_delta = e.extra_actions["actions_joint_delta"];
  auto& ee_delta = e.extra_actions["actions_ee_delta"];
  while (true) {
    // The observation the action was chosen from is stored with it (robomimic convention).
    // "front" keeps nav's obs/front slot (Episode::front); the others go by name.
    for (const auto& [name, image] : obs.images) {
      (name == "front" ? e.front : e.cameras[name]).push_back(image);
    }
    e.states.push_back(obs.state);
    e.timestamps.push_back(obs.time_s);
    const sim::tabletop::ExpertAction a = expert.act(env);
    e.actions.push_back(a.joint_position());
    joint_delta.push_back(env.joint_delta_action(a.target, a.gripper));
    ee_delta.push_back(env.ee_delta_action(a.target, a.gripper));
    sim::StepResult r = env.step(sim::Action::vector(e.actions.back()));
    e.rewards.push_back(r.reward);
    e.dones.push_back(r.done ? 1 : 0);
    obs = std::move(r.observation);
    if (r.done) {
      e.success = r.info.value("success", false);
      break;
    }
  }
  const AudioClip track = env.episode_audio();
  e.audio = track.samples;
  e.audio_sample_rate_hz = track.sample_rate_hz;
  return e;
}

int record_tabletop_episodes(const std::filesystem::path& dir,
                             const TabletopRecorderOptions& options) {
  if (options.families.empty()) throw_invalid_argument("tabletop recorder: no task families");
  options.env.validate();
  nlohmann::json env_args = {{"env_name", "tabletop"},
                             {"action_interface", "joint_position"},
                             {"extra_action_spaces", {"joint_delta", "ee_delta"}},
                             {"seed", options.seed},
                             {"families", options.families},
                             {"env_kwargs",
                              {{"image_width", options.env.image_width},
                               {"image_height", options.env.image_height},
                               {"wrist_camera", options.env.wrist_camera},
                               {"physics_hz", options.env.physics_hz},
                               {"control_hz", options.env.control_hz},
                               {"bell_episode_s", options.env.bell_episode_s}}}};
  std::optional<sim::tabletop::TabletopEnv> env;  // built on the first missing episode
  ResumableRecording recording;
  recording.episodes = options.episodes;
  recording.seed = options.seed;
  recording.names = options.families;
  recording.on_episode = options.on_episode;
  recording.run = [&](const EpisodeSlot& slot) {
    if (!env) env.emplace(options.env);
    return run_tabletop_episode(*env, slot.seed, slot.task);
  };
  return record_resumable(dir, env_args, recording);
}

}  // namespace vla::collect
