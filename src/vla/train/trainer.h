// Trainer: runs a TrainConfig's stages on a Policy and writes the run directory (checkpoint.h
// has the layout).
//
// Per optimizer step: grad_accum micro-batches of batch_size from the stage's BatchLoader
// (background threads), mean loss backward (Policy::loss for frames/episodes, text_loss for qa),
// global-norm clipping, AdamW with the stage's schedule, optional EMA. Validation loss every
// eval_every steps and at each stage end (fixed test samples, model in eval mode, a fixed noise
// seed; the training RNG is left untouched), a checkpoint every checkpoint_every steps and at the
// end. A stage starts by attaching its LoRA adapters (if any), setting requires_grad from its
// `trainable` patterns and building a fresh optimizer; frozen tensors are never written.
//
// Determinism: the same config and seed give the same weights, whatever else the process draws
// from libtorch's global generator (the run owns its generator: training_run.h); a run resumed
// from a checkpoint continues exactly as the uninterrupted run would (same batches, optimizer
// moments, RNG).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vla/nn/lora.h"
#include "vla/policy/policy.h"
#include "vla/train/metrics_log.h"
#include "vla/train/train_config.h"

namespace vla::train {

class ProcessGroup;  // process_group.h: this rank of a data-parallel run

struct TrainOptions {
  bool resume = false;                // continue from OUT/checkpoints/latest
  bool progress = true;               // progress bar and stage lines on stderr
  std::int64_t stop_after_step = -1;  // stop (with a checkpoint) after this global step
  std::function<void(const MetricsRecord&)> on_metrics;  // every logged / validation record
  // Data parallelism (docs/distributed.md): null = one process. Each rank trains batch_size
  // examples of every global batch, gradients are averaged over the ranks before clipping; rank
  // 0 alone writes the run directory (config.yaml, metrics.jsonl, checkpoints) and reports.
  std::shared_ptr<ProcessGroup> group;
  std::size_t bucket_bytes = std::size_t{25}
                             << 20;  // gradient all-reduce bucket cap (grad_buckets.h)
};

struct StageReport {
  std::string name;
  std::int64_t steps = 0;
  nn::ParameterReport parameters;  // at the stage start (Table 5.2: trainable / total)
  std::vector<std::string> lora_layers;
};

struct TrainSummary {
  std::int64_t steps = 0;  // global step reached
  double first_loss = MetricsRecord::kNone, last_loss = MetricsRecord::kNone;
  double last_val_loss = MetricsRecord::kNone;
  // Data parallel (rank 0): this run's time in optimizer steps and, of it, blocked in collectives
  // (gradient all-reduce waits after backward; the loss rides in the last bucket); comm_share is
  // their ratio; step_collectives the collectives those steps started.
  double step_seconds = 0, comm_seconds = 0;
  std::int64_t step_collectives = 0;
  double comm_share = MetricsRecord::kNone;
  std::filesystem::path checkpoint;  // the last one written
  std::vector<StageReport> stages;   // the stages started in this run
};

struct TrainingRun;  // training_run.h: the state of one run and its parts

class Trainer {
 public:
  // Validates the config, opens and splits every dataset (errors name the file). Nothing is
  // written until run().
  Trainer(TrainConfig config, std::filesystem::path out_dir, TrainOptions options = {});
  ~Trainer();
  TrainSummary run();
  // The policy being trained (after run(): the final weights — live, not EMA); null before run().
  std::shared_ptr<policy::Policy> policy() const;

 private:
  TrainConfig config_;
  TrainOptions options_;
  std::unique_ptr<TrainingRun> run_;
};

}  // namespace vla::train
