#include "vla/eval/polar_vote.h"

#include <cmath>
#include <map>
#include <utility>

#include "vla/core/error.h"

namespace vla::eval {

Polar polar_of(const JsonCommand& command) {
  const auto [distance, angle] = command.signature();
  return command.kind == JsonCommand::Kind::kMove ? Polar{distance, 0.0} : Polar{0.0, angle};
}

PolarPrediction polar_of_prediction(const std::string& text, const JsonCommand& label,
                                    bool require_label_keys) {
  PolarPrediction out;
  out.command = parse_json_command(text).command;
  out.schema_valid = out.command.has_value();
  out.valid = out.schema_valid && (!require_label_keys || out.command->kind == label.kind);
  if (out.valid) out.polar = polar_of(*out.command);
  return out;
}

std::size_t vote_polar(const std::vector<Polar>& samples) {
  if (samples.empty()) throw_invalid_argument("vote_polar: no samples to vote on");
  auto key = [](const Polar& p) {
    return std::pair{std::llround(p.distance * 1e9), std::llround(p.angle * 1e9)};
  };
  std::map<std::pair<long long, long long>, std::pair<int, std::size_t>> tally;  // count, first
  for (std::size_t i = 0; i < samples.size(); ++i) {
    auto [it, inserted] = tally.try_emplace(key(samples[i]), 0, i);
    ++it->second.first;
  }
  std::size_t best = 0;
  int best_count = 0;
  for (const auto& [k, v] : tally) {
    const auto [count, first] = v;
    if (count > best_count || (count == best_count && first < best)) {
      best_count = count;
      best = first;
    }
  }
  return best;
}

}  // namespace vla::eval
