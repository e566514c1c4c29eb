// ChunkScheduler: turns the action chunks an ActionSource returns into one action per control
// tick, blending at chunk boundaries.
//
// Time is the executor's clock in seconds. A chunk's row i is the action for
// [start_s + i·dt, start_s + (i+1)·dt) (zero-order hold), where start_s is the time its
// observation was taken: rows already in the past when a late reply arrives are skipped, which
// is what asynchronous inference needs.
//
// Sequence numbers: a reply whose sequence is not newer than the newest accepted one is
// discarded (counted), so a late reply is never executed as current.
//
// Blending (SchedulerConfig::blend):
//   "ensemble"  — ACT temporal ensembling: every stored chunk covering t contributes its row
//                 for t with weight w_i = exp(-m·i), i = 0 for the oldest chunk; the weighted
//                 mean is the action.
//   "crossfade" — the newest chunk fades in linearly over crossfade_s from the moment it was
//                 accepted: a = (1-α)·previous + α·newest, α = (t - accepted)/crossfade_s.
//   "none"      — the newest chunk covering t alone.
// Not thread-safe: the executor's control thread owns it.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace vla::runtime {

struct SchedulerConfig {
  std::string blend = "ensemble";  // "ensemble" | "crossfade" | "none"
  double ensemble_m = 0.01;        // ACT's m (their k = 0.01): larger favours older chunks more
  double crossfade_s = 0.1;
  int max_chunks = 32;  // kept for ensembling; the oldest go first

  template <class V>
  void visit(V& v) {
    v("blend", blend);
    v("ensemble_m", ensemble_m);
    v("crossfade_s", crossfade_s);
    v("max_chunks", max_chunks);
  }
  void validate() const;  // throws kBadConfig naming the field
};

struct Chunk {
  std::uint64_t sequence = 0;
  double start_s = 0.0;  // time of the observation it answers
  double dt_s = 0.1;
  std::vector<std::vector<double>> actions;  // [H][D]
  double end_s() const { return start_s + dt_s * static_cast<double>(actions.size()); }
};

enum class OfferResult { kAccepted, kDiscardedOld, kRejectedShape };

class ChunkScheduler {
 public:
  explicit ChunkScheduler(SchedulerConfig config = SchedulerConfig{});

  // `now_s`: when the chunk is accepted (the cross-fade starts here). Shape: H ≥ 1 rows of the
  // same size (the first accepted chunk fixes D), dt_s > 0.
  OfferResult offer(Chunk chunk, double now_s);
  // The blended action for time t; nullopt when no chunk covers t.
  std::optional<std::vector<double>> action_at(double t);
  // Seconds of actions left after t in the newest chunk (0 when none).
  double remaining_s(double t) const;
  // Rows of the newest chunk at or after t.
  int remaining_actions(double t) const;

  // True when a reply with this sequence would be discarded (not newer than the current one).
  bool is_stale(std::uint64_t sequence) const {
    return have_sequence_ && sequence <= current_sequence_;
  }
  void clear();  // new episode: drops chunks, keeps the sequence (replies stay ordered)
  std::uint64_t current_sequence() const { return current_sequence_; }
  std::int64_t accepted() const { return accepted_; }
  std::int64_t discarded() const { return discarded_; }
  // The newest chunk (for status displays); nullptr when none.
  const Chunk* newest() const { return chunks_.empty() ? nullptr : &chunks_.back().chunk; }
  const SchedulerConfig& config() const { return config_; }

 private:
  struct Stored {
    Chunk chunk;
    double accepted_s = 0.0;
  };
  static std::optional<std::size_t> row_at(const Chunk& chunk, double t);
  void prune(double t);

  SchedulerConfig config_;
  std::deque<Stored> chunks_;  // oldest first
  std::uint64_t current_sequence_ = 0;
  bool have_sequence_ = false;
  std::size_t dim_ = 0;
  std::int64_t accepted_ = 0, discarded_ = 0;
};

}  // namespace vla::runtime
