#include "vla/policy/json_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

namespace vla::policy {

std::pair<double, double> JsonCommand::signature() const {
  if (kind == Kind::kMove) return {distance_m, 0.0};
  const double rad = angle_deg * M_PI / 180.0;
  return {0.0, is_clockwise ? -rad : rad};
}

namespace {
std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s = buf;
  while (s.back() == '0') s.pop_back();  // "1.50" -> "1.5", "10.00" -> "10."
  if (s.back() == '.') s.pop_back();
  return s;
}
}  // namespace

std::string JsonCommand::to_json_text() const {
  if (kind == Kind::kMove) {
    return "{\"action\": \"move\", \"params\": {\"distance\": " + number_text(distance_m) + "}}";
  }
  return "{\"action\": \"rotate\", \"params\": {\"angle\": " + number_text(angle_deg) +
         ", \"is_clockwise\": " + (is_clockwise ? "true" : "false") + "}}";
}

std::optional<JsonCommand> parse_command(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || j.size() != 2 || !j.contains("action") || !j.contains("params")) return {};
  const auto& action = j["action"];
  const auto& params = j["params"];
  if (!action.is_string() || !params.is_object()) return {};
  JsonCommand c;
  if (action == "move") {
    if (params.size() != 1 || !params.contains("distance") || !params["distance"].is_number())
      return {};
    c.kind = JsonCommand::Kind::kMove;
    c.distance_m = params["distance"].get<double>();
    if (!(c.distance_m >= 0)) return {};
    return c;
  }
  if (action == "rotate") {
    if (params.size() != 2 || !params.contains("angle") || !params["angle"].is_number() ||
        !params.contains("is_clockwise") || !params["is_clockwise"].is_boolean()) {
      return {};
    }
    c.kind = JsonCommand::Kind::kRotate;
    c.angle_deg = params["angle"].get<double>();
    c.is_clockwise = params["is_clockwise"].get<bool>();
    if (!(c.angle_deg >= 0)) return {};
    return c;
  }
  return {};
}

std::optional<std::size_t> majority_vote(const std::vector<std::optional<JsonCommand>>& samples) {
  std::map<std::pair<double, double>, std::pair<int, std::size_t>> votes;  // count, first index
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i]) continue;
    auto [it, fresh] = votes.try_emplace(samples[i]->signature(), 0, i);
    ++it->second.first;
  }
  std::optional<std::size_t> best;
  int best_count = 0;
  for (const auto& [sig, v] : votes) {
    if (v.first > best_count || (v.first == best_count && v.second < *best)) {
      best_count = v.first;
      best = v.second;
    }
  }
  return best;
}

std::optional<std::size_t> median_distance_vote(
    const std::vector<std::optional<JsonCommand>>& samples) {
  // The choice of a sample: (0, 0) stop, (1, 0) move, (2, signed angle) rotate.
  auto choice = [](const JsonCommand& c) -> std::pair<int, double> {
    if (c.kind == JsonCommand::Kind::kMove) return {c.distance_m == 0.0 ? 0 : 1, 0.0};
    return {2, c.signature().second};
  };
  std::map<std::pair<int, double>, std::pair<int, std::size_t>> votes;  // count, first index
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i]) continue;
    auto [it, fresh] = votes.try_emplace(choice(*samples[i]), 0, i);
    ++it->second.first;
  }
  std::optional<std::size_t> best;
  std::pair<int, double> best_choice;
  int best_count = 0;
  for (const auto& [c, v] : votes) {
    if (v.first > best_count || (v.first == best_count && v.second < *best)) {
      best_count = v.first;
      best = v.second;
      best_choice = c;
    }
  }
  if (!best || best_choice.first != 1) return best;
  std::vector<std::size_t> moves;  // in sample order, so equal distances keep the first
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i] && choice(*samples[i]) == best_choice) moves.push_back(i);
  }
  std::stable_sort(moves.begin(), moves.end(), [&](std::size_t a, std::size_t b) {
    return samples[a]->distance_m < samples[b]->distance_m;
  });
  return moves[(moves.size() - 1) / 2];
}

}  // namespace vla::policy
