// TrainingRun: its checkpoints, written and read back for --resume (see training_run.h; the
// directory layout is checkpoint.h's).
#include <mutex>

#include "vla/core/error.h"
#include "vla/train/training_run.h"

namespace vla::train {
namespace fs = std::filesystem;

torch::Tensor TrainingRun::rng_state() {
  std::lock_guard<std::mutex> lock(generator.mutex());
  return generator.get_state().clone();
}

void TrainingRun::set_rng_state(const torch::Tensor& rng) {
  std::lock_guard<std::mutex> lock(generator.mutex());
  generator.set_state(rng);
}

void TrainingRun::write_checkpoint() {
  safetensors::NamedTensors rng = gathered_rng_states();  // every rank takes part
  if (!lead()) return;  // the other ranks' state is rank 0's (same weights, moments, cursor)
  safetensors::NamedTensors tensors = optimizer->state();
  for (auto& t : rng) tensors.push_back(std::move(t));
  const bool with_ema = config.ema.enabled && !ema.empty();
  if (with_ema) {
    for (const auto& [name, p] : trainable) tensors.emplace_back("live/" + name, p.detach());
  }
  state.optimizer_steps = optimizer->steps();
  state.world_size = world_size();
  state.trainable.clear();
  for (const auto& [name, p] : trainable) state.trainable.push_back(name);
  auto save_policy = [&](const fs::path& dir) {
    if (with_ema) {  // the exported weights are the EMA ones; the live ones ride in the state
      torch::NoGradGuard g;
      std::vector<torch::Tensor> live;
      for (std::size_t i = 0; i < trainable.size(); ++i) {
        live.push_back(trainable[i].second.detach().clone());
        trainable[i].second.detach().copy_(ema[i]);
      }
      policy->save(dir);
      for (std::size_t i = 0; i < trainable.size(); ++i) {
        trainable[i].second.detach().copy_(live[i]);
      }
    } else {
      policy->save(dir);
    }
    metrics->write_plots(dir);
  };
  summary.checkpoint =
      train::write_checkpoint(out_dir, save_policy, state, tensors, config.keep_checkpoints);
  metrics->write_plots(out_dir);
}

void TrainingRun::resume_from_checkpoint() {
  const fs::path dir = latest_checkpoint(out_dir);
  auto loaded = read_trainer_state(dir);
  state = loaded.state;
  resume.tensors = std::move(loaded.tensors);
  if (state.stage >= static_cast<std::int64_t>(stages.size()) ||
      stages[state.stage].name != state.stage_name) {
    throw_bad_config("--resume: " + dir.string() + " was written in stage '" + state.stage_name +
                     "', which this config's stages do not have at index " +
                     std::to_string(state.stage));
  }
  if (state.world_size != world_size()) {
    throw_bad_config("--resume: " + dir.string() + " was written by a run of " +
                     std::to_string(state.world_size) + " rank(s); resume it with WORLD_SIZE=" +
                     std::to_string(state.world_size) + " (now " + std::to_string(world_size()) +
                     "): the global batch and each rank's noise stream depend on it");
  }
  policy = policy::Policy::load_for_training(dir);
  // With EMA the policy files hold the EMA weights and the live ones ride in the state.
  torch::NoGradGuard g;
  for (auto& p : policy->model()->named_parameters(true)) {
    auto it = resume.tensors.find("live/" + p.key());
    if (it == resume.tensors.end()) continue;
    resume.ema_at_resume[p.key()] = p.value().detach().clone();
    p.value().detach().copy_(it->second);
  }
  const std::int64_t steps = stages[state.stage].steps;
  resume.mid_stage = state.stage_step > 0 && state.stage_step < steps;
  if (state.stage_step >= steps) {
    ++state.stage;  // the checkpoint closed its stage: start the next one
    state.stage_step = 0;
    state.cursor = 0;
  }
  say("resuming from " + dir.string() + " at step " + std::to_string(state.step));
}

}  // namespace vla::train
