#include "vla/eval/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "vla/core/error.h"
#include "vla/core/json_command.h"
#include "vla/core/rng.h"
#include "vla/policy/heads/registry.h"
#include "vla/runtime/chunk_scheduler.h"
#include "vla/sim/env.h"
#include "vla/sim/registry.h"

namespace vla::eval {

const sim::World& ClosedLoopConfig::sim_world() const {
  try {
    return sim::find_world(world.empty() ? sim::world_names().front() : world);
  } catch (const Error& e) {
    throw_bad_config(std::string("closed_loop.world: ") + e.what());
  }
}

ClosedLoopConfig ClosedLoopConfig::resolved() const {
  ClosedLoopConfig c = *this;
  const sim::World& w = sim_world();
  c.world = w.name();
  if (c.targets.empty()) c.targets = w.targets();
  return c;
}

void ClosedLoopConfig::validate() const {
  const sim::World& w = sim_world();
  if (episodes_per_target < 1) throw_bad_config("closed_loop.episodes_per_target must be >= 1");
  for (const auto& t : targets) {
    try {
      w.check_target(t);
    } catch (const Error& e) {
      throw_bad_config(std::string("closed_loop.targets: ") + e.what());
    }
  }
  if (layouts != "both" && layouts != "seen" && layouts != "unseen") {
    throw_bad_config("closed_loop.layouts must be \"both\", \"seen\" or \"unseen\", got \"" +
                     layouts + "\"");
  }
  if (max_steps < 0) throw_bad_config("closed_loop.max_steps must be >= 0 (0 = world default)");
  if (replan_every < 0) throw_bad_config("closed_loop.replan_every must be >= 0 (0 = whole chunk)");
  if (!(max_move_m >= 0.0))
    throw_bad_config("closed_loop.max_move_m must be >= 0 (0 = whole move)");
  if (stop_hold_steps < 1) throw_bad_config("closed_loop.stop_hold_steps must be >= 1");
  if (blend != "none" && blend != "ensemble") {
    throw_bad_config("closed_loop.blend must be \"none\" or \"ensemble\", got \"" + blend + "\"");
  }
  if (!(ensemble_m >= 0) || !std::isfinite(ensemble_m)) {
    throw_bad_config("closed_loop.ensemble_m must be a finite number >= 0");
  }
  if (!(stop_speed_mps >= 0) || !(stop_yaw_rate_rps >= 0)) {
    throw_bad_config("closed_loop.stop_speed_mps and stop_yaw_rate_rps must be >= 0");
  }
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    throw_bad_config("closed_loop shard " + std::to_string(shard.index) + "/" +
                     std::to_string(shard.count) + ": needs 0 <= index < count");
  }
  if (image_width < 8 || image_height < 8) {
    throw_bad_config("closed_loop.image_width/image_height must be >= 8");
  }
  if (gif_episodes < 0 || gif_frame_every < 0) {
    throw_bad_config("closed_loop.gif_episodes and gif_frame_every must be >= 0");
  }
  arrival.validate();
}

GroupStats aggregate(const std::vector<EpisodeResult>& episodes, const std::string& paraphrases,
                     const std::string& layout) {
  GroupStats g;
  g.paraphrases = paraphrases;
  g.layout = layout;
  double steps = 0, steps_success = 0;
  for (const auto& e : episodes) {
    if (paraphrases != "all" && e.paraphrases != paraphrases) continue;
    if (layout != "all" && e.layout != layout) continue;
    ++g.episodes;
    steps += e.steps;
    if (e.success) {
      ++g.successes;
      steps_success += e.steps;
    }
    g.collisions += e.collisions;
    g.collision_episodes += e.collisions > 0 ? 1 : 0;
    g.wrong_target += e.wrong_target ? 1 : 0;
    g.rejected += e.rejected;
  }
  g.success_ci = wilson_interval(g.successes, g.episodes);
  g.mean_steps = g.episodes > 0 ? steps / g.episodes : 0.0;
  g.mean_steps_success = g.successes > 0 ? steps_success / g.successes : 0.0;
  return g;
}

// The report's rows: all episodes, then per paraphrase set and per layout where there are two.
std::vector<GroupStats> report_groups(const ClosedLoopConfig& config,
                                      const std::vector<EpisodeResult>& episodes) {
  std::vector<GroupStats> groups;
  groups.push_back(aggregate(episodes, "all", "all"));
  const std::vector<std::string> sets = config.held_out
                                            ? std::vector<std::string>{"train", "held_out"}
                                            : std::vector<std::string>{"train"};
  const std::vector<std::string> layouts = config.layouts == "both"
                                               ? std::vector<std::string>{"seen", "unseen"}
                                               : std::vector<std::string>{config.layouts};
  if (sets.size() > 1) {
    for (const auto& s : sets) groups.push_back(aggregate(episodes, s, "all"));
  }
  if (layouts.size() > 1) {
    for (const auto& l : layouts) groups.push_back(aggregate(episodes, "all", l));
  }
  for (const auto& s : sets) {
    for (const auto& l : layouts) groups.push_back(aggregate(episodes, s, l));
  }
  // Layouts "both" with one episode per target has no unseen episodes: drop empty rows.
  std::erase_if(groups, [](const GroupStats& g) {
    return g.episodes == 0 && !(g.paraphrases == "all" && g.layout == "all");
  });
  return groups;
}

namespace {

// One GIF frame: the first camera (scaled to the map's height) beside the world's map; the
// camera alone where the world draws no map.
Image gif_frame(const sim::World& world, const sim::Env& env, const Observation& obs) {
  const std::string camera = world.features().cameras.front().name;
  auto it = obs.images.find(camera);
  const bool has_camera = it != obs.images.end() && it->second.channels == 3;
  Image map = world.map_image(env, 15.0);
  if (map.empty()) return has_camera ? it->second : Image{};
  if (map.channels != 3) return {};
  if (!has_camera) return map;
  Image cam = resize(it->second, map.height, map.height);
  Image out(cam.width + map.width, map.height, 3);
  for (int y = 0; y < out.height; ++y) {
    std::copy(cam.row(y), cam.row(y) + cam.width * 3, out.row(y));
    std::copy(map.row(y), map.row(y) + map.width * 3, out.row(y) + cam.width * 3);
  }
  return out;
}

struct EpisodePlan {
  std::string target, paraphrases, layout;
  std::uint64_t seed;
};

// The plan: per target, episode j is seen or unseen, run once per paraphrase set. Seeds follow
// the recorder's target order (`recorder_targets`), so seen layouts are the recorded ones.
std::vector<EpisodePlan> plan_episodes(const ClosedLoopConfig& config,
                                       const std::vector<std::string>& targets,
                                       const std::vector<std::string>& recorder_targets) {
  std::vector<EpisodePlan> plan;
  const std::uint64_t unseen_base = mix_seed(config.seed, 0x756E7365656EULL);  // "unseen"
  const auto n_targets = recorder_targets.size();
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const std::string& target = targets[t];
    const auto rec = std::find(recorder_targets.begin(), recorder_targets.end(), target);
    const std::uint64_t rec_index = static_cast<std::uint64_t>(rec - recorder_targets.begin());
    int seen = 0, unseen = 0;
    for (int j = 0; j < config.episodes_per_target; ++j) {
      const bool is_seen = config.layouts == "seen" || (config.layouts == "both" && j % 2 == 0);
      EpisodePlan p;
      p.target = target;
      p.layout = is_seen ? "seen" : "unseen";
      p.seed = is_seen ? mix_seed(config.train_seed,
                                  static_cast<std::uint64_t>(seen++) * n_targets + rec_index)
                       : mix_seed(unseen_base,
                                  static_cast<std::uint64_t>(unseen++) * n_targets + rec_index);
      p.paraphrases = "train";
      plan.push_back(p);
      if (config.held_out) {
        p.paraphrases = "held_out";
        plan.push_back(p);
      }
    }
  }
  return plan;
}

// Whether this process runs plan index `i`: its claim (handed out across processes) or its
// round-robin shard.
bool runs_here(const ClosedLoopConfig& config, int i) {
  return config.claim ? config.claim(i) : i % config.shard.count == config.shard.index;
}

sim::EnvOptions env_options(const ClosedLoopConfig& config, bool render_depth) {
  sim::EnvOptions options;
  options.image_width = config.image_width;
  options.image_height = config.image_height;
  if (render_depth) options.extra_cameras = {"front_depth"};
  return options;
}

sim::TaskSpec task_of(const EpisodePlan& p, sim::ActionInterface interface,
                      const ClosedLoopConfig& config) {
  sim::TaskSpec task;
  task.target = p.target;
  task.action_interface = interface;
  task.held_out_instructions = p.paraphrases == "held_out";
  task.max_steps = config.max_steps;
  return task;
}

// How the episode ended, by the world's success rule on the final state.
void judge_episode(const sim::World& world, const sim::Env& env, const ArrivalCriteria& tolerance,
                   bool env_success, EpisodeResult& e) {
  // The env ends an episode on its own (stricter) arrival test: the robot has stopped there.
  if (env_success) e.stopped = true;
  if (e.stopped) e.truncated = false;
  e.steps = env.steps();
  const Arrival arrival = check_arrival(world, env, tolerance);
  e.final_distance_m = arrival.goal_distance_m;
  e.final_bearing_deg = arrival.goal_bearing_deg;
  e.success = e.stopped && arrival.at_goal;
  e.wrong_target = e.stopped && !arrival.at_goal && !arrival.other_target.empty();
  e.wrong_target_name = e.wrong_target ? arrival.other_target : "";
}

}  // namespace

ClosedLoopResult run_closed_loop(
    const policy::Policy& policy, const ClosedLoopConfig& config,
    const std::function<void(int, int, const EpisodeResult&)>& on_episode,
    const StepObserver& on_step) {
  config.validate();
  if (policy.model()->is_training()) {
    throw_invalid_argument(
        "closed-loop evaluation needs the policy in eval mode (model()->eval())");
  }
  const bool json = policy::describe_head(policy.config().head).emits_commands;
  const sim::World& world = config.sim_world();
  const sim::ActionSpace& space = world.features().actions.front();
  if (json && !world.features().takes(sim::ActionInterface::kJsonCommand)) {
    throw_invalid_argument("closed-loop evaluation: the " + world.name() +
                           " world takes no JSON commands, and this policy's head \"" +
                           policy.config().head + "\" emits them");
  }
  if (!json && policy.config().action_dim != space.dim()) {
    throw_invalid_argument("closed-loop evaluation in the " + world.name() + " world needs " +
                           sim::to_string(space.interface) + " actions (action_dim " +
                           std::to_string(space.dim()) + ")" +
                           (world.features().takes(sim::ActionInterface::kJsonCommand)
                                ? " or a JSON-command policy"
                                : "") +
                           "; this policy has head \"" + policy.config().head +
                           "\" with action_dim " + std::to_string(policy.config().action_dim));
  }
  const auto& cams = policy.config().cameras;
  const bool depth = std::find(cams.begin(), cams.end(), "front_depth") != cams.end();
  const std::uint64_t sample_seed = config.seed;
  DriverFactory make = [&policy, json, sample_seed](std::uint64_t episode_seed) -> Driver {
    auto state = std::make_shared<policy::EpisodeState>(
        policy.new_episode(mix_seed(sample_seed ^ episode_seed, 1)));
    return [&policy, json, state](const sim::Env&, const Observation& obs) {
      policy::PolicyOutput out = policy.act(obs, *state);
      DriverStep step;
      if (json) {
        step.command_text = out.command_text;
        // "move 0.0" is the seed's stop; the env counts it as a step and the episode ends.
        step.stop_command = out.command && out.command->is_stop();
        return step;
      }
      torch::Tensor a = out.chunk.actions.to(torch::kDouble).contiguous();
      const auto* p = a.data_ptr<double>();
      for (std::int64_t i = 0; i < a.size(0); ++i) {
        step.rows.emplace_back(p + i * a.size(1), p + (i + 1) * a.size(1));
      }
      return step;
    };
  };
  return run_closed_loop_with(make, json, depth, config, on_episode, on_step);
}

ClosedLoopResult run_closed_loop_expert(
    const std::string& interface, const ClosedLoopConfig& config,
    const std::function<void(int, int, const EpisodeResult&)>& on_episode,
    const StepObserver& on_step) {
  const sim::World& world = config.sim_world();
  const sim::ActionInterface chosen = sim::parse_action_interface(interface);
  const bool json = chosen == sim::ActionInterface::kJsonCommand;
  if (!json && chosen != world.features().actions.front().interface) {
    throw_invalid_argument(
        "expert interface \"" + interface + "\": closed loop drives the " + world.name() +
        " world in " + sim::to_string(world.features().actions.front().interface) +
        (world.features().takes(sim::ActionInterface::kJsonCommand) ? " or json" : ""));
  }
  world.make_expert(chosen);  // throws now, naming the interface, when the world has none
  DriverFactory make = [&world, chosen, json](std::uint64_t) -> Driver {
    std::shared_ptr<sim::Expert> expert = world.make_expert(chosen);
    return [expert, json](const sim::Env& env, const Observation&) {
      DriverStep step;
      sim::Action a = expert->next(env);
      if (json) {
        const JsonCommandParse c = parse_json_command(a.text);
        step.stop_command = c.command && c.command->is_stop();
        step.command_text = std::move(a.text);
      } else {
        step.rows.push_back(std::move(a.values));
      }
      return step;
    };
  };
  return run_closed_loop_with(make, json, /*render_depth=*/false, config, on_episode, on_step);
}

ClosedLoopResult run_closed_loop_with(
    const DriverFactory& make_driver, bool json, bool render_depth, const ClosedLoopConfig& config,
    const std::function<void(int, int, const EpisodeResult&)>& on_episode,
    const StepObserver& on_step) {
  config.validate();
  const sim::World& world = config.sim_world();
  const sim::ActionInterface interface =
      json ? sim::ActionInterface::kJsonCommand : world.features().actions.front().interface;
  world.features().action(interface);  // throws when the world does not take it
  const bool twist = interface == sim::ActionInterface::kTwist;
  ClosedLoopResult res;
  res.config = config.resolved();
  // The recorder's target order: seen layouts index its episodes with it.
  const std::vector<std::string> recorder_targets = world.targets();
  res.interface = sim::to_string(interface);

  const std::unique_ptr<sim::Env> env_owner = world.make_env(env_options(config, render_depth));
  sim::Env& env = *env_owner;
  std::unique_ptr<sim::Expert> trace_expert;  // traced runs: what the expert would send

  const std::vector<EpisodePlan> plan = plan_episodes(config, res.config.targets, recorder_targets);

  const int frame_every = config.gif_frame_every > 0 ? config.gif_frame_every : json ? 1 : 5;
  constexpr int kMaxGifFramesPerEpisode = 150;
  int done = 0;
  for (std::size_t index = 0; index < plan.size(); ++index) {
    const int plan_index = static_cast<int>(index);
    if (!runs_here(config, plan_index)) continue;
    const EpisodePlan& p = plan[index];
    Observation obs = env.reset(p.seed, task_of(p, interface, config));
    const Driver drive = make_driver(p.seed);

    EpisodeResult e;
    e.target = p.target;
    e.instruction = env.task().instruction;
    e.paraphrases = p.paraphrases;
    e.layout = p.layout;
    e.room = world.scene_name(env);
    e.seed = p.seed;
    const bool record = plan_index < config.gif_episodes;
    int gif_frames = 0;
    auto maybe_frame = [&](const Observation& o, bool force) {
      if (!record || gif_frames >= kMaxGifFramesPerEpisode) return;
      if (!force && env.steps() % frame_every != 0) return;
      Image f = gif_frame(world, env, o);
      if (f.empty()) return;
      if (!res.gif_frames.empty() &&
          (f.width != res.gif_frames[0].width || f.height != res.gif_frames[0].height)) {
        return;
      }
      res.gif_frames.push_back(std::move(f));
      res.gif_frame_episode.push_back(plan_index);
      ++gif_frames;
    };
    maybe_frame(obs, true);

    bool env_done = false, env_success = false;
    int still = 0;
    // Time in control steps: chunk row i answers step start + i.
    runtime::SchedulerConfig blend_cfg;
    blend_cfg.blend = config.blend;
    blend_cfg.ensemble_m = config.ensemble_m;
    runtime::ChunkScheduler scheduler(blend_cfg);
    std::uint64_t chunk_sequence = 0;
    // One env step. A traced run first records the state the driver acted on and what the
    // expert would send there (only traced runs pay for the expert's query).
    // The trace's expert is made per episode (it may keep a plan), and only for traced runs.
    if (on_step) trace_expert = world.make_expert(interface);
    auto take_step = [&](const sim::Action& a, const std::string& command) {
      StepTrace t;
      if (on_step) {
        t.episode = plan_index;
        t.step = env.steps();
        const sim::TracePoint p = world.trace_point(env);
        t.pose = sim::Pose2{p.x, p.y, p.yaw};
        t.goal.visible = p.goal_visible;
        t.goal.distance_m = p.goal_distance_m;
        t.goal.bearing_rad = p.goal_bearing_rad;
        t.v = a.values.size() > 0 ? a.values[0] : 0.0;
        t.omega = a.values.size() > 1 ? a.values[1] : 0.0;
        t.command = command;
        const sim::Action x = trace_expert->next(env);
        if (json) {
          t.expert_command = x.text;
        } else {
          t.expert_v = x.values.size() > 0 ? x.values[0] : 0.0;
          t.expert_omega = x.values.size() > 1 ? x.values[1] : 0.0;
        }
      }
      sim::StepResult r = env.step(a);
      if (on_step) {
        t.collision = r.collision;
        on_step(t);
      }
      e.collisions += r.collision ? 1 : 0;
      e.rejected += r.rejected ? 1 : 0;
      env_done = r.done;
      env_success = r.success;
      e.truncated = r.truncated;
      obs = std::move(r.observation);
      maybe_frame(obs, env_done);
    };
    while (!env_done && !e.stopped) {
      const DriverStep next = drive(env, obs);
      if (json) {
        const std::string sent = shorten_move(next.command_text, config.max_move_m);
        take_step(sim::Action::command(sent), sent);
        if (next.stop_command) e.stopped = true;
        continue;
      }
      if (next.rows.empty())
        throw Error(ErrorCategory::kInternal, "closed loop: the driver returned no action rows");
      const std::size_t rows =
          config.replan_every > 0
              ? std::min<std::size_t>(static_cast<std::size_t>(config.replan_every),
                                      next.rows.size())
              : next.rows.size();
      if (config.blend != "none") {
        const double now = static_cast<double>(env.steps());
        runtime::Chunk chunk;
        chunk.sequence = ++chunk_sequence;
        chunk.start_s = now;
        chunk.dt_s = 1.0;
        for (const auto& row : next.rows) chunk.actions.push_back(row);
        scheduler.offer(std::move(chunk), now);
      }
      for (std::size_t i = 0; i < rows && !env_done && !e.stopped; ++i) {
        std::vector<double> row = next.rows[i];
        if (config.blend != "none") {
          // The middle of step t's interval: every chunk whose rows cover t contributes.
          const auto blended = scheduler.action_at(static_cast<double>(env.steps()) + 0.5);
          if (blended) row = *blended;
        }
        take_step(sim::Action::vector(row), "");
        // A twist policy stops by standing still; other interfaces end when the env says so.
        if (!twist || row.size() < 2) continue;
        const bool slow =
            std::abs(row[0]) < config.stop_speed_mps && std::abs(row[1]) < config.stop_yaw_rate_rps;
        still = slow ? still + 1 : 0;
        if (still >= config.stop_hold_steps) e.stopped = true;
      }
    }
    judge_episode(world, env, config.arrival, env_success, e);
    res.episodes.push_back(e);
    res.episode_index.push_back(plan_index);
    ++done;
    if (on_episode) on_episode(done, static_cast<int>(plan.size()), res.episodes.back());
  }

  res.groups = report_groups(res.config, res.episodes);
  return res;
}

}  // namespace vla::eval
