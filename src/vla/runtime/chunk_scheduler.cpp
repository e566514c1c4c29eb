#include "vla/runtime/chunk_scheduler.h"

#include <algorithm>
#include <cmath>

#include "vla/core/error.h"

namespace vla::runtime {

void SchedulerConfig::validate() const {
  if (blend != "ensemble" && blend != "crossfade" && blend != "none") {
    throw_bad_config("scheduler.blend must be \"ensemble\", \"crossfade\" or \"none\", got \"" +
                     blend + "\"");
  }
  if (!(ensemble_m >= 0) || !std::isfinite(ensemble_m)) {
    throw_bad_config("scheduler.ensemble_m must be a finite number >= 0");
  }
  if (!(crossfade_s >= 0) || !std::isfinite(crossfade_s)) {
    throw_bad_config("scheduler.crossfade_s must be a finite number of seconds >= 0");
  }
  if (max_chunks < 1 || max_chunks > 1024)
    throw_bad_config("scheduler.max_chunks must be in [1, 1024]");
}

ChunkScheduler::ChunkScheduler(SchedulerConfig config) : config_(std::move(config)) {
  config_.validate();
}

std::optional<std::size_t> ChunkScheduler::row_at(const Chunk& chunk, double t) {
  // A hair of slack so a tick landing exactly on a row boundary is not lost to rounding.
  const double index = std::floor((t - chunk.start_s) / chunk.dt_s + 1e-9);
  if (index < 0 || index >= static_cast<double>(chunk.actions.size())) return std::nullopt;
  return static_cast<std::size_t>(index);
}

OfferResult ChunkScheduler::offer(Chunk chunk, double now_s) {
  if (have_sequence_ && chunk.sequence <= current_sequence_) {
    ++discarded_;
    return OfferResult::kDiscardedOld;
  }
  if (chunk.actions.empty() || !(chunk.dt_s > 0) || !std::isfinite(chunk.start_s)) {
    return OfferResult::kRejectedShape;
  }
  const std::size_t d = chunk.actions[0].size();
  if (d == 0 || (dim_ != 0 && d != dim_)) return OfferResult::kRejectedShape;
  for (const auto& row : chunk.actions) {
    if (row.size() != d) return OfferResult::kRejectedShape;
  }
  dim_ = d;
  current_sequence_ = chunk.sequence;
  have_sequence_ = true;
  ++accepted_;
  chunks_.push_back(Stored{std::move(chunk), now_s});
  while (chunks_.size() > static_cast<std::size_t>(config_.max_chunks)) chunks_.pop_front();
  return OfferResult::kAccepted;
}

void ChunkScheduler::prune(double t) {
  // Finished chunks can never cover a later t; the newest stays for remaining_s() and status.
  while (chunks_.size() > 1 && chunks_.front().chunk.end_s() <= t) chunks_.pop_front();
}

std::optional<std::vector<double>> ChunkScheduler::action_at(double t) {
  prune(t);
  std::vector<const Stored*> covering;  // oldest first
  for (const Stored& s : chunks_) {
    if (row_at(s.chunk, t)) covering.push_back(&s);
  }
  if (covering.empty()) return std::nullopt;
  auto row = [&](const Stored* s) -> const std::vector<double>& {
    return s->chunk.actions[*row_at(s->chunk, t)];
  };
  if (config_.blend == "ensemble") {
    std::vector<double> sum(dim_, 0.0);
    double total = 0.0;
    for (std::size_t i = 0; i < covering.size(); ++i) {
      const double w = std::exp(-config_.ensemble_m * static_cast<double>(i));
      const auto& r = row(covering[i]);
      for (std::size_t k = 0; k < dim_; ++k) sum[k] += w * r[k];
      total += w;
    }
    for (double& x : sum) x /= total;
    return sum;
  }
  const Stored* newest = covering.back();
  if (config_.blend == "none" || covering.size() == 1) return row(newest);
  const Stored* previous = covering[covering.size() - 2];
  const double alpha = config_.crossfade_s > 0
                           ? std::clamp((t - newest->accepted_s) / config_.crossfade_s, 0.0, 1.0)
                           : 1.0;
  const auto& a = row(previous);
  const auto& b = row(newest);
  std::vector<double> out(dim_);
  for (std::size_t k = 0; k < dim_; ++k) out[k] = (1.0 - alpha) * a[k] + alpha * b[k];
  return out;
}

double ChunkScheduler::remaining_s(double t) const {
  if (chunks_.empty()) return 0.0;
  return std::max(0.0, chunks_.back().chunk.end_s() - t);
}

int ChunkScheduler::remaining_actions(double t) const {
  if (chunks_.empty()) return 0;
  const Chunk& c = chunks_.back().chunk;
  const auto h = static_cast<int>(c.actions.size());
  if (t < c.start_s) return h;
  const auto index = row_at(c, t);
  return index ? h - static_cast<int>(*index) : 0;
}

void ChunkScheduler::clear() {
  chunks_.clear();
  dim_ = 0;
}

}  // namespace vla::runtime
