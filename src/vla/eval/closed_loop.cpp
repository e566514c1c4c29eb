#include "vla/eval/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/runtime/chunk_scheduler.h"
#include "vla/sim/env.h"
#include "vla/sim/nav_command.h"
#include "vla/sim/worlds/nav/nav_env.h"
#include "vla/sim/worlds/nav/nav_expert.h"
#include "vla/sim/worlds/nav/nav_layout.h"
#include "vla/sim/worlds/nav/top_down_map.h"

namespace vla::eval {

void ClosedLoopConfig::validate() const {
  if (episodes_per_target < 1) throw_bad_config("closed_loop.episodes_per_target must be >= 1");
  if (targets.empty()) throw_bad_config("closed_loop.targets must not be empty");
  for (const auto& t : targets) {
    bool known = false;
    std::string names;
    for (const auto& s : sim::nav::target_specs()) {
      known = known || s.name == t;
      names += (names.empty() ? "" : ", ") + s.name;
    }
    if (!known)
      throw_bad_config("closed_loop.targets: unknown target '" + t + "' (known: " + names + ")");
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

namespace {

// Recorder target order (data/episode_recorder.h): seen layouts index its episodes with it.
const std::vector<std::string> kRecorderTargets = {"ball", "medkit", "trash_bin"};

// One GIF frame: the front camera (scaled to the map's height) beside the top-down map.
Image gif_frame(sim::nav::NavEnv& env, const Observation& obs) {
  Image map = sim::nav::draw_top_down_map(env, 15.0);
  if (map.channels != 3) return {};
  auto it = obs.images.find("front");
  if (it == obs.images.end() || it->second.channels != 3) return map;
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
  const bool json = policy.config().head == "json";
  if (!json && policy.config().action_dim != 2) {
    throw_invalid_argument(
        "closed-loop evaluation in the nav world needs twist actions [v, omega] (action_dim 2) or "
        "a JSON-command policy; this policy has head \"" +
        policy.config().head + "\" with action_dim " + std::to_string(policy.config().action_dim));
  }
  const auto& cams = policy.config().cameras;
  const bool depth = std::find(cams.begin(), cams.end(), "front_depth") != cams.end();
  const std::uint64_t sample_seed = config.seed;
  DriverFactory make = [&policy, json, sample_seed](std::uint64_t episode_seed) -> Driver {
    auto state = std::make_shared<policy::EpisodeState>(
        policy.new_episode(mix_seed(sample_seed ^ episode_seed, 1)));
    return [&policy, json, state](const sim::nav::NavEnv&, const Observation& obs) {
      policy::PolicyOutput out = policy.act(obs, *state);
      DriverStep step;
      if (json) {
        step.command_text = out.command_text;
        // "move 0.0" is the seed's stop; the env counts it as a step and the episode ends.
        step.stop_command = out.command && out.command->is_stop();
        return step;
      }
      torch::Tensor a = out.chunk.actions.to(torch::kDouble).contiguous();
      for (std::int64_t i = 0; i < a.size(0); ++i) {
        step.twists.push_back({a[i][0].item<double>(), a[i][1].item<double>()});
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
  if (interface != "json" && interface != "twist") {
    throw_invalid_argument("expert interface must be \"json\" or \"twist\", got \"" + interface +
                           "\"");
  }
  const bool json = interface == "json";
  DriverFactory make = [json](std::uint64_t) -> Driver {
    return [json](const sim::nav::NavEnv& env, const Observation&) {
      DriverStep step;
      if (json) {
        const sim::NavCommand c = sim::nav::json_expert(env);
        step.command_text = sim::to_json(c);
        step.stop_command = c.is_stop();
      } else {
        const sim::Twist t = sim::nav::twist_expert(env);
        step.twists.push_back({t.v, t.omega});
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
  ClosedLoopResult res;
  res.config = config;
  res.interface = json ? "json" : "twist";

  sim::nav::NavConfig env_cfg;
  env_cfg.image_width = config.image_width;
  env_cfg.image_height = config.image_height;
  env_cfg.render_depth = render_depth;
  sim::nav::NavEnv env(env_cfg);

  // The plan: per target, episode j is seen or unseen, run once per paraphrase set.
  std::vector<EpisodePlan> plan;
  const std::uint64_t unseen_base = mix_seed(config.seed, 0x756E7365656EULL);  // "unseen"
  const auto n_targets = kRecorderTargets.size();
  for (std::size_t t = 0; t < config.targets.size(); ++t) {
    const std::string& target = config.targets[t];
    const auto rec = std::find(kRecorderTargets.begin(), kRecorderTargets.end(), target);
    const std::uint64_t rec_index = static_cast<std::uint64_t>(rec - kRecorderTargets.begin());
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

  const int frame_every = config.gif_frame_every > 0 ? config.gif_frame_every : json ? 1 : 5;
  constexpr int kMaxGifFramesPerEpisode = 150;
  int done = 0;
  for (const EpisodePlan& p : plan) {
    sim::TaskSpec task;
    task.target = p.target;
    task.action_interface =
        json ? sim::ActionInterface::kJsonCommand : sim::ActionInterface::kTwist;
    task.held_out_instructions = p.paraphrases == "held_out";
    task.max_steps = config.max_steps;
    Observation obs = env.reset(p.seed, task);
    const Driver drive = make_driver(p.seed);

    EpisodeResult e;
    e.target = p.target;
    e.instruction = env.task().instruction;
    e.paraphrases = p.paraphrases;
    e.layout = p.layout;
    e.room = env.room().name;
    e.seed = p.seed;
    const bool record = done < config.gif_episodes;
    int gif_frames = 0;
    auto maybe_frame = [&](const Observation& o, bool force) {
      if (!record || gif_frames >= kMaxGifFramesPerEpisode) return;
      if (!force && env.steps() % frame_every != 0) return;
      Image f = gif_frame(env, o);
      if (f.empty()) return;
      if (!res.gif_frames.empty() &&
          (f.width != res.gif_frames[0].width || f.height != res.gif_frames[0].height)) {
        return;
      }
      res.gif_frames.push_back(std::move(f));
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
    auto take_step = [&](const sim::Action& a, double v, double omega, const std::string& command) {
      StepTrace t;
      if (on_step) {
        t.episode = done;
        t.step = env.steps();
        t.pose = env.path().empty() ? sim::Pose2{} : env.path().back();
        t.goal = env.goal_view();
        t.v = v;
        t.omega = omega;
        t.command = command;
        if (json) {
          t.expert_command = sim::to_json(sim::nav::json_expert(env));
        } else {
          const sim::Twist x = sim::nav::twist_expert(env);
          t.expert_v = x.v;
          t.expert_omega = x.omega;
        }
      }
      sim::StepResult r = env.step(a);
      if (on_step) {
        t.collision = r.info.value("collision", false);
        on_step(t);
      }
      e.collisions += r.info.value("collision", false) ? 1 : 0;
      e.rejected += r.info.value("rejected", false) ? 1 : 0;
      env_done = r.done;
      env_success = r.info.value("success", false);
      e.truncated = r.info.value("truncated", false);
      obs = std::move(r.observation);
      maybe_frame(obs, env_done);
    };
    while (!env_done && !e.stopped) {
      const DriverStep next = drive(env, obs);
      if (json) {
        const std::string sent = sim::shorten_move(next.command_text, config.max_move_m);
        take_step(sim::Action::command(sent), 0.0, 0.0, sent);
        if (next.stop_command) e.stopped = true;
        continue;
      }
      if (next.twists.empty())
        throw Error(ErrorCategory::kInternal, "closed loop: the driver returned no twist rows");
      const std::size_t rows =
          config.replan_every > 0
              ? std::min<std::size_t>(static_cast<std::size_t>(config.replan_every),
                                      next.twists.size())
              : next.twists.size();
      if (config.blend != "none") {
        const double now = static_cast<double>(env.steps());
        runtime::Chunk chunk;
        chunk.sequence = ++chunk_sequence;
        chunk.start_s = now;
        chunk.dt_s = 1.0;
        for (const auto& row : next.twists) chunk.actions.push_back({row[0], row[1]});
        scheduler.offer(std::move(chunk), now);
      }
      for (std::size_t i = 0; i < rows && !env_done && !e.stopped; ++i) {
        double v = next.twists[i][0], w = next.twists[i][1];
        if (config.blend != "none") {
          // The middle of step t's interval: every chunk whose rows cover t contributes.
          const auto blended = scheduler.action_at(static_cast<double>(env.steps()) + 0.5);
          if (blended) {
            v = (*blended)[0];
            w = (*blended)[1];
          }
        }
        take_step(sim::Action::twist(v, w), v, w, "");
        const bool slow =
            std::abs(v) < config.stop_speed_mps && std::abs(w) < config.stop_yaw_rate_rps;
        still = slow ? still + 1 : 0;
        if (still >= config.stop_hold_steps) e.stopped = true;
      }
    }
    // The env ends an episode on its own (stricter) arrival test: the robot has stopped there.
    if (env_success) e.stopped = true;
    if (e.stopped) e.truncated = false;
    e.steps = env.steps();
    const Arrival arrival = check_arrival(env, config.arrival);
    e.final_distance_m = arrival.goal_distance_m;
    e.final_bearing_deg = arrival.goal_bearing_deg;
    e.success = e.stopped && arrival.at_goal;
    e.wrong_target = e.stopped && !arrival.at_goal && !arrival.other_target.empty();
    e.wrong_target_name = e.wrong_target ? arrival.other_target : "";
    res.episodes.push_back(e);
    ++done;
    if (on_episode) on_episode(done, static_cast<int>(plan.size()), res.episodes.back());
  }

  res.groups.push_back(aggregate(res.episodes, "all", "all"));
  const std::vector<std::string> sets = config.held_out
                                            ? std::vector<std::string>{"train", "held_out"}
                                            : std::vector<std::string>{"train"};
  const std::vector<std::string> layouts = config.layouts == "both"
                                               ? std::vector<std::string>{"seen", "unseen"}
                                               : std::vector<std::string>{config.layouts};
  if (sets.size() > 1) {
    for (const auto& s : sets) res.groups.push_back(aggregate(res.episodes, s, "all"));
  }
  if (layouts.size() > 1) {
    for (const auto& l : layouts) res.groups.push_back(aggregate(res.episodes, "all", l));
  }
  for (const auto& s : sets) {
    for (const auto& l : layouts) res.groups.push_back(aggregate(res.episodes, s, l));
  }
  // Layouts "both" with one episode per target has no unseen episodes: drop empty rows.
  std::erase_if(res.groups, [](const GroupStats& g) {
    return g.episodes == 0 && !(g.paraphrases == "all" && g.layout == "all");
  });
  return res;
}

}  // namespace vla::eval
