// TrainingRun: the state of one Trainer::run() and its parts, each defined in the file named for
// it (internal to vla_train; trainer.h is the public interface):
//   run_preparation.cpp  the run directory, the starting policy (resume / init / fresh), metrics
//   run_checkpoints.cpp  writing a checkpoint and reading one back for --resume
//   stage_setup.cpp      a stage's trainable set, optimizer, EMA and batch loader
//   train_step.cpp       one optimizer step over grad_accum micro-batches, its metrics line
//   validation.cpp       the validation loss (fixed samples, fixed noise)
// Randomness: the run owns its torch generator (`generator`, reseeded from the run's seed at each
// stage start); the losses draw their noise from it and a checkpoint saves its state, so a resumed
// run continues exactly and nothing else the process draws (libtorch's global generator) changes
// a run. Weights are initialised from explicit seeds (Policy::create, enable_lora).
// Data parallelism (options.group): every rank holds the whole run; rank r > 0 draws its noise
// from a generator of its own seed stream, and a checkpoint (written by rank 0) keeps every
// rank's generator state ("rng/torch", "rng/torch/rank<r>"). Collectives: the stage-start weight
// broadcast, the gradient buckets, the loss mean per step and the RNG gather per checkpoint.
#pragma once

#include <ATen/core/Generator.h>
#include <torch/torch.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vla/core/progress.h"
#include "vla/policy/policy.h"
#include "vla/train/adamw.h"
#include "vla/train/audio_frame_cache.h"
#include "vla/train/batch_loader.h"
#include "vla/train/checkpoint.h"
#include "vla/train/example_source.h"
#include "vla/train/grad_buckets.h"
#include "vla/train/metrics_log.h"
#include "vla/train/train_config.h"
#include "vla/train/trainer.h"

namespace vla::train {

// The seed streams of one run (mix_seed(seed, stream)).
inline constexpr std::uint64_t kStageStream = 100, kLoaderStream = 200, kLoraStream = 300,
                               kValStream = 400;

// What a resume checkpoint hands to the stage it resumes in.
struct ResumePoint {
  std::map<std::string, torch::Tensor> tensors;        // trainer_state.safetensors
  std::map<std::string, torch::Tensor> ema_at_resume;  // the EMA weights the policy files held
  bool mid_stage = false;  // resumed inside a stage: its optimizer state is restored
};

// One optimizer step's figures.
struct StepResult {
  double loss = 0;  // mean over the micro-batches
  double lr = 0;
  double grad_norm = 0;
};

// One validation pass's figures (TrainingRun::validate).
struct ValidationResult {
  double loss = MetricsRecord::kNone;
  std::vector<double> aux_error;  // per auxiliary target, in its units; empty = none
};

// Training losses averaged over the steps since the last metrics line; with a process group also
// rank 0's time in train_step and, of it, blocked in collectives (the comm share).
struct LossWindow {
  double loss_sum = 0;
  std::int64_t steps = 0;
  double step_s = 0, comm_s = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
};

struct TrainingRun {
  TrainingRun(const TrainConfig& config, std::filesystem::path out_dir,
              const TrainOptions& options);

  // run_preparation.cpp: refuses a fresh run over an existing one, writes config.yaml, builds
  // the starting policy (resumed, init or fresh) in training mode and opens metrics.jsonl.
  void prepare();
  // run_checkpoints.cpp
  void resume_from_checkpoint();  // policy, state and `resume` from OUT/checkpoints/latest
  void write_checkpoint();        // state, optimizer, RNG, EMA/live weights and the policy
  torch::Tensor rng_state();      // of `generator` (its mutex is taken)
  void set_rng_state(const torch::Tensor& state);
  // stage_setup.cpp: the current stage (state.stage) ready to step, and its loader.
  void begin_stage();
  std::unique_ptr<BatchLoader> make_loader() const;
  // train_step.cpp
  StepResult train_step(BatchLoader& loader);
  void log_step(const StepResult& step, bool force);  // every log_every steps, or when forced
  torch::Tensor batch_loss(const LoaderBatch& batch, std::size_t source_index,
                           const std::vector<SplitSources>& mix, at::Generator& noise) const;
  // validation.cpp
  // One pass over the stage's validation batches: the mean loss (kNone when data.val_batches is
  // 0) and, per auxiliary target, the readout's mean absolute error in the targets' units over
  // the batches that carry them (empty without aux_state_dims or such batches).
  ValidationResult validate(std::int64_t stage_index);
  void validate_and_log();  // for the current stage

  // run_distributed.cpp: the data-parallel parts (one process: rank 0 of 1, no collectives).
  void check_same_start();  // every rank resumes from the same step (or none does)
  void sync_stage_start();  // rank 0's weights to every rank; the gradient buckets
  std::uint64_t noise_seed(std::int64_t stage_index) const;  // this rank's, for a fresh stage
  safetensors::NamedTensors gathered_rng_states();           // every rank's generator (collective)
  void report_comm_share();  // the run's comm share into `summary`, logged by rank 0

  void say(const std::string& line) const;  // rank 0 only
  int rank() const;
  int world_size() const;
  bool lead() const { return rank() == 0; }  // the rank that writes and reports
  std::string rng_key(int rank) const;       // this rank's generator in trainer_state
  const StageConfig& stage() const { return stages[static_cast<std::size_t>(state.stage)]; }

  const TrainConfig& config;
  const std::filesystem::path out_dir;
  const TrainOptions& options;
  std::vector<StageConfig> stages;
  // Per stage, per data-mix entry: the split dataset.
  std::vector<std::vector<SplitSources>> sources;
  SampleSpec spec;
  std::shared_ptr<policy::Policy> policy;
  bool resuming = false;
  ResumePoint resume;
  at::Generator generator;  // the training noise (rng_state() is what checkpoints keep)

  // Current stage.
  std::unique_ptr<AdamW> optimizer;
  AdamW::Named trainable;
  std::unique_ptr<GradientBuckets> buckets;  // data-parallel runs only
  std::vector<torch::Tensor> ema;            // shadows of `trainable` (ema.enabled)
  std::unique_ptr<MetricsLog> metrics;
  TrainerState state;

  // The frozen audio encoder's frames per clip (batch_loss is const: the cache is not state).
  mutable AudioFrameCache audio_frames;

  TrainSummary summary;
  std::int64_t timed_steps = 0;    // the optimizer steps summary.step_seconds covers
  std::optional<ProgressBar> bar;  // counts this run's steps, so the rate and ETA are honest
  LossWindow window;
};

}  // namespace vla::train
