#include "vla/eval/command_category.h"

#include <map>
#include <utility>

namespace vla::eval {

std::string command_category(const JsonCommand& c) {
  if (c.kind == JsonCommand::Kind::kMove) return c.distance_m > 0.0 ? "centre" : "stop";
  if (c.is_clockwise) return "right";
  return c.angle_deg >= 20.0 ? "not_visible" : "left";
}

namespace {

// Index of the most frequent key among `members` (indices into keys); ties: the first seen.
template <class Key>
std::size_t most_frequent(const std::vector<std::size_t>& members, const std::vector<Key>& keys) {
  std::map<Key, std::pair<int, std::size_t>> tally;  // count, first index
  for (std::size_t i : members) ++tally.try_emplace(keys[i], 0, i).first->second.first;
  std::size_t best = members.front();
  int best_count = 0;
  for (const auto& [key, v] : tally) {
    if (v.first > best_count || (v.first == best_count && v.second < best)) {
      best_count = v.first;
      best = v.second;
    }
  }
  return best;
}

}  // namespace

std::optional<std::size_t> vote_category(const std::vector<std::optional<JsonCommand>>& samples) {
  std::vector<std::size_t> valid;
  std::vector<std::string> category(samples.size());
  std::vector<std::pair<double, double>> signature(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i]) continue;
    valid.push_back(i);
    category[i] = command_category(*samples[i]);
    signature[i] = samples[i]->signature();
  }
  if (valid.empty()) return std::nullopt;
  const std::string winner = category[most_frequent(valid, category)];
  std::vector<std::size_t> members;
  for (std::size_t i : valid) {
    if (category[i] == winner) members.push_back(i);
  }
  return most_frequent(members, signature);
}

}  // namespace vla::eval
