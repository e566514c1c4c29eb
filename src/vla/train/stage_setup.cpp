// TrainingRun::begin_stage and make_loader (see training_run.h): a stage starts by attaching its
// LoRA adapters (if any), setting requires_grad from its `trainable` patterns and building a
// fresh optimizer (and EMA); a stage resumed mid-way takes all of these from the checkpoint.
#include <cstdio>
#include <set>

#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/core/rng.h"
#include "vla/core/rng_torch.h"
#include "vla/train/param_patterns.h"
#include "vla/train/training_run.h"

namespace vla::train {
namespace {

std::string format_number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

AdamW::Named named_params(policy::Policy& policy) {
  AdamW::Named out;
  for (const auto& p : policy.model()->named_parameters(true)) out.emplace_back(p.key(), p.value());
  return out;
}

// A fresh stage's trainable parameter names, in model order: its LoRA adapters (attached here,
// recorded in `report`) and what its `trainable` patterns select.
std::vector<std::string> start_stage_parameters(policy::Policy& policy, const StageConfig& stage,
                                                std::int64_t stage_index, std::uint64_t seed,
                                                StageReport& report) {
  const std::string key = "stages[" + std::to_string(stage_index) + "]";
  std::set<std::string> adapter;
  if (stage.lora.enabled()) {
    report.lora_layers = policy.enable_lora(stage.lora, mix_seed(seed, kLoraStream + stage_index));
    for (const auto& [n, p] : named_params(policy)) {
      if (p.requires_grad()) adapter.insert(n);
    }
  }
  if (stage.language_lora.enabled()) {
    const std::vector<std::string> layers = policy.enable_language_lora(
        stage.language_lora, mix_seed(seed, kLoraStream + 0x100 + stage_index));
    report.lora_layers.insert(report.lora_layers.end(), layers.begin(), layers.end());
    for (const auto& [n, p] : named_params(policy)) {
      if (p.requires_grad()) adapter.insert(n);
    }
  }
  std::vector<std::string> all;
  for (const auto& [n, p] : named_params(policy)) all.push_back(n);
  std::vector<std::string> selected;
  const bool adapters = stage.lora.enabled() || stage.language_lora.enabled();
  if (!adapters || !stage.trainable.empty()) {
    selected = select_names(all, stage.trainable, key + ".trainable");
  }
  std::set<std::string> chosen(selected.begin(), selected.end());
  chosen.insert(adapter.begin(), adapter.end());
  std::vector<std::string> names;
  for (const auto& n : all) {
    if (chosen.count(n)) names.push_back(n);
  }
  return names;
}

}  // namespace

void TrainingRun::begin_stage() {
  const std::int64_t si = state.stage;
  const StageConfig& s = stage();
  state.stage_name = s.name;
  StageReport report;
  report.name = s.name;
  report.steps = s.steps;
  const std::vector<std::string> names =
      resume.mid_stage ? state.trainable
                       : start_stage_parameters(*policy, s, si, config.seed, report);
  const std::set<std::string> chosen(names.begin(), names.end());
  trainable.clear();
  for (auto& [n, p] : named_params(*policy)) {
    const bool train = chosen.count(n) > 0;
    p.set_requires_grad(train);
    p.mutable_grad() = torch::Tensor();
    if (train) trainable.emplace_back(n, p);
  }
  if (trainable.size() != chosen.size()) {
    throw_bad_file("--resume: the checkpoint's trainable parameters do not match the model");
  }
  if (trainable.empty())
    throw_bad_config("stages[" + std::to_string(si) + "]: no trainable parameters");
  sync_stage_start();
  const auto& betas = config.optim.betas;
  optimizer = std::make_unique<AdamW>(
      trainable, AdamW::Options{betas[0], betas[1], config.optim.eps, config.optim.weight_decay});
  ema.clear();
  if (config.ema.enabled) {
    for (const auto& [n, p] : trainable) ema.push_back(p.detach().clone());
  }
  if (resume.mid_stage) {
    const std::string source = "resume checkpoint trainer_state.safetensors";
    optimizer->load_state(resume.tensors, state.optimizer_steps, source);
    if (config.ema.enabled) {
      for (std::size_t i = 0; i < trainable.size(); ++i) {
        auto it = resume.ema_at_resume.find(trainable[i].first);
        if (it == resume.ema_at_resume.end()) {
          throw_bad_file(source + ": 'live/" + trainable[i].first +
                         "' is missing (was the run started with ema.enabled: false?)");
        }
        ema[i] = it->second;
      }
    }
    auto rng = resume.tensors.find(rng_key(rank()));
    if (rng == resume.tensors.end())
      throw_bad_file(source + ": '" + rng_key(rank()) + "' is missing");
    set_rng_state(rng->second);
    resume.mid_stage = false;
  } else {
    state.stage_step = 0;
    state.cursor = 0;
    generator = make_torch_generator(noise_seed(si));
  }
  report.parameters = policy->parameters();
  say("stage " + std::to_string(si + 1) + "/" + std::to_string(stages.size()) + " '" + s.name +
      "': " + std::to_string(s.steps) + " steps, " + report.parameters.to_string() +
      (report.lora_layers.empty()
           ? std::string()
           : ", LoRA on " + std::to_string(report.lora_layers.size()) + " layers"));
  if (world_size() > 1 && lead()) {  // logged even with --quiet: it changes what a step means
    const std::int64_t global = s.batch_size * s.grad_accum * world_size();
    log::info("{}", "data parallel: " + std::to_string(global) +
                        " examples per optimizer step = batch_size " +
                        std::to_string(s.batch_size) + " per rank × grad_accum " +
                        std::to_string(s.grad_accum) + " × " + std::to_string(world_size()) +
                        " ranks; lr " + format_number(s.lr) + " (" + s.schedule.kind +
                        " schedule over " + std::to_string(s.steps) +
                        " optimizer steps, not scaled with the ranks)");
  }
  summary.stages.push_back(report);
}

std::unique_ptr<BatchLoader> TrainingRun::make_loader() const {
  const std::int64_t si = state.stage;
  const StageConfig& s = stage();
  const auto& mix = sources[static_cast<std::size_t>(si)];
  BatchLoader::Sources train_sources;
  std::vector<double> weights;
  for (std::size_t i = 0; i < mix.size(); ++i) {
    train_sources.push_back(mix[i].train);
    weights.push_back(s.data[i].weight);
  }
  BatchLoader::Options lo;
  lo.batch_size = s.batch_size;
  lo.shard_rank = rank();
  lo.shard_count = world_size();
  lo.workers = config.data.workers;
  lo.queue_depth = config.data.queue_depth;
  lo.seed = mix_seed(config.seed, kLoaderStream + static_cast<std::uint64_t>(si));
  lo.augment = config.data.augment;
  return std::make_unique<BatchLoader>(train_sources, weights, lo, state.cursor);
}

}  // namespace vla::train
