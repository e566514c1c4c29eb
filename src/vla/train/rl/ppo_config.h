// PpoConfig: every setting of the PPO trainer (train/rl/), bound from the `ppo:` section of a
// YAML recipe with vla::config (visit() lists each field once; an unknown key is refused naming
// it, e.g. "ppo.lrr"). docs/rl.md describes each key. Torch-free, so the CLI can read a recipe
// without pulling in torch.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace vla::train::rl {

// One curriculum entry: from environment step `start_step` on, the task runs `phase`
// (RlTask::set_phase, 1-based).
struct PhaseStart {
  int phase = 1;
  std::int64_t start_step = 0;
  template <class V>
  void visit(V& v) {
    v("phase", phase);
    v("start_step", start_step);
  }
};

struct PpoConfig {
  // Budget and rollout shape. One iteration collects steps_per_env steps of every environment
  // (T × N transitions), then updates; the run does ceil(total_steps / (T × N)) iterations
  // (0 = none: only the untrained actor is exported).
  std::int64_t total_steps = 10'000'000;
  int steps_per_env = 24;

  // Discounting and advantages.
  double gamma = 0.99;
  double lam = 0.95;
  bool normalize_advantages = true;  // per minibatch: zero mean, unit variance

  // The update.
  int epochs = 5;
  int minibatches = 4;  // per epoch; the T × N transitions are shuffled and split
  double clip_ratio = 0.2;
  bool clip_value_loss = true;  // value moves at most clip_ratio from the rollout's estimate
  double value_loss_coef = 1.0;
  double entropy_coef = 0.005;
  double max_grad_norm = 1.0;            // 0 = no clipping
  double lr = 1e-3;                      // Adam; the starting value when lr_schedule is "adaptive"
  std::string lr_schedule = "adaptive";  // "adaptive" (KL-driven) or "fixed"
  double desired_kl = 0.01;              // adaptive: lr ÷1.5 above 2×, ×1.5 below ½× this KL
  double lr_min = 1e-5, lr_max = 1e-2;   // adaptive: the learning rate stays inside these

  // The networks: MLPs with ELU between layers, a Gaussian actor with a learnable,
  // state-independent log standard deviation.
  std::vector<int> actor_hidden = {256, 128};
  std::vector<int> critic_hidden = {256, 128};
  double init_noise_std = 1.0;
  double obs_clip = 5.0;  // normalised observations are clamped to ±obs_clip

  // Curriculum: the phase whose start_step is the largest one ≤ the current step; empty = the
  // task's phase 1 throughout.
  std::vector<PhaseStart> curriculum;

  // Bookkeeping.
  std::uint64_t seed = 0;
  int threads = 1;            // torch intra-op threads (small MLPs run best on one)
  int checkpoint_every = 50;  // iterations; the last iteration always writes one
  int keep_checkpoints = 2;   // older checkpoint files are removed
  int episode_window = 100;   // logged return and length: means over the last N episodes
  // true: the environments restart (a fresh reset) at every checkpoint, so a resumed run sees
  // what the uninterrupted run saw and continues bit for bit (the task's own state cannot be
  // saved); false: they run on, and a resumed run starts them afresh.
  bool exact_resume = true;
  bool progress = true;  // progress bar on stderr

  template <class V>
  void visit(V& v) {
    v("total_steps", total_steps);
    v("steps_per_env", steps_per_env);
    v("gamma", gamma);
    v("lam", lam);
    v("normalize_advantages", normalize_advantages);
    v("epochs", epochs);
    v("minibatches", minibatches);
    v("clip_ratio", clip_ratio);
    v("clip_value_loss", clip_value_loss);
    v("value_loss_coef", value_loss_coef);
    v("entropy_coef", entropy_coef);
    v("max_grad_norm", max_grad_norm);
    v("lr", lr);
    v("lr_schedule", lr_schedule);
    v("desired_kl", desired_kl);
    v("lr_min", lr_min);
    v("lr_max", lr_max);
    v("actor_hidden", actor_hidden);
    v("critic_hidden", critic_hidden);
    v("init_noise_std", init_noise_std);
    v("obs_clip", obs_clip);
    v("curriculum", curriculum);
    v("seed", seed);
    v("threads", threads);
    v("checkpoint_every", checkpoint_every);
    v("keep_checkpoints", keep_checkpoints);
    v("episode_window", episode_window);
    v("exact_resume", exact_resume);
    v("progress", progress);
  }
  // Throws vla::Error (kBadConfig) naming the key ("ppo.gamma must be in (0, 1]").
  void validate() const;
  bool adaptive_lr() const { return lr_schedule == "adaptive"; }
  // The curriculum phase at environment step `step` (1 without a curriculum).
  int phase_at(std::int64_t step) const;
};

// The `ppo:` section of a parsed recipe (absent or empty: the defaults); other top-level keys
// are the caller's (the task, the world). `source` names the file in error messages.
PpoConfig ppo_config_from_yaml(const YAML::Node& root, const std::string& source);
// A recipe file (with `base:` chains) and `--set ppo.lr=3e-4` style overrides.
PpoConfig load_ppo_config(const std::filesystem::path& path,
                          const std::vector<std::string>& overrides = {});

}  // namespace vla::train::rl
