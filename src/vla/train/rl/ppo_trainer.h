// train_ppo: PPO on any sim::RlTask (the loco world's LMO controller, the tests' point mass).
// Each iteration collects steps_per_env steps of every environment, computes GAE, runs the
// clipped-surrogate update and merges the rollout into the observation statistics; the
// curriculum's phase is applied through RlTask::set_phase as the step count passes each entry.
//
// The run directory OUT receives:
//   config.yaml          the effective `ppo:` section (defaults included)
//   metrics.jsonl        one line per iteration (ppo_metrics.h lists the keys)
//   reward.png           mean episode return against environment steps
//   checkpoints/         resumable state (ppo_checkpoint.h), every checkpoint_every iterations
//   actor.safetensors    the policy, torch-free (actor_export.h), at each checkpoint and the end
// Torch-free header; torch and OpenBLAS run with config.threads threads while it trains (the
// previous counts are restored after, compute_threads.h).
// docs/rl.md has the how-to.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "vla/sim/rl_task.h"
#include "vla/train/rl/ppo_config.h"

namespace vla::train::rl {

struct PpoRunOptions {
  // Continue from OUT's latest checkpoint (none there: a fresh start, said on stderr). Without
  // it a directory that already holds a checkpoint is refused, so a run is never overwritten.
  bool resume = false;
  // Asked after every iteration; true writes a checkpoint and ends the run (resumable). Exact
  // continuation needs the stop to fall on a checkpoint_every boundary (PpoConfig::exact_resume).
  std::function<bool()> stop_requested;
};

struct TrainResult {
  std::int64_t iterations = 0;     // done, over all sessions of the run
  std::int64_t steps = 0;          // environment steps done
  double mean_episode_return = 0;  // the logged window at the end (NaN: no episode finished)
  double mean_episode_length = 0;
  double wall_s = 0;  // this call
  bool resumed = false;
  bool stopped = false;  // stop_requested ended it before the budget
  std::filesystem::path actor;
};

TrainResult train_ppo(sim::RlTask& task, const PpoConfig& config, const std::string& out_dir,
                      const PpoRunOptions& options);
TrainResult train_ppo(sim::RlTask& task, const PpoConfig& config, const std::string& out_dir,
                      bool resume);

}  // namespace vla::train::rl
