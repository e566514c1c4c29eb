#include "vla/train/rl/episode_stats.h"

#include <limits>
#include <numeric>

namespace vla::train::rl {
namespace {

double mean_of(const std::deque<double>& values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

}  // namespace

EpisodeStats::EpisodeStats(int envs, int window)
    : window_(window), running_return_(envs, 0.0), running_length_(envs, 0) {}

void EpisodeStats::record(const std::vector<float>& rewards,
                          const std::vector<std::uint8_t>& terminated,
                          const std::vector<std::uint8_t>& truncated) {
  for (std::size_t e = 0; e < running_return_.size(); ++e) {
    running_return_[e] += rewards[e];
    running_length_[e] += 1;
    if (terminated[e] || truncated[e]) {
      push(running_return_[e], static_cast<double>(running_length_[e]));
      running_return_[e] = 0;
      running_length_[e] = 0;
    }
  }
}

void EpisodeStats::restart_episodes() {
  std::fill(running_return_.begin(), running_return_.end(), 0.0);
  std::fill(running_length_.begin(), running_length_.end(), 0);
}

void EpisodeStats::push(double ret, double len) {
  returns_.push_back(ret);
  lengths_.push_back(len);
  while (static_cast<int>(returns_.size()) > window_) {
    returns_.pop_front();
    lengths_.pop_front();
  }
  ++finished_;
}

double EpisodeStats::mean_return() const {
  return mean_of(returns_);
}

double EpisodeStats::mean_length() const {
  return mean_of(lengths_);
}

void EpisodeStats::restore(const std::vector<double>& returns, const std::vector<double>& lengths,
                           std::int64_t finished) {
  returns_.assign(returns.begin(), returns.end());
  lengths_.assign(lengths.begin(), lengths.end());
  finished_ = finished;
  restart_episodes();
}

}  // namespace vla::train::rl
