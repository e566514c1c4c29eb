#include "vla/collect/episode_recorder.h"

#include <algorithm>
#include <array>
#include <memory>

#include "vla/collect/resumable_recording.h"
#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/core/rng.h"

namespace vla::collect {
namespace {

// Bursts of noise on the executed twist, held for burst_steps control steps.
class TwistNoise {
 public:
  TwistNoise(const ExpertNoise& noise, const sim::ActionSpace& twist, std::uint64_t seed)
      : noise_(noise), twist_(twist), rng_(seed) {}

  sim::Action executed(const sim::Action& expert) {
    if (burst_left_ == 0 && rng_.bernoulli(noise_.burst_prob)) {
      burst_left_ = noise_.burst_steps;
      offset_ = {rng_.normal(0.0, noise_.v_std_mps), rng_.normal(0.0, noise_.omega_std_rps)};
    }
    if (burst_left_ == 0) return expert;
    --burst_left_;
    // The env's drive controller still enforces the velocity and acceleration limits.
    sim::Action out = expert;
    for (std::size_t i = 0; i < 2; ++i) {
      out.values[i] = std::clamp(expert.values[i] + offset_[i], twist_.min[i], twist_.max[i]);
    }
    return out;
  }

 private:
  ExpertNoise noise_;
  const sim::ActionSpace& twist_;
  Rng rng_;
  int burst_left_ = 0;
  std::array<double, 2> offset_{};
};

}  // namespace

void ExpertNoise::validate() const {
  auto bad = [](const std::string& what) {
    throw Error(ErrorCategory::kBadConfig, "expert noise: " + what);
  };
  if (!(fraction >= 0.0 && fraction <= 1.0)) bad("fraction must be in [0, 1]");
  if (!(burst_prob >= 0.0 && burst_prob <= 1.0)) bad("burst_prob must be in [0, 1]");
  if (burst_steps < 1) bad("burst_steps must be >= 1");
  if (!(v_std_mps >= 0.0) || !(omega_std_rps >= 0.0)) bad("v_std_mps, omega_std_rps must be >= 0");
}

namespace {

// Which steps of an episode are stored, and how their images are made: every step as the env
// observed it (the default), or only `steps` (sorted) with `cameras` rendered on demand.
struct KeptSteps {
  bool all = true;
  std::vector<int> steps;
  std::vector<sim::CameraFeature> cameras;
};

// The expert's episode; `length` gets its number of steps.
data::Episode expert_episode(const sim::World& world, sim::Env& env, std::uint64_t seed,
                             const std::string& target, sim::ActionInterface interface,
                             TwistNoise* perturb, const KeptSteps& kept, int& length) {
  const sim::Recording& recording = world.recording();
  sim::TaskSpec task;
  task.target = target;
  task.action_interface = interface;
  Observation obs = env.reset(seed, task);
  const std::unique_ptr<sim::Expert> expert = world.make_expert(interface);
  data::Episode e;
  e.instruction = env.task().instruction;
  e.seed = seed;
  e.target = target;
  e.action_interface = sim::to_string(interface);
  e.annotations = recording.annotations(env, seed);
  std::vector<std::vector<std::vector<double>>*> extra;
  for (const auto& name : recording.extra_action_spaces()) {
    extra.push_back(&e.extra_actions["actions_" + name]);
  }
  const bool timestamps = recording.stores_timestamps();
  std::size_t next_kept = 0;
  for (length = 0;; ++length) {
    const bool keep =
        kept.all || (next_kept < kept.steps.size() && kept.steps[next_kept] == length);
    if (keep && !kept.all) {
      ++next_kept;
      for (const auto& c : kept.cameras)
        obs.images[c.name] = env.render_camera(c.name, c.width, c.height);
    }
    // The observation the action was chosen from is stored with it (robomimic convention).
    if (keep) {
      append_frame(e, obs, env, recording);
      e.states.push_back(obs.state);
      if (timestamps) e.timestamps.push_back(obs.time_s);
    }
    const sim::Action action = expert->next(env);
    sim::ActionLabel label = recording.label(env, interface, action);
    if (label.extra.size() != extra.size()) {
      throw Error(ErrorCategory::kInternal, "the " + world.name() + " recording labelled " +
                                                std::to_string(label.extra.size()) + " of its " +
                                                std::to_string(extra.size()) +
                                                " extra action spaces");
    }
    sim::StepResult r = env.step(perturb ? perturb->executed(action) : action);
    if (keep) {
      e.actions.push_back(std::move(label.values));  // the label: always the expert's own choice
      if (!label.text.empty()) e.action_texts.push_back(std::move(label.text));
      for (std::size_t i = 0; i < extra.size(); ++i) extra[i]->push_back(std::move(label.extra[i]));
      e.rewards.push_back(r.reward);
      e.dones.push_back(r.done ? 1 : 0);
    }
    obs = std::move(r.observation);
    if (r.done) {
      e.success = r.success;
      ++length;
      break;
    }
  }
  return e;
}

}  // namespace

data::Episode run_expert_episode(const sim::World& world, sim::Env& env, std::uint64_t seed,
                                 const std::string& target, sim::ActionInterface interface,
                                 const ExpertNoise& noise,
                                 std::optional<std::uint64_t> noise_seed) {
  std::optional<TwistNoise> perturb;
  if (noise_seed.has_value() && interface == sim::ActionInterface::kTwist) {
    perturb.emplace(noise, world.features().action(sim::ActionInterface::kTwist), *noise_seed);
  }
  int length = 0;
  data::Episode e = expert_episode(world, env, seed, target, interface,
                                   perturb ? &*perturb : nullptr, KeptSteps{}, length);
  const AudioClip track = world.recording().episode_audio(env);
  e.audio = track.samples;
  e.audio_sample_rate_hz = track.sample_rate_hz;
  return e;
}

data::Episode run_still_frames(const sim::World& world, sim::Env& env, std::uint64_t seed,
                               const std::string& target, sim::ActionInterface interface,
                               int stills, std::uint64_t pick_seed,
                               const std::vector<sim::CameraFeature>& cameras, bool at_reset) {
  if (stills < 1) throw_invalid_argument("stills must be >= 1");
  if (at_reset && stills != 1) throw_invalid_argument("stills at reset keep one frame (stills 1)");
  KeptSteps kept;
  kept.all = false;
  kept.cameras = cameras;
  int length = 0;
  if (at_reset) {
    kept.steps = {0};
    return expert_episode(world, env, seed, target, interface, nullptr, kept, length);
  }
  expert_episode(world, env, seed, target, interface, nullptr, kept, length);  // its length
  // `stills` distinct steps of [0, length), uniformly (a partial Fisher-Yates shuffle).
  std::vector<int> order(static_cast<std::size_t>(length));
  for (int t = 0; t < length; ++t) order[static_cast<std::size_t>(t)] = t;
  Rng rng(pick_seed);
  const int n = std::min(stills, length);
  for (int i = 0; i < n; ++i) {
    std::swap(order[static_cast<std::size_t>(i)],
              order[static_cast<std::size_t>(rng.uniform_int(i, length - 1))]);
  }
  kept.steps.assign(order.begin(), order.begin() + n);
  std::sort(kept.steps.begin(), kept.steps.end());
  // The expert and the physics are deterministic given the seed: the same episode again.
  return expert_episode(world, env, seed, target, interface, nullptr, kept, length);
}

std::vector<sim::CameraFeature> rendered_cameras(const sim::World& world,
                                                 const sim::EnvOptions& options) {
  std::vector<sim::CameraFeature> out;
  for (sim::CameraFeature c : world.rendered_cameras(options.extra_cameras)) {
    // Depth cameras (nav's front_depth) are stored through Recording::depth_mm, not as images.
    if (c.channels != 3) continue;
    if (options.image_width > 0) c.width = options.image_width;
    if (options.image_height > 0) c.height = options.image_height;
    out.push_back(c);
  }
  return out;
}

void append_frame(data::Episode& e, const Observation& obs, const sim::Env& env,
                  const sim::Recording& recording) {
  if (obs.images.empty()) return;
  for (const auto& [name, image] : obs.images) {
    if (!recording.stores_camera(name)) continue;
    (name == "front" ? e.front : e.cameras[name]).push_back(image);
  }
  std::vector<std::uint16_t> mm = recording.depth_mm(env);
  if (!mm.empty()) e.depth_mm.push_back(std::move(mm));
}

sim::EnvOptions recording_env_options(const sim::World& world, sim::EnvOptions options) {
  for (const auto& camera : world.recording().extra_cameras()) {
    if (std::find(options.extra_cameras.begin(), options.extra_cameras.end(), camera) ==
        options.extra_cameras.end()) {
      options.extra_cameras.push_back(camera);
    }
  }
  return options;
}

int record_episodes(const std::filesystem::path& dir, const sim::World& world,
                    const EpisodeRecorderOptions& options) {
  options.noise.validate();
  const sim::Recording& recording = world.recording();
  const std::vector<std::string> targets =
      options.targets.empty() ? world.targets() : options.targets;
  for (const auto& t : targets) world.check_target(t);
  const sim::ActionInterface interface =
      options.action_interface.value_or(recording.default_interface(world));
  world.features().action(interface);  // throws listing the interfaces the world takes
  if (options.stills < 0) throw_bad_config("stills must be >= 0");
  if (options.stills_at_reset && options.stills != 1) {
    throw_bad_config("stills at reset keep each episode's reset frame: stills must be 1");
  }
  if (options.stills > 0 && options.noise.fraction > 0.0) {
    throw_bad_config("a still-frame set is recorded from the clean expert: no expert noise");
  }
  const sim::EnvOptions env_options = recording_env_options(world, options.env);
  const std::vector<sim::CameraFeature> cameras = rendered_cameras(world, env_options);
  sim::EnvOptions run_options = env_options;
  if (options.stills > 0) run_options.render = false;  // only the kept steps are rendered
  nlohmann::json env_args = {{"env_name", world.name()},
                             {"action_interface", sim::to_string(interface)},
                             {"seed", options.seed},
                             {recording.task_list_key(), targets},
                             {"env_kwargs", recording.env_kwargs(env_options)}};
  const std::vector<std::string> extra = recording.extra_action_spaces();
  if (!extra.empty()) env_args["extra_action_spaces"] = extra;
  // Only still-frame sets say so: a folder of whole episodes cannot be resumed as one.
  if (options.stills > 0) env_args["stills_per_episode"] = options.stills;
  if (options.stills_at_reset) env_args["stills_at_reset"] = true;
  ResumableRecording resumable;
  // Worlds that take twists can be recorded perturbed; their datasets say with what noise.
  const bool perturbable = world.features().takes(sim::ActionInterface::kTwist);
  if (perturbable) {
    env_args["expert_noise"] = config::to_json(options.noise);
    // Datasets from before perturbed episodes existed were all clean.
    resumable.absent_settings = {{"expert_noise", config::to_json(ExpertNoise{})}};
  } else if (options.noise.fraction > 0.0) {
    throw_bad_config("expert noise: the " + world.name() +
                     " world takes no twist actions to perturb");
  }
  std::unique_ptr<sim::Env> env;  // built on the first missing episode
  resumable.episodes = options.episodes;
  resumable.seed = options.seed;
  resumable.names = targets;
  resumable.on_episode = options.on_episode;
  resumable.run = [&](const EpisodeSlot& slot) {
    if (!env) env = world.make_env(run_options);
    if (options.stills > 0) {
      return run_still_frames(world, *env, slot.seed, slot.task, interface, options.stills,
                              mix_seed(slot.seed, 0x5711), cameras, options.stills_at_reset);
    }
    // The perturbation draw has its own stream, so a clean episode i is the same episode with
    // or without noise enabled for the dataset.
    const std::uint64_t noise_seed = mix_seed(slot.seed, 0xda27);
    const bool perturbed = Rng(noise_seed).uniform() < options.noise.fraction;
    return run_expert_episode(
        world, *env, slot.seed, slot.task, interface, options.noise,
        perturbed ? std::optional<std::uint64_t>(mix_seed(noise_seed, 1)) : std::nullopt);
  };
  return record_resumable(dir, env_args, resumable);
}

}  // namespace vla::collect
