// TrainingRun::validation_loss and validate_and_log (see training_run.h): the mean loss over the
// first data.val_batches batches of each test half, in eval mode, with noise from a generator of
// its own (a fixed seed): the run's generator is not touched. With policy.aux_state_dims also the
// auxiliary readout's mean absolute error per target in the targets' own units (metres for the
// tabletop's positions) over the same batches: does the encoder localise on held-out scenes?
// Data-parallel runs: every rank computes the whole validation (see validate_and_log), rank 0
// records it.
#include <cmath>

#include "vla/core/rng.h"
#include "vla/core/rng_torch.h"
#include "vla/train/training_run.h"

namespace vla::train {

namespace {

// The auxiliary readout's summed absolute error per target over one validation batch, in the
// targets' units; undefined when the batch carries no targets (QA, motion, … sources).
torch::Tensor aux_abs_error(const policy::Policy& policy, const LoaderBatch& b,
                            std::int64_t& count) {
  std::vector<Observation> obs;
  for (const auto& e : b.examples) obs.push_back(e.observation);
  const policy::PolicyBatch batch = policy.make_batch(obs);
  if (!batch.aux_targets.defined()) return {};
  const torch::Tensor predicted = policy.estimate_aux(batch);
  count += batch.aux_targets.size(0);
  return (predicted.to(torch::kDouble) - batch.aux_targets.to(torch::kDouble)).abs().sum(0);
}

}  // namespace

ValidationResult TrainingRun::validate(std::int64_t stage_index) {
  ValidationResult out;
  if (config.data.val_batches == 0) return out;
  const auto& mix = sources[static_cast<std::size_t>(stage_index)];
  // The global micro-batch: N ranks of batch_size validate as one process of N · batch_size.
  const auto batch = static_cast<std::size_t>(
      stages[static_cast<std::size_t>(stage_index)].batch_size * world_size());
  const std::int64_t dims = config.policy.aux_state_dims;
  const bool aux = dims > 0 && !config.policy.cameras.empty();
  torch::NoGradGuard no_grad;
  at::Generator noise = make_torch_generator(mix_seed(config.seed, kValStream));
  policy->model()->eval();
  double sum = 0;
  int count = 0;
  torch::Tensor aux_sum = torch::zeros({dims}, torch::kDouble);
  std::int64_t aux_count = 0;
  for (std::size_t s = 0; s < mix.size(); ++s) {
    const auto& test = *mix[s].test;
    const std::size_t limit = std::min<std::size_t>(
        test.size(), static_cast<std::size_t>(config.data.val_batches) * batch);
    for (std::size_t start = 0; start < limit; start += batch) {
      LoaderBatch b;
      for (std::size_t i = start; i < std::min(limit, start + batch); ++i) {
        b.examples.push_back(test.get(i));
      }
      sum += batch_loss(b, s, mix, noise).item<double>();
      ++count;
      if (!aux) continue;
      const torch::Tensor e = aux_abs_error(*policy, b, aux_count);
      if (e.defined()) aux_sum += e;
    }
  }
  policy->model()->train();
  if (count > 0) out.loss = sum / count;
  if (aux_count > 0) {
    aux_sum /= static_cast<double>(aux_count);
    out.aux_error.assign(aux_sum.data_ptr<double>(), aux_sum.data_ptr<double>() + dims);
  }
  return out;
}

void TrainingRun::validate_and_log() {
  MetricsRecord r;
  r.step = state.step;
  r.stage = stage().name;
  // Every rank computes the same loss (the same samples and noise), so none waits on rank 0 for
  // the length of a validation pass inside a collective; rank 0 alone records it.
  ValidationResult v = validate(state.stage);
  r.val_loss = v.loss;
  r.val_aux_error = std::move(v.aux_error);
  if (!std::isfinite(r.val_loss) || !lead()) return;
  metrics->append(r);
  if (options.on_metrics) options.on_metrics(r);
  summary.last_val_loss = r.val_loss;
  if (bar) bar->set_field("val", r.val_loss);
}

}  // namespace vla::train
