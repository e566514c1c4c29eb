#include "vla/train/rl/ppo_trainer.h"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "vla/core/config.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/progress.h"
#include "vla/core/rng.h"
#include "vla/train/rl/actor_export.h"
#include "vla/train/rl/compute_threads.h"
#include "vla/train/rl/ppo_metrics.h"
#include "vla/train/rl/ppo_state.h"
#include "vla/train/rl/ppo_update.h"
#include "vla/train/rl/rollout.h"

namespace vla::train::rl {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

void check_task(const sim::RlTask& task, const PpoConfig& c) {
  const sim::RlSpec& spec = task.spec();
  if (spec.observation_dim <= 0 || spec.action_dim <= 0 || task.num_envs() <= 0) {
    throw_invalid_argument("train_ppo: the task has observation_dim " +
                           std::to_string(spec.observation_dim) + ", action_dim " +
                           std::to_string(spec.action_dim) + " and " +
                           std::to_string(task.num_envs()) + " environments; all must be > 0");
  }
  for (std::size_t i = 0; i < c.curriculum.size(); ++i) {
    if (c.curriculum[i].phase > spec.phases) {
      throw_bad_config("ppo.curriculum[" + std::to_string(i) + "].phase is " +
                       std::to_string(c.curriculum[i].phase) + " but the task has " +
                       std::to_string(spec.phases) + " phase(s)");
    }
  }
}

// One call of train_ppo: the state, the task and the files, iteration by iteration.
class PpoLoop {
 public:
  PpoLoop(sim::RlTask& task, const PpoConfig& c, fs::path out, const PpoRunOptions& options)
      : task_(task),
        c_(c),
        out_(std::move(out)),
        options_(options),
        state_(task.spec(), task.num_envs(), c),
        collector_(task, c.steps_per_env),
        per_iteration_(static_cast<std::int64_t>(c.steps_per_env) * task.num_envs()),
        total_iterations_((c.total_steps + per_iteration_ - 1) / per_iteration_) {}

  TrainResult run();

 private:
  bool prepare();  // true when resuming
  void begin_iteration(std::int64_t iteration, bool first);
  IterationRecord iterate();
  void save_checkpoint();
  void finish_files();

  sim::RlTask& task_;
  const PpoConfig& c_;
  fs::path out_;
  PpoRunOptions options_;
  PpoState state_;
  RolloutCollector collector_;
  std::int64_t per_iteration_, total_iterations_;
  std::unique_ptr<PpoMetricsLog> log_;
  std::vector<float> observations_;
  std::int64_t saved_iteration_ = -1;
};

bool PpoLoop::prepare() {
  std::optional<PpoCheckpoint> checkpoint;
  if (options_.resume) {
    checkpoint = read_latest_ppo_checkpoint(out_);
    if (!checkpoint && c_.progress) {
      std::fprintf(stderr, "no PPO checkpoint in %s: fresh start\n", out_.string().c_str());
    }
  } else if (fs::exists(out_ / "checkpoints" / "latest")) {
    throw_invalid_argument(out_.string() +
                           " already holds a PPO run; resume it or choose another directory");
  }
  fs::create_directories(out_);
  YAML::Node root(YAML::NodeType::Map);
  root["ppo"] = config::to_yaml(c_);
  YAML::Emitter emitter;
  emitter << root;
  write_file_atomic(out_ / "config.yaml", std::string(emitter.c_str()) + "\n");
  if (checkpoint) {
    state_.restore(*checkpoint);
    saved_iteration_ = checkpoint->progress.iteration;
  }
  log_ = std::make_unique<PpoMetricsLog>(out_ / "metrics.jsonl",
                                         checkpoint ? checkpoint->progress.iteration : -1);
  return checkpoint.has_value();
}

// The curriculum's phase, then a reset where one is due: at the first iteration of this call
// (the environments' state is unknown) and, for exact resume, at every checkpoint boundary.
void PpoLoop::begin_iteration(std::int64_t iteration, bool first) {
  const int phase = c_.phase_at(state_.progress.step);
  if (first || phase != state_.progress.phase) {
    task_.set_phase(phase);
    state_.progress.phase = phase;
  }
  if (first || (c_.exact_resume && iteration % c_.checkpoint_every == 0)) {
    observations_ = task_.reset(mix_seed(c_.seed, static_cast<std::uint64_t>(iteration)));
    state_.episodes.restart_episodes();
  }
}

IterationRecord PpoLoop::iterate() {
  const Clock::time_point start = Clock::now();
  Rollout rollout = collector_.collect(state_.model, state_.normalizer, observations_,
                                       state_.generator, state_.episodes);
  const Clock::time_point collected = Clock::now();
  const GaeOutput gae = compute_gae(rollout.gae, c_.gamma, c_.lam);
  const UpdateStats u = ppo_update(state_.model, state_.optimizer, rollout, gae, c_,
                                   state_.progress.lr, state_.generator);
  state_.normalizer.update(rollout.raw_obs);
  const Clock::time_point learned = Clock::now();

  state_.progress.iteration += 1;
  state_.progress.step += per_iteration_;
  IterationRecord r;
  r.iteration = state_.progress.iteration;
  r.step = state_.progress.step;
  r.phase = state_.progress.phase;
  r.episodes = state_.episodes.finished();
  r.episode_return = state_.episodes.mean_return();
  r.episode_length = state_.episodes.mean_length();
  r.policy_loss = u.policy_loss;
  r.value_loss = u.value_loss;
  r.entropy = u.entropy;
  r.kl = u.kl;
  r.clip_fraction = u.clip_fraction;
  r.grad_norm = u.grad_norm;
  r.lr = state_.progress.lr;
  r.action_std = state_.model->log_std().detach().exp().mean().item<double>();
  r.collect_s = seconds_between(start, collected);
  r.learn_s = seconds_between(collected, learned);
  r.steps_per_s = static_cast<double>(per_iteration_) / seconds_between(start, learned);
  r.terms = std::move(rollout.terms);
  return r;
}

void PpoLoop::save_checkpoint() {
  const safetensors::NamedTensors tensors = state_.checkpoint_tensors();
  write_ppo_checkpoint(out_, state_.progress, tensors, c_.keep_checkpoints);
  saved_iteration_ = state_.progress.iteration;
  finish_files();
}

void PpoLoop::finish_files() {
  export_actor(out_ / "actor.safetensors", state_.model, state_.normalizer);
  log_->write_reward_plot(out_ / "reward.png");
}

TrainResult PpoLoop::run() {
  const Clock::time_point start = Clock::now();
  TrainResult result;
  result.resumed = prepare();
  const std::int64_t first = state_.progress.iteration;
  ProgressBar::Options bar_options;
  bar_options.unit = "it";
  std::unique_ptr<ProgressBar> bar;
  if (c_.progress)
    bar = std::make_unique<ProgressBar>("ppo", total_iterations_ - first, bar_options);
  for (std::int64_t it = first; it < total_iterations_; ++it) {
    begin_iteration(it, it == first);
    const IterationRecord record = iterate();
    log_->append(record);
    if (bar) {
      if (std::isfinite(record.episode_return)) bar->set_field("return", record.episode_return);
      bar->set_field("kl", record.kl);
      bar->set_field("steps/s", record.steps_per_s);
      bar->advance();
    }
    result.stopped = options_.stop_requested && options_.stop_requested();
    const bool last = it + 1 == total_iterations_;
    if ((it + 1) % c_.checkpoint_every == 0 || last || result.stopped) save_checkpoint();
    if (result.stopped) break;
  }
  if (bar) bar->finish();
  if (saved_iteration_ != state_.progress.iteration || !fs::exists(out_ / "actor.safetensors")) {
    finish_files();  // a run of no iterations still exports its (untrained) actor
  }
  result.iterations = state_.progress.iteration;
  result.steps = state_.progress.step;
  result.mean_episode_return = state_.episodes.mean_return();
  result.mean_episode_length = state_.episodes.mean_length();
  result.actor = out_ / "actor.safetensors";
  result.wall_s = seconds_between(start, Clock::now());
  return result;
}

}  // namespace

TrainResult train_ppo(sim::RlTask& task, const PpoConfig& config, const std::string& out_dir,
                      const PpoRunOptions& options) {
  config.validate();
  check_task(task, config);
  const ComputeThreadsScope threads(config.threads);
  PpoLoop loop(task, config, out_dir, options);
  return loop.run();
}

TrainResult train_ppo(sim::RlTask& task, const PpoConfig& config, const std::string& out_dir,
                      bool resume) {
  PpoRunOptions options;
  options.resume = resume;
  return train_ppo(task, config, out_dir, options);
}

}  // namespace vla::train::rl
