// TrainingRun: construction (datasets opened and split) and prepare() (see training_run.h).
#include <cstdio>
#include <map>

#include "vla/core/config.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/rng.h"
#include "vla/core/rng_torch.h"
#include "vla/policy/heads/registry.h"
#include "vla/train/initial_policy.h"
#include "vla/train/training_run.h"
#include "vla/train/transfer_weights.h"

namespace vla::train {
namespace fs = std::filesystem;

TrainingRun::TrainingRun(const TrainConfig& config_in, fs::path out_dir_in,
                         const TrainOptions& options_in)
    : config(config_in),
      out_dir(std::move(out_dir_in)),
      options(options_in),
      generator(make_torch_generator(mix_seed(config.seed, kStageStream))) {
  config.validate();
  stages = config.resolved_stages();
  const auto& pc = config.policy;
  spec.cameras = pc.cameras;
  spec.continuous = !policy::describe_head(pc.head).emits_commands;
  spec.chunk_size = pc.chunk_size;
  spec.action_dim = pc.action_dim;
  spec.chunk_pad = config.data.chunk_pad;
  spec.audio_window_s = pc.use_audio ? pc.audio_window_s : 0.0;
  // One open per distinct (kind, path): stages that share a dataset share its split.
  std::map<std::pair<std::string, std::string>, SplitSources> opened;
  for (const auto& stage : stages) {
    std::vector<SplitSources> mix;
    for (const auto& src : stage.data) {
      const auto key = std::make_pair(src.kind, src.path);
      if (opened.count(key) == 0) opened[key] = open_source(src, config.data, spec);
      mix.push_back(opened[key]);
    }
    sources.push_back(std::move(mix));
  }
}

void TrainingRun::say(const std::string& line) const {
  if (options.progress && lead()) std::fprintf(stderr, "%s\n", line.c_str());
}

void TrainingRun::prepare() {
  resuming = options.resume && has_checkpoint(out_dir);
  if (options.resume && !resuming) say("no checkpoint in " + out_dir.string() + ": fresh start");
  if (!options.resume && has_checkpoint(out_dir)) {
    throw_invalid_argument(out_dir.string() +
                           " already holds a training run; pass --resume to continue it or "
                           "choose another --out");
  }
  if (lead()) {  // the other ranks of a data-parallel run write nothing
    fs::create_directories(out_dir);
    write_file_atomic(out_dir / "config.yaml", config::dump(config));
  }

  if (resuming) {
    resume_from_checkpoint();
  } else if (!config.init.empty()) {
    policy = load_init_policy(config.init, config.policy);
    say("starting from the weights of " + config.init);
  } else {
    policy = create_fresh_policy(config, sources, spec);
    if (!config.transfer.from.empty()) {
      const std::size_t n = transfer_weights(*policy, config.transfer);
      say("copied " + std::to_string(n) + " tensors from " + config.transfer.from);
    }
  }
  policy->model()->train();
  check_same_start();
  if (lead()) {
    metrics = std::make_unique<MetricsLog>(out_dir / "metrics.jsonl",
                                           resuming ? state.step : std::int64_t{-1});
  }
}

}  // namespace vla::train
