// EpisodeStats: the returns and lengths of the episodes the environments finish, for logs.
// Each environment's running sum is closed when its episode ends (terminated or truncated);
// the logged figures are means over the last `window` finished episodes, so an iteration in
// which few episodes end (long episodes, few environments) still reports a steady number.
// Torch-free; the window rides in checkpoints so a resumed run logs what the uninterrupted one
// would have.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

namespace vla::train::rl {

class EpisodeStats {
 public:
  EpisodeStats(int envs, int window);

  // One step of every environment: rewards [N], and whether each one's episode ended.
  void record(const std::vector<float>& rewards, const std::vector<std::uint8_t>& terminated,
              const std::vector<std::uint8_t>& truncated);
  // Forgets the running (unfinished) episodes: the environments were reset.
  void restart_episodes();

  // NaN until an episode has finished.
  double mean_return() const;
  double mean_length() const;
  std::int64_t finished() const { return finished_; }  // episodes finished since construction

  // The window, oldest first, for checkpoints.
  const std::deque<double>& window_returns() const { return returns_; }
  const std::deque<double>& window_lengths() const { return lengths_; }
  void restore(const std::vector<double>& returns, const std::vector<double>& lengths,
               std::int64_t finished);

 private:
  void push(double ret, double len);

  int window_;
  std::vector<double> running_return_;
  std::vector<std::int64_t> running_length_;
  std::deque<double> returns_, lengths_;
  std::int64_t finished_ = 0;
};

}  // namespace vla::train::rl
