#include "vla/train/train_config.h"

#include <cmath>

#include "vla/core/config.h"
#include "vla/core/error.h"

namespace vla::train {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw_bad_config(message);
}

bool is_one_of(const std::string& value, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    if (value == n) return true;
  }
  return false;
}

void validate_source(const DataSourceConfig& s, const std::string& key) {
  require(
      is_one_of(s.kind, {"frames", "episodes", "qa", "motion", "annotations", "thought", "stills"}),
      key + ".kind must be frames, episodes, qa, motion, annotations, thought or stills (got '" +
          s.kind + "')");
  require(!s.path.empty(), key + ".path is empty: give the dataset directory");
  require(s.weight > 0 && std::isfinite(s.weight), key + ".weight must be > 0");
}

void validate_schedule(const ScheduleConfig& s, const std::string& key, bool allow_inherit) {
  require(is_one_of(s.kind, {"cosine", "linear", "constant"}) || (allow_inherit && s.kind.empty()),
          key + ".kind must be cosine, linear or constant (got '" + s.kind + "')");
  require(s.warmup_steps >= 0, key + ".warmup_steps must be >= 0");
  require(s.min_lr_ratio >= 0 && s.min_lr_ratio <= 1, key + ".min_lr_ratio must be in [0, 1]");
}

}  // namespace

void OptimConfig::validate() const {
  require(lr > 0 && std::isfinite(lr), "optim.lr must be > 0");
  require(weight_decay >= 0, "optim.weight_decay must be >= 0");
  require(betas.size() == 2 && betas[0] >= 0 && betas[0] < 1 && betas[1] >= 0 && betas[1] < 1,
          "optim.betas must be two numbers in [0, 1), e.g. [0.9, 0.999]");
  require(eps > 0, "optim.eps must be > 0");
  require(clip_grad_norm >= 0, "optim.clip_grad_norm must be >= 0 (0 = off)");
}

void EmaConfig::validate() const {
  require(decay > 0 && decay < 1, "ema.decay must be in (0, 1)");
}

void TokenizerConfig::validate() const {
  require(!path.empty() || vocab_size >= 300,
          "tokenizer.vocab_size must be >= 300 (256 bytes + specials + merges)");
}

void TrainConfig::validate() const {
  validate_schedule(schedule, "schedule", false);
  require(batch_size >= 1, "batch_size must be >= 1");
  require(grad_accum >= 1, "grad_accum must be >= 1");
  require(eval_every >= 0, "eval_every must be >= 0");
  require(checkpoint_every >= 0, "checkpoint_every must be >= 0");
  require(log_every >= 1, "log_every must be >= 1");
  require(keep_checkpoints >= 1, "keep_checkpoints must be >= 1");
  require(threads >= 1, "threads must be >= 1");
  require(transfer.from.empty() || init.empty(),
          "transfer and init exclude each other (init already brings every weight)");
  require(transfer.from.empty() || !transfer.modules.empty(),
          "transfer.modules is empty: name what to copy, e.g. [vision]");
  if (stages.empty()) {
    require(steps >= 1, "steps must be >= 1");
    require(!data.path.empty(), "data.path is empty: give the dataset directory (or stages)");
    validate_source({data.kind, data.path, 1.0}, "data");
  }
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const auto& s = stages[i];
    const std::string key = "stages[" + std::to_string(i) + "]";
    require(s.steps >= 1, key + ".steps must be >= 1");
    require(s.lr >= 0, key + ".lr must be >= 0 (0 = optim.lr)");
    require(s.batch_size >= 0, key + ".batch_size must be >= 0 (0 = batch_size)");
    require(s.grad_accum >= 0, key + ".grad_accum must be >= 0 (0 = grad_accum)");
    validate_schedule(s.schedule, key + ".schedule", true);
    if (s.lora.rank > 0) s.lora.validate();
    if (s.language_lora.rank > 0) s.language_lora.validate();
    if (s.data.empty()) {
      require(!data.path.empty(), key + ".data is empty and data.path is not set");
    }
    for (std::size_t j = 0; j < s.data.size(); ++j) {
      validate_source(s.data[j], key + ".data[" + std::to_string(j) + "]");
    }
  }
  for (const StageConfig& s : resolved_stages()) {  // the implicit stage's data.kind included
    for (const DataSourceConfig& d : s.data) {
      require(d.kind != "stills" || policy.aux_state_dims > 0,
              "stage '" + s.name + "' trains on stills (" + d.path +
                  "), which train the auxiliary-target readout alone; set "
                  "policy.aux_state_dims to the number of targets they carry");
    }
  }
  policy.validate();
}

std::vector<StageConfig> TrainConfig::resolved_stages() const {
  std::vector<StageConfig> out = stages;
  if (out.empty()) {
    StageConfig s;
    s.name = "train";
    s.steps = steps;
    out.push_back(s);
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    auto& s = out[i];
    if (s.name.empty()) s.name = "stage" + std::to_string(i + 1);
    if (s.data.empty()) s.data.push_back({data.kind, data.path, 1.0});
    if (s.lr == 0) s.lr = optim.lr;
    if (s.schedule.kind.empty()) s.schedule = schedule;
    if (s.batch_size == 0) s.batch_size = batch_size;
    if (s.grad_accum == 0) s.grad_accum = grad_accum;
  }
  return out;
}

std::int64_t TrainConfig::total_steps() const {
  std::int64_t n = 0;
  for (const auto& s : resolved_stages()) n += s.steps;
  return n;
}

TrainConfig load_train_config(const std::string& path, const std::vector<std::string>& overrides) {
  return config::load<TrainConfig>(path, overrides);
}

}  // namespace vla::train
