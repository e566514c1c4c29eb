#include "vla/policy/json_command.h"

#include <algorithm>
#include <map>
#include <utility>

namespace vla::policy {

namespace {

// The index of the first sample whose key(sample) occurs most often among the valid samples
// (ties: the key seen first); nullopt when none is valid. Both votes are this with another key.
template <class Key>
std::optional<std::size_t> first_of_most_common(
    const std::vector<std::optional<JsonCommand>>& samples, const Key& key) {
  using K = decltype(key(std::declval<const JsonCommand&>()));
  std::map<K, std::pair<int, std::size_t>> votes;  // count, first index
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i]) continue;
    auto [it, fresh] = votes.try_emplace(key(*samples[i]), 0, i);
    ++it->second.first;
  }
  std::optional<std::size_t> best;
  int best_count = 0;
  for (const auto& [k, v] : votes) {
    if (v.first > best_count || (v.first == best_count && v.second < *best)) {
      best_count = v.first;
      best = v.second;
    }
  }
  return best;
}

// What a sample chooses to do: (0, 0) stop, (1, 0) move, (2, signed angle) rotate.
std::pair<int, double> choice(const JsonCommand& c) {
  if (c.kind == JsonCommand::Kind::kMove) return {c.is_stop() ? 0 : 1, 0.0};
  return {2, c.signature().second};
}

}  // namespace

std::optional<std::size_t> majority_vote(const std::vector<std::optional<JsonCommand>>& samples) {
  return first_of_most_common(samples, [](const JsonCommand& c) { return c.signature(); });
}

std::optional<std::size_t> median_distance_vote(
    const std::vector<std::optional<JsonCommand>>& samples) {
  const std::optional<std::size_t> best = first_of_most_common(samples, choice);
  if (!best || choice(*samples[*best]).first != 1) return best;
  const std::pair<int, double> winner = choice(*samples[*best]);
  std::vector<std::size_t> moves;  // in sample order, so equal distances keep the first
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i] && choice(*samples[i]) == winner) moves.push_back(i);
  }
  std::stable_sort(moves.begin(), moves.end(), [&](std::size_t a, std::size_t b) {
    return samples[a]->distance_m < samples[b]->distance_m;
  });
  return moves[(moves.size() - 1) / 2];
}

}  // namespace vla::policy
