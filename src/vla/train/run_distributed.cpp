// TrainingRun: its data-parallel parts (see training_run.h, docs/distributed.md). With no
// process group they reduce to the single-process behaviour: rank 0 of 1, no collectives.
#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/core/rng.h"
#include "vla/train/process_group.h"
#include "vla/train/training_run.h"

namespace vla::train {

int TrainingRun::rank() const {
  return options.group ? options.group->rank() : 0;
}

int TrainingRun::world_size() const {
  return options.group ? options.group->size() : 1;
}

std::string TrainingRun::rng_key(int r) const {
  return r == 0 ? "rng/torch" : "rng/torch/rank" + std::to_string(r);
}

std::uint64_t TrainingRun::noise_seed(std::int64_t stage_index) const {
  const std::uint64_t seed =
      mix_seed(config.seed, kStageStream + static_cast<std::uint64_t>(stage_index));
  // Rank 0 keeps the single-process stream; the others draw noise of their own, since the same
  // noise on every slice of a global batch would correlate the ranks' samples.
  return rank() == 0 ? seed : mix_seed(seed, static_cast<std::uint64_t>(rank()));
}

void TrainingRun::check_same_start() {
  if (!options.group) return;
  // Each rank reads OUT itself on --resume: one that finds no checkpoint (OUT not shared across
  // hosts) would start afresh with other optimizer moments and cursor than rank 0.
  const torch::Tensor mine = torch::tensor(
      {resuming ? std::int64_t{1} : std::int64_t{0}, state.step, state.stage, state.cursor},
      torch::kInt64);
  const std::vector<torch::Tensor> all = options.group->allgather(mine);
  for (int r = 1; r < world_size(); ++r) {
    if (torch::equal(all[static_cast<std::size_t>(r)], all[0])) continue;
    auto where = [](const torch::Tensor& t) {
      const auto v = t.accessor<std::int64_t, 1>();
      return v[0] != 0 ? "resumes at step " + std::to_string(v[1]) : std::string("starts afresh");
    };
    throw_bad_config("data parallel: rank " + std::to_string(r) + " " +
                     where(all[static_cast<std::size_t>(r)]) + " but rank 0 " + where(all[0]) +
                     " from " + out_dir.string() +
                     ": every rank must see the same run directory (a shared filesystem, or "
                     "OUT/checkpoints copied to every host before --resume)");
  }
}

void TrainingRun::sync_stage_start() {
  buckets.reset();
  if (!options.group) return;
  // Every rank built the same weights from the same seeds; broadcasting rank 0's anyway makes
  // that a guarantee (as DDP does) rather than a property of every initialiser and loader.
  std::vector<torch::Tensor> params;
  for (const auto& p : policy->model()->parameters(true)) params.push_back(p.detach());
  std::vector<torch::Tensor> flat{torch::cat([&] {
    std::vector<torch::Tensor> v;
    for (const auto& p : params) v.push_back(p.reshape({-1}).to(torch::kFloat32));
    return v;
  }())};
  options.group->broadcast(flat, 0);
  torch::NoGradGuard no_grad;
  std::int64_t offset = 0;
  for (auto& p : params) {
    p.copy_(flat[0].narrow(0, offset, p.numel()).view_as(p));
    offset += p.numel();
  }
  buckets = std::make_unique<GradientBuckets>(trainable, *options.group, options.bucket_bytes);
  if (lead())
    log::info("data parallel: gradients all-reduced in {} bucket(s)", buckets->bucket_count());
}

void TrainingRun::report_comm_share() {
  if (!options.group || summary.step_seconds <= 0) return;
  summary.comm_share = summary.comm_seconds / summary.step_seconds;
  if (!lead()) return;
  const double steps = static_cast<double>(std::max<std::int64_t>(1, timed_steps));
  const double delay_ms =
      std::chrono::duration<double, std::milli>(options.group->injected_delay()).count();
  // Logged even with --quiet, like the global batch: what a data-parallel run costs.
  log::info(
      "data parallel: communication share {:.3f}: rank 0 spent {:.1f} of {:.1f} ms per optimizer "
      "step blocked in {:.1f} collective(s) per step ({} steps, VLA_DIST_DELAY_MS {:g})",
      summary.comm_share, 1e3 * summary.comm_seconds / steps, 1e3 * summary.step_seconds / steps,
      static_cast<double>(summary.step_collectives) / steps, timed_steps, delay_ms);
}

safetensors::NamedTensors TrainingRun::gathered_rng_states() {
  safetensors::NamedTensors out;
  if (!options.group) {
    out.emplace_back(rng_key(0), rng_state());
    return out;
  }
  const std::vector<torch::Tensor> all = options.group->allgather(rng_state());
  for (int r = 0; r < world_size(); ++r) out.emplace_back(rng_key(r), all[r]);
  return out;
}

}  // namespace vla::train
