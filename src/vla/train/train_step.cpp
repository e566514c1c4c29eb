// TrainingRun::train_step, log_step and batch_loss (see training_run.h).
#include <cmath>

#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/train/lr_schedule.h"
#include "vla/train/process_group.h"
#include "vla/train/training_run.h"

namespace vla::train {

torch::Tensor TrainingRun::batch_loss(const LoaderBatch& b, std::size_t source_index,
                                      const std::vector<SplitSources>& mix,
                                      at::Generator& noise) const {
  std::vector<Observation> obs;
  std::vector<std::string> texts;
  std::vector<torch::Tensor> actions;
  for (const auto& e : b.examples) {
    obs.push_back(e.observation);
    texts.push_back(e.text);
    if (!e.actions.empty()) {
      actions.push_back(torch::tensor(e.actions).view({spec.chunk_size, spec.action_dim}));
    }
  }
  const std::string& kind = mix[source_index].train->kind();
  if (kind == "qa" || kind == "motion" || kind == "annotations") {  // text targets: the LM's loss
    return policy->text_loss(policy->make_text_batch(obs, texts), noise);
  }
  if (kind == "stills") {  // the localisation readout alone (no action target)
    const policy::PolicyBatch batch = policy->make_batch(obs);
    if (!batch.aux_targets.defined()) {
      throw_bad_config("data: the stills in '" + mix[source_index].train->path() +
                       "' carry no auxiliary targets after the state (record them with the "
                       "world's privileged state, e.g. --setting privileged_state=1)");
    }
    return policy->aux_loss(policy->camera_tokens(batch), batch.aux_targets);
  }
  policy::PolicyBatch batch =
      spec.continuous ? policy->make_batch(obs, actions) : policy->make_batch(obs, {}, texts);
  audio_frames.fill(*policy, batch);  // a frozen audio encoder runs once per distinct clip
  return policy->loss(batch, noise);
}

StepResult TrainingRun::train_step(BatchLoader& loader) {
  const auto started = std::chrono::steady_clock::now();
  const auto waited_before = options.group ? options.group->waited() : std::chrono::nanoseconds(0);
  const std::int64_t issued_before = options.group ? options.group->collectives() : 0;
  const StageConfig& s = stage();
  const auto& mix = sources[static_cast<std::size_t>(state.stage)];
  StepResult out;
  out.lr = learning_rate(s.schedule, s.lr, state.stage_step, s.steps);
  optimizer->zero_grad();
  double loss_sum = 0;
  for (std::int64_t a = 0; a < s.grad_accum; ++a) {
    const LoaderBatch b = loader.next();
    torch::Tensor loss = batch_loss(b, b.source, mix, generator);
    if (!std::isfinite(loss.item<double>())) {
      throw_invalid_argument("training diverged at step " + std::to_string(state.step + 1) +
                             " (loss " + std::to_string(loss.item<double>()) +
                             "); lower optim.lr or raise optim.clip_grad_norm");
    }
    const double value = loss.item<double>();
    if (buckets && a + 1 == s.grad_accum) {  // reduce during the last backward, the loss with it
      buckets->arm((loss_sum + value) / static_cast<double>(s.grad_accum));
    }
    (loss / static_cast<double>(s.grad_accum)).backward();
    loss_sum += value;
  }
  std::optional<double> global_loss;  // the ranks' mean, where it rode with the gradients
  if (buckets) {
    global_loss = buckets->finish();  // every gradient is now the mean over the ranks
    if (lead() && state.stage_step == 0) {
      log::info("data parallel: {} of {} gradient buckets launched during backward",
                buckets->launched_during_backward(), buckets->bucket_count());
    }
  }
  out.grad_norm = clip_grad_norm(trainable, config.optim.clip_grad_norm);
  optimizer->step(out.lr);
  if (!ema.empty()) {
    torch::NoGradGuard g;
    const double n = static_cast<double>(optimizer->steps());
    const double d = std::min(config.ema.decay, (1.0 + n) / (10.0 + n));
    for (std::size_t i = 0; i < ema.size(); ++i) {
      ema[i].mul_(d).add_(trainable[i].second.detach(), 1.0 - d);
    }
  }
  ++state.step;
  ++state.stage_step;
  state.cursor = loader.cursor();
  out.loss = loss_sum / static_cast<double>(s.grad_accum);
  if (options.group) {
    // The global batch's loss.
    out.loss = global_loss ? *global_loss : options.group->mean(out.loss);
    const double step_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const double comm_s =
        std::chrono::duration<double>(options.group->waited() - waited_before).count();
    window.step_s += step_s;
    window.comm_s += comm_s;
    summary.step_seconds += step_s;
    summary.comm_seconds += comm_s;
    summary.step_collectives += options.group->collectives() - issued_before;
    ++timed_steps;
  }
  window.loss_sum += out.loss;
  ++window.steps;
  if (bar) {
    bar->set_field("loss", out.loss);
    bar->advance();
  }
  return out;
}

void TrainingRun::log_step(const StepResult& step, bool force) {
  if ((state.step % config.log_every != 0 && !force) || !lead()) return;
  const StageConfig& s = stage();
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - window.start).count();
  MetricsRecord r;
  r.step = state.step;
  r.stage = s.name;
  r.loss = window.loss_sum / static_cast<double>(window.steps);
  r.lr = step.lr;
  r.grad_norm = step.grad_norm;
  r.examples_per_s =
      secs > 0
          ? static_cast<double>(window.steps * s.batch_size * s.grad_accum * world_size()) / secs
          : MetricsRecord::kNone;
  if (window.step_s > 0) r.comm_share = window.comm_s / window.step_s;
  metrics->append(r);
  if (options.on_metrics) options.on_metrics(r);
  if (!std::isfinite(summary.first_loss)) summary.first_loss = r.loss;
  summary.last_loss = r.loss;
  if (bar && std::isfinite(r.examples_per_s)) bar->set_field("ex/s", r.examples_per_s);
  if (bar && std::isfinite(r.comm_share)) bar->set_field("comm%", 100 * r.comm_share);
  window = LossWindow{};
}

}  // namespace vla::train
