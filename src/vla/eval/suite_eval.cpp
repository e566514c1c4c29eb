#include "vla/eval/suite_eval.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/policy/heads/registry.h"
#include "vla/sim/env.h"
#include "vla/sim/registry.h"

namespace vla::eval {

const sim::World& SuiteEvalConfig::sim_world() const {
  try {
    return sim::find_world(world.empty() ? sim::world_names().front() : world);
  } catch (const Error& e) {
    throw_bad_config(std::string("suite.world: ") + e.what());
  }
}

void SuiteEvalConfig::validate() const {
  const sim::World& w = sim_world();
  const auto suites = w.suites();
  if (std::find(suites.begin(), suites.end(), suite) == suites.end()) {
    std::string known;
    for (const auto& s : suites) known += (known.empty() ? "" : ", ") + s;
    throw_bad_config("suite: the " + w.name() + " world has no suite '" + suite +
                     "' (it has: " + (known.empty() ? "none" : known) + ")");
  }
  if (episodes_per_template < 1) throw_bad_config("suite.episodes_per_template must be >= 1");
  try {
    w.check_optional_cameras(extra_cameras);
  } catch (const Error& e) {
    throw_bad_config(std::string("suite.extra_cameras: ") + e.what());
  }
  if (think_every < 1) throw_bad_config("suite.think_every must be >= 1 policy call");
  if (latent_every < 1) throw_bad_config("suite.latent_every must be >= 1 policy call");
  if (episodes_per_class < 0) throw_bad_config("suite.episodes_per_class must be >= 0");
  if (templates_per_category < 0) {
    throw_bad_config("suite.templates_per_category must be >= 0 (0 = all)");
  }
  if (max_steps < 0) throw_bad_config("suite.max_steps must be >= 0 (0 = world default)");
  if (replan_every < 0) throw_bad_config("suite.replan_every must be >= 0 (0 = whole chunk)");
  if (image_width < 8 || image_height < 8) {
    throw_bad_config("suite.image_width/image_height must be >= 8");
  }
  if (failure_gifs < 0 || gif_frame_every < 1 || gif_max_frames < 1) {
    throw_bad_config("suite.failure_gifs must be >= 0, gif_frame_every and gif_max_frames >= 1");
  }
}

CategoryResult overall_result(const std::vector<SuiteEpisodeResult>& episodes, int templates) {
  CategoryResult c;
  c.category = "all";
  c.templates = templates;
  double steps = 0;
  std::vector<std::string> names;
  std::map<std::string, std::pair<int, int>> reached;  // name -> (done, episodes)
  for (const auto& e : episodes) {
    ++c.episodes;
    c.successes += e.success ? 1 : 0;
    steps += e.steps;
    for (const sim::Subgoal& g : e.subgoals) {
      if (!reached.count(g.name)) names.push_back(g.name);
      auto& [done, of] = reached[g.name];
      done += g.done ? 1 : 0;
      ++of;
    }
  }
  for (const std::string& n : names) {
    c.subgoals.push_back(rate_result(n, reached[n].first, reached[n].second));
  }
  c.success_ci = wilson_interval(c.successes, c.episodes);
  c.mean_steps = c.episodes > 0 ? steps / c.episodes : 0.0;
  return c;
}

std::vector<CategoryResult> category_results(const std::vector<std::string>& categories,
                                             const std::vector<sim::SuiteTemplate>& templates,
                                             const std::vector<SuiteEpisodeResult>& episodes) {
  std::vector<CategoryResult> out;
  for (const std::string& name : categories) {
    std::vector<SuiteEpisodeResult> mine;
    std::copy_if(episodes.begin(), episodes.end(), std::back_inserter(mine),
                 [&](const SuiteEpisodeResult& e) { return e.category == name; });
    const int n = static_cast<int>(
        std::count_if(templates.begin(), templates.end(),
                      [&](const sim::SuiteTemplate& t) { return t.category == name; }));
    CategoryResult c = overall_result(mine, n);
    c.category = name;
    out.push_back(c);
  }
  return out;
}

RateResult rate_result(const std::string& group, int count, int episodes) {
  RateResult r;
  r.group = group;
  r.count = count;
  r.episodes = episodes;
  r.ci = wilson_interval(count, episodes);
  return r;
}

namespace {

// The q-quantile (0..1) of sorted values, by linear interpolation between closest ranks.
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

CueResult cue_result(const std::vector<std::string>& categories,
                     const std::vector<SuiteEpisodeResult>& episodes) {
  CueResult c;
  int pos = 0, pos_ok = 0, pos_fs = 0, neg = 0, neg_fs = 0;
  std::vector<double> reactions;
  for (const SuiteEpisodeResult& e : episodes) {
    if (e.positive()) {
      ++pos;
      pos_ok += e.success ? 1 : 0;
      pos_fs += e.false_start ? 1 : 0;
      if (e.reaction_s() >= 0) reactions.push_back(e.reaction_s());
    } else {
      ++neg;
      neg_fs += e.false_start ? 1 : 0;
    }
  }
  c.positive_success = rate_result("positives", pos_ok, pos);
  c.positive_false_starts = rate_result("positives", pos_fs, pos);
  c.negative_false_starts = rate_result("negatives", neg_fs, neg);
  for (const std::string& name : categories) {
    int n = 0, fs = 0;
    for (const SuiteEpisodeResult& e : episodes) {
      if (e.category != name) continue;
      ++n;
      fs += e.false_start ? 1 : 0;
    }
    c.false_starts.push_back(rate_result(name, fs, n));
  }
  std::sort(reactions.begin(), reactions.end());
  c.reactions = static_cast<int>(reactions.size());
  c.reaction_median_s = quantile(reactions, 0.5);
  c.reaction_p90_s = quantile(reactions, 0.9);
  c.reaction_max_s = reactions.empty() ? 0.0 : reactions.back();
  return c;
}

namespace {

// Largest |a_i - b_i| over the values both have.
double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// One GIF frame: every colour camera of the observation side by side (tabletop: overhead |
// front), in the world's camera order, so a failure shows what the policy saw.
Image side_by_side(const sim::World& world, const Observation& obs) {
  std::vector<const Image*> views;
  for (const sim::CameraFeature& c : world.features().cameras) {
    const auto it = obs.images.find(c.name);
    if (it != obs.images.end() && it->second.channels == 3 && !it->second.empty()) {
      views.push_back(&it->second);
    }
  }
  if (views.empty()) return {};
  const int h = views.front()->height;
  int w = 0;
  for (const Image* v : views) w += v->height == h ? v->width : 0;
  Image out(w, h, 3);
  int x0 = 0;
  for (const Image* v : views) {
    if (v->height != h) continue;
    for (int y = 0; y < h; ++y) std::copy(v->row(y), v->row(y) + v->width * 3, out.row(y) + x0 * 3);
    x0 += v->width;
  }
  return out;
}

struct EpisodeRun {
  SuiteEpisodeResult result;
  std::vector<Image> frames;
};

// DriverStep::readout_error: the auxiliary readout of the observation's cameras against the
// targets it carries after the policy's state (an extra pass of the vision encoder per call,
// paid only when both are there).
std::vector<double> readout_error(const policy::Policy& policy, const Observation& obs) {
  const policy::PolicyConfig& c = policy.config();
  if (c.aux_state_dims == 0 ||
      obs.state.size() != static_cast<std::size_t>(c.state_dim + c.aux_state_dims)) {
    return {};
  }
  torch::NoGradGuard no_grad;
  const policy::PolicyBatch batch = policy.make_batch({obs});
  const torch::Tensor estimate = policy.estimate_aux(batch);
  const torch::Tensor error =
      (estimate.to(torch::kDouble) - batch.aux_targets.to(torch::kDouble)).abs().flatten();
  return {error.data_ptr<double>(), error.data_ptr<double>() + error.numel()};
}

EpisodeRun run_episode(const sim::World& world, sim::Env& env, const sim::SuiteEpisode& plan,
                       const sim::SuiteTemplate& t, const DriverFactory& make_driver,
                       const SuiteEvalConfig& config, bool keep_frames, bool cued) {
  sim::TaskSpec task = plan.task;
  task.action_interface = world.features().actions.front().interface;
  task.max_steps = config.max_steps;
  Observation obs = env.reset(plan.seed, task);
  EpisodeRun run;
  SuiteEpisodeResult& e = run.result;
  e.category = plan.category;
  e.template_id = plan.template_id;
  e.instruction = env.task().instruction;
  e.seed = plan.seed;
  e.held_out = t.held_out;
  e.cue_s = cued ? plan.cue_s : -1.0;
  const std::vector<double> hold = world.hold_action(env);
  auto frame = [&](const Observation& o) {
    if (!keep_frames || static_cast<int>(run.frames.size()) >= config.gif_max_frames) return;
    Image f = side_by_side(world, o);
    if (!f.empty()) run.frames.push_back(std::move(f));
  };
  frame(obs);
  const Driver drive = make_driver(plan.seed);
  int readout_calls = 0;
  bool done = false;
  while (!done) {
    const DriverStep next = drive(env, obs);
    if (next.rows.empty()) {
      throw Error(ErrorCategory::kInternal, "suite: the driver returned no action rows");
    }
    if (e.thought.empty()) e.thought = next.thought;
    if (!next.readout_error.empty()) {
      e.readout_error.resize(next.readout_error.size(), 0.0);
      for (std::size_t d = 0; d < next.readout_error.size(); ++d) {
        e.readout_error[d] += next.readout_error[d];
      }
      ++readout_calls;
    }
    const std::size_t rows =
        config.replan_every > 0
            ? std::min(static_cast<std::size_t>(config.replan_every), next.rows.size())
            : next.rows.size();
    for (std::size_t i = 0; i < rows && !done; ++i) {
      const double sent_s = obs.time_s;
      const bool beyond_target = cued && e.first_motion_s < 0 &&
                                 max_difference(next.rows[i], hold) > kMotionActionTolerance;
      sim::StepResult r = env.step(sim::Action::vector(next.rows[i]));
      if (cued && e.first_motion_s < 0) {
        const bool too_fast = max_abs(world.motion(env).velocity) > kMotionSpeed;
        if (beyond_target || too_fast) {
          e.first_motion_s = sent_s;
          e.first_motion_rule = beyond_target ? "target" : "speed";
        }
      }
      e.rejected += r.rejected ? 1 : 0;
      e.truncated = r.truncated;
      done = r.done;
      obs = std::move(r.observation);
      if (done || env.steps() % config.gif_frame_every == 0) frame(obs);
    }
  }
  for (double& v : e.readout_error) v /= readout_calls;
  e.steps = env.steps();
  sim::Judgement judged = world.judge(env, {});
  e.success = judged.success;
  e.subgoals = std::move(judged.subgoals);
  e.false_start = e.first_motion_s >= 0 && (!e.positive() || e.first_motion_s < e.cue_s - 1e-9);
  return run;
}

// The suite cut to config.categories (all when empty), in the suite's report order.
sim::BenchmarkSuite only_categories(sim::BenchmarkSuite suite, const SuiteEvalConfig& config) {
  if (config.categories.empty()) return suite;
  std::string known;
  for (const auto& c : suite.categories) known += (known.empty() ? "" : ", ") + c;
  for (const auto& c : config.categories) {
    if (std::find(suite.categories.begin(), suite.categories.end(), c) == suite.categories.end()) {
      throw_bad_config("suite " + suite.name + " has no category '" + c + "' (it has: " + known +
                       ")");
    }
  }
  auto wanted = [&](const std::string& c) {
    return std::find(config.categories.begin(), config.categories.end(), c) !=
           config.categories.end();
  };
  suite.categories.erase(std::remove_if(suite.categories.begin(), suite.categories.end(),
                                        [&](const auto& c) { return !wanted(c); }),
                         suite.categories.end());
  suite.templates.erase(std::remove_if(suite.templates.begin(), suite.templates.end(),
                                       [&](const auto& t) { return !wanted(t.category); }),
                        suite.templates.end());
  suite.episodes.erase(std::remove_if(suite.episodes.begin(), suite.episodes.end(),
                                      [&](const auto& e) { return !wanted(e.category); }),
                       suite.episodes.end());
  return suite;
}

}  // namespace

SuiteResult run_suite_with(const DriverFactory& make_driver, const std::string& driver_name,
                           bool render, const SuiteEvalConfig& config,
                           const SuiteProgress& on_episode) {
  config.validate();
  const sim::World& world = config.sim_world();
  sim::SuiteRequest request;
  request.episodes_per_template = config.episodes_per_template;
  request.templates_per_category = config.templates_per_category;
  request.seed = config.seed;
  request.episodes_per_class = config.episodes_per_class;
  request.settings = config.env_settings;
  request.speech_bank = config.speech_bank;
  const sim::BenchmarkSuite suite = only_categories(world.suite(config.suite, request), config);

  SuiteResult res;
  res.config = config;
  res.config.world = world.name();
  res.world = world.name();
  res.suite = suite.name;
  res.description = suite.description;
  res.success_rule = world.success_rule({});
  res.driver = driver_name;
  res.interface = sim::to_string(world.features().actions.front().interface);
  res.templates = suite.templates;
  res.cued = suite.cued;
  res.notes = suite.notes;

  sim::EnvOptions options;
  options.image_width = config.image_width;
  options.image_height = config.image_height;
  options.render = render;
  options.settings = config.env_settings;
  options.speech_bank = config.speech_bank;
  options.extra_cameras = config.extra_cameras;
  const std::unique_ptr<sim::Env> env = world.make_env(options);
  sim::EnvOptions with_images = options;
  with_images.render = true;
  std::unique_ptr<sim::Env> gif_env;  // made at the first failure of a run without images
  const int total = static_cast<int>(suite.episodes.size());
  for (std::size_t i = 0; i < suite.episodes.size(); ++i) {
    const sim::SuiteEpisode& plan = suite.episodes[i];
    const auto t =
        std::find_if(suite.templates.begin(), suite.templates.end(),
                     [&](const sim::SuiteTemplate& x) { return x.id == plan.template_id; });
    if (t == suite.templates.end()) {
      throw Error(ErrorCategory::kInternal,
                  "suite: episode of unknown template " + plan.template_id);
    }
    const bool want_gif = static_cast<int>(res.failures.size()) < config.failure_gifs;
    EpisodeRun run =
        run_episode(world, *env, plan, *t, make_driver, config, render && want_gif, suite.cued);
    if (!render && want_gif && !run.result.success) {
      // A run without images (the expert) replays its failure once more with cameras: env and
      // driver are deterministic in the seed, so it is the same episode.
      if (!gif_env) gif_env = world.make_env(with_images);
      run.frames =
          run_episode(world, *gif_env, plan, *t, make_driver, config, true, suite.cued).frames;
    }
    if (want_gif && !run.result.success && !run.frames.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "%03zu_", i);
      std::string file = name + plan.template_id + ".gif";
      std::replace_if(
          file.begin(), file.end(), [](char c) { return c == '/' || c == '#'; }, '_');
      run.result.gif = file;
      res.failures.push_back({res.episodes.size(), std::move(run.frames)});
    }
    res.episodes.push_back(std::move(run.result));
    if (on_episode) on_episode(static_cast<int>(i) + 1, total, res.episodes.back());
  }
  res.categories = category_results(suite.categories, suite.templates, res.episodes);
  res.overall = overall_result(res.episodes, static_cast<int>(suite.templates.size()));
  if (res.cued) res.cue = cue_result(suite.categories, res.episodes);
  return res;
}

SuiteResult run_suite_policy(const policy::Policy& policy, const SuiteEvalConfig& config,
                             const SuiteProgress& on_episode) {
  config.validate();
  if (policy.model()->is_training()) {
    throw_invalid_argument("suite evaluation needs the policy in eval mode (model()->eval())");
  }
  const sim::World& world = config.sim_world();
  const sim::ActionSpace& space = world.features().actions.front();
  if (policy::describe_head(policy.config().head).emits_commands ||
      policy.config().action_dim != space.dim()) {
    throw_invalid_argument("suite evaluation in the " + world.name() + " world needs " +
                           sim::to_string(space.interface) + " actions (action_dim " +
                           std::to_string(space.dim()) + "); this policy has head \"" +
                           policy.config().head + "\" with action_dim " +
                           std::to_string(policy.config().action_dim));
  }
  const std::uint64_t sample_seed = config.seed;
  policy::ThinkingOptions thinking;
  thinking.enabled = config.think;
  thinking.every = config.think_every;
  thinking.latent_every = config.latent_every;
  policy.new_episode(0, thinking);  // refused before any episode runs
  DriverFactory make = [&policy, sample_seed, thinking](std::uint64_t episode_seed) -> Driver {
    auto state = std::make_shared<policy::EpisodeState>(
        policy.new_episode(mix_seed(sample_seed ^ episode_seed, 1), thinking));
    return [&policy, state](const sim::Env&, const Observation& obs) {
      const policy::PolicyOutput out = policy.act(obs, *state);
      const torch::Tensor a = out.chunk.actions.to(torch::kDouble).contiguous();
      const auto* p = a.data_ptr<double>();
      DriverStep step;
      step.thought = out.thought;
      step.readout_error = readout_error(policy, obs);
      for (std::int64_t i = 0; i < a.size(0); ++i) {
        step.rows.emplace_back(p + i * a.size(1), p + (i + 1) * a.size(1));
      }
      return step;
    };
  };
  // The optional cameras the policy reads (tabletop: a wrist view) are rendered for it.
  SuiteEvalConfig with_cameras = config;
  for (const sim::CameraFeature& c : world.features().cameras) {
    const auto& wanted = policy.config().cameras;
    auto& extra = with_cameras.extra_cameras;
    if (c.optional && std::find(wanted.begin(), wanted.end(), c.name) != wanted.end() &&
        std::find(extra.begin(), extra.end(), c.name) == extra.end()) {
      extra.push_back(c.name);
    }
  }
  return run_suite_with(make, policy.config().head, /*render=*/true, with_cameras, on_episode);
}

SuiteResult run_suite_expert(const SuiteEvalConfig& config, const SuiteProgress& on_episode) {
  config.validate();
  const sim::World& world = config.sim_world();
  const sim::ActionInterface interface = world.features().actions.front().interface;
  world.make_expert(interface);  // throws now, naming the interface, when the world has none
  DriverFactory make = [&world, interface](std::uint64_t) -> Driver {
    std::shared_ptr<sim::Expert> expert = world.make_expert(interface);
    return [expert](const sim::Env& env, const Observation&) {
      DriverStep step;
      step.rows.push_back(expert->next(env).values);
      return step;
    };
  };
  // The expert reads privileged state: no images (failures are replayed with them for GIFs).
  return run_suite_with(make, "expert", /*render=*/false, config, on_episode);
}

SuiteResult run_suite_gated_expert(const CueGate& heard, const std::string& driver_name,
                                   const SuiteEvalConfig& config, const SuiteProgress& on_episode) {
  config.validate();
  const sim::World& world = config.sim_world();
  const sim::ActionInterface interface = world.features().actions.front().interface;
  world.make_uncued_expert(interface);  // throws now when the world has none
  DriverFactory make = [&world, interface, heard](std::uint64_t) -> Driver {
    struct Gate {
      std::shared_ptr<sim::Expert> expert;
      std::vector<double> hold;
      bool heard = false;
    };
    auto gate = std::make_shared<Gate>();
    gate->expert = world.make_uncued_expert(interface);
    return [&world, gate, heard](const sim::Env& env, const Observation& obs) {
      if (gate->hold.empty()) gate->hold = world.hold_action(env);
      gate->heard = gate->heard || heard(obs);
      DriverStep step;
      step.rows.push_back(gate->heard ? gate->expert->next(env).values : gate->hold);
      return step;
    };
  };
  // Gates read the microphone and the expert privileged state: no images needed.
  return run_suite_with(make, driver_name, /*render=*/false, config, on_episode);
}

}  // namespace vla::eval
