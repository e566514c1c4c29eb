// TrainingRun::validation_loss and validate_and_log (see training_run.h): the mean loss over the
// first data.val_batches batches of each test half, in eval mode, with noise from a generator of
// its own (a fixed seed): the run's generator is not touched. Data-parallel runs: every rank
// computes the whole validation (see validate_and_log), rank 0 records it.
#include <cmath>

#include "vla/core/rng.h"
#include "vla/core/rng_torch.h"
#include "vla/train/training_run.h"

namespace vla::train {

double TrainingRun::validation_loss(std::int64_t stage_index) {
  const auto& mix = sources[static_cast<std::size_t>(stage_index)];
  // The global micro-batch: N ranks of batch_size validate as one process of N · batch_size.
  const auto batch = static_cast<std::size_t>(
      stages[static_cast<std::size_t>(stage_index)].batch_size * world_size());
  if (config.data.val_batches == 0) return MetricsRecord::kNone;
  torch::NoGradGuard no_grad;
  at::Generator noise = make_torch_generator(mix_seed(config.seed, kValStream));
  policy->model()->eval();
  double sum = 0;
  int count = 0;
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
    }
  }
  policy->model()->train();
  return count > 0 ? sum / count : MetricsRecord::kNone;
}

void TrainingRun::validate_and_log() {
  MetricsRecord r;
  r.step = state.step;
  r.stage = stage().name;
  // Every rank computes the same loss (the same samples and noise), so none waits on rank 0 for
  // the length of a validation pass inside a collective; rank 0 alone records it.
  r.val_loss = validation_loss(state.stage);
  if (!std::isfinite(r.val_loss) || !lead()) return;
  metrics->append(r);
  if (options.on_metrics) options.on_metrics(r);
  summary.last_val_loss = r.val_loss;
  if (bar) bar->set_field("val", r.val_loss);
}

}  // namespace vla::train
