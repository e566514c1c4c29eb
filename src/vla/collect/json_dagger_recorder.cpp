#include "vla/collect/json_dagger_recorder.h"

#include <cstdio>
#include <memory>
#include <set>

#include "vla/collect/episode_recorder.h"
#include "vla/collect/recording_settings.h"
#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/json_command.h"
#include "vla/core/rng.h"
#include "vla/policy/heads/registry.h"

namespace vla::collect {
namespace {

std::string frame_name(int episode, int step) {
  char name[48];
  std::snprintf(name, sizeof name, "dagger_%05d_%03d.png", episode, step);
  return name;
}

// The episode index of a frame this recorder named, or -1 for any other file name.
int episode_of(const std::string& file_name) {
  int episode = -1, step = -1;
  char end = '\0';
  if (std::sscanf(file_name.c_str(), "dagger_%d_%d.pn%c", &episode, &step, &end) != 3 ||
      end != 'g') {
    return -1;
  }
  return episode;
}

void check_policy(const policy::Policy& policy) {
  if (!policy::describe_head(policy.config().head).emits_commands) {
    throw_invalid_argument("json dagger needs a JSON-command policy (head json); got head \"" +
                           policy.config().head + "\" (twist policies: record_dagger_episodes)");
  }
  if (policy.model()->is_training()) {
    throw_invalid_argument("json dagger needs the policy in eval mode (model()->eval())");
  }
}

}  // namespace

void JsonDaggerOptions::validate() const {
  auto bad = [](const std::string& what) {
    throw Error(ErrorCategory::kBadConfig, "json dagger: " + what);
  };
  if (episodes < 1) bad("episodes must be >= 1");
  if (!(beta >= 0.0 && beta <= 1.0)) bad("beta must be in [0, 1]");
  if (max_steps < 0) bad("max_steps must be >= 0 (0 = the world's budget)");
  if (!(max_move_m >= 0.0)) bad("max_move_m must be >= 0 (0 = the whole move)");
}

JsonDaggerEpisode run_json_dagger_episode(const sim::World& world, sim::Env& env,
                                          const policy::Policy& policy, int index,
                                          const std::vector<std::string>& targets,
                                          const JsonDaggerOptions& options,
                                          const std::filesystem::path& images_dir) {
  check_policy(policy);
  if (targets.empty()) throw_invalid_argument("json dagger: no targets");
  const std::uint64_t seed = mix_seed(options.seed, static_cast<std::uint64_t>(index));
  const std::string& camera = world.features().cameras.front().name;
  sim::TaskSpec task;
  task.target = targets[static_cast<std::size_t>(index) % targets.size()];
  task.action_interface = sim::ActionInterface::kJsonCommand;
  task.max_steps = options.max_steps;
  Observation obs = env.reset(seed, task);
  const std::unique_ptr<sim::Expert> expert = world.make_expert(sim::ActionInterface::kJsonCommand);
  policy::EpisodeState state = policy.new_episode(mix_seed(seed, 0xda99e7));
  Rng beta_rng(mix_seed(seed, 0xbe7a));

  JsonDaggerEpisode e;
  for (int step = 0;; ++step) {
    const std::string label = expert->next(env).text;
    const JsonCommandParse parsed = parse_json_command(label);
    if (!parsed.command) {
      throw Error(ErrorCategory::kInternal, "json dagger: the " + world.name() +
                                                " expert's command '" + label +
                                                "' does not parse: " + parsed.reason);
    }
    const bool label_stop = parsed.command->is_stop();
    data::FrameRecord frame;
    frame.image_file_name = frame_name(index, step);
    frame.instruction = env.task().instruction;
    frame.output = label;
    write_png(images_dir / frame.image_file_name, obs.images.at(camera));
    e.frames.push_back(std::move(frame));

    const policy::PolicyOutput out = policy.act(obs, state);
    const bool valid = out.command.has_value();
    const bool policy_stop = valid && out.command->is_stop();
    e.invalid_commands += valid ? 0 : 1;
    const bool overrule_stop = policy_stop && !label_stop;
    e.corrected_stops += overrule_stop ? 1 : 0;
    const bool expert_turn =
        !valid || overrule_stop || (options.beta > 0.0 && beta_rng.bernoulli(options.beta));
    const sim::StepResult r = env.step(sim::Action::command(
        expert_turn ? label : shorten_move(out.command_text, options.max_move_m)));
    obs = r.observation;
    const bool stopped = expert_turn ? label_stop : policy_stop;
    if (r.done || stopped) {
      e.success = r.success;
      break;
    }
  }
  return e;
}

int record_json_dagger_frames(const std::filesystem::path& dir, const sim::World& world,
                              const policy::Policy& policy, const JsonDaggerOptions& options) {
  options.validate();
  check_policy(policy);                                         // before the directory is touched
  world.features().action(sim::ActionInterface::kJsonCommand);  // throws naming what it takes
  const std::vector<std::string> targets =
      options.targets.empty() ? world.targets() : options.targets;
  for (const auto& t : targets) world.check_target(t);
  const sim::CameraFeature& camera = world.features().cameras.front();
  const nlohmann::json settings = {
      {"kind", "json_dagger"},
      {"policy", options.policy_dir},
      {"seed", options.seed},
      {"targets", targets},
      {"beta", options.beta},
      {"max_steps", options.max_steps},
      {"max_move_m", options.max_move_m},
      {"image_width", options.env.image_width > 0 ? options.env.image_width : camera.width},
      {"image_height", options.env.image_height > 0 ? options.env.image_height : camera.height},
      {"paraphrases", "train"},
      {"labels", "json_expert"}};
  const auto settings_path = dir / kJsonDaggerSettingsName;
  const auto csv_path = dir / data::kFrameCsvName;
  std::vector<data::FrameRecord> records;
  std::set<int> have;
  if (std::filesystem::exists(settings_path)) {
    nlohmann::json stored;
    try {
      stored = nlohmann::json::parse(read_file(settings_path));
    } catch (const nlohmann::json::exception& ex) {
      throw_bad_file(settings_path.string() + " is not valid JSON: " + ex.what());
    }
    // Recordings from before --dagger-max-move executed every move whole.
    check_same_settings(dir, stored, settings, {{"max_move_m", 0.0}});
    if (std::filesystem::exists(csv_path)) records = data::read_frame_csv(csv_path);
    for (const auto& r : records) {
      const int i = episode_of(r.image_file_name);
      if (i < 0) {
        throw_bad_file(csv_path.string() + ": '" + r.image_file_name +
                       "' is not a frame this recorder wrote (dagger_<episode>_<step>.png)");
      }
      have.insert(i);
    }
  } else if (std::filesystem::exists(csv_path)) {
    throw_bad_config(dir.string() + " holds a frame dataset without " + kJsonDaggerSettingsName +
                     " (not a DAgger recording): use another --out");
  }
  const auto images = dir / data::kFrameImageDir;
  std::filesystem::create_directories(images);
  write_file_atomic(settings_path, settings.dump(2) + "\n");

  std::unique_ptr<sim::Env> env;  // built on the first missing episode
  for (int i = 0; i < options.episodes; ++i) {
    if (have.count(i)) continue;
    // With the recording's extra cameras, as every recorder: the policy sees what it saw in
    // the episodes it was trained on.
    if (!env) env = world.make_env(recording_env_options(world, options.env));
    const JsonDaggerEpisode e =
        run_json_dagger_episode(world, *env, policy, i, targets, options, images);
    records.insert(records.end(), e.frames.begin(), e.frames.end());
    data::write_frame_csv(csv_path, records);  // after every episode: a stop loses at most one
    have.insert(i);
    if (options.on_episode) options.on_episode(i, e);
  }
  return static_cast<int>(have.size());
}

}  // namespace vla::collect
