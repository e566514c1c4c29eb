#include "vla/core/json_command.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>

namespace vla {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// Shortest decimal with at most two places and at least one: 1.9, 1.92, 0.0, 10.0.
std::string format_two_places(double x) {
  const long long hundredths = std::llround(x * 100.0);
  char buffer[64];
  if (hundredths % 10 == 0) {
    std::snprintf(buffer, sizeof buffer, "%.1f", static_cast<double>(hundredths) / 100.0);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.2f", static_cast<double>(hundredths) / 100.0);
  }
  return buffer;
}

JsonCommandParse reject(std::string reason) {
  return JsonCommandParse{std::nullopt, std::move(reason)};
}

std::optional<double> finite_number(const nlohmann::json& params, const char* key,
                                    std::string& reason) {
  const auto it = params.find(key);
  if (it == params.end()) {
    reason = std::string("missing params.") + key;
    return std::nullopt;
  }
  if (!it->is_number()) {
    reason = std::string("params.") + key + " must be a number, got " + it->dump();
    return std::nullopt;
  }
  const double value = it->get<double>();
  if (!std::isfinite(value)) {
    reason = std::string("params.") + key + " must be finite";
    return std::nullopt;
  }
  return value;
}

}  // namespace

double JsonCommand::signed_angle_rad() const {
  if (kind != Kind::kRotate) return 0.0;
  const double rad = angle_deg * kDegToRad;
  return is_clockwise ? -rad : rad;
}

std::pair<double, double> JsonCommand::signature() const {
  if (kind == Kind::kMove) return {distance_m, 0.0};
  const double rad = angle_deg * M_PI / 180.0;
  return {0.0, is_clockwise ? -rad : rad};
}

std::string JsonCommand::to_json_text() const {
  if (kind == Kind::kMove) {
    return R"({"action": "move", "params": {"distance": )" + format_two_places(distance_m) + "}}";
  }
  const double whole = std::round(angle_deg);
  const std::string angle = std::abs(angle_deg - whole) < 1e-6
                                ? std::to_string(static_cast<long long>(whole))
                                : format_two_places(angle_deg);
  return R"({"action": "rotate", "params": {"angle": )" + angle + R"(, "is_clockwise": )" +
         (is_clockwise ? "true" : "false") + "}}";
}

JsonCommandParse parse_json_command(const std::string& text,
                                    const std::optional<JsonCommandLimits>& limits) {
  // nlohmann rejects NaN/Infinity literals, so non-finite numbers fail here as malformed JSON.
  const nlohmann::json root = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded()) return reject("not valid JSON: " + text.substr(0, 80));
  if (!root.is_object()) return reject("command must be a JSON object");
  for (const auto& [key, value] : root.items()) {
    if (key != "action" && key != "params") return reject("unknown key '" + key + "'");
  }
  const auto action = root.find("action");
  if (action == root.end() || !action->is_string()) return reject("missing string 'action'");
  const auto params = root.find("params");
  if (params == root.end() || !params->is_object()) return reject("missing object 'params'");

  std::string reason;
  const std::string name = action->get<std::string>();
  if (name == "move") {
    for (const auto& [key, value] : params->items()) {
      if (key != "distance") return reject("unknown move parameter '" + key + "'");
    }
    const auto distance = finite_number(*params, "distance", reason);
    if (!distance) return reject(reason);
    if (*distance < 0.0) return reject("distance must be >= 0 m (the robot only drives forward)");
    if (limits && *distance > limits->max_distance_m) {
      return reject("distance " + format_two_places(*distance) + " m exceeds the limit of " +
                    format_two_places(limits->max_distance_m) + " m");
    }
    return JsonCommandParse{JsonCommand::move(*distance), {}};
  }
  if (name == "rotate") {
    for (const auto& [key, value] : params->items()) {
      if (key != "angle" && key != "is_clockwise") {
        return reject("unknown rotate parameter '" + key + "'");
      }
    }
    const auto angle = finite_number(*params, "angle", reason);
    if (!angle) return reject(reason);
    const auto clockwise = params->find("is_clockwise");
    if (clockwise == params->end()) return reject("missing params.is_clockwise");
    if (!clockwise->is_boolean()) return reject("params.is_clockwise must be true or false");
    if (*angle < 0.0) return reject("angle must be >= 0 degrees; use is_clockwise for direction");
    if (limits && *angle > limits->max_angle_deg) {
      return reject("angle " + format_two_places(*angle) + " degrees exceeds the limit of " +
                    format_two_places(limits->max_angle_deg));
    }
    return JsonCommandParse{JsonCommand::rotate(*angle, clockwise->get<bool>()), {}};
  }
  return reject("unknown action '" + name + "' (expected \"move\" or \"rotate\")");
}

std::string shorten_move(const std::string& text, double max_m) {
  if (max_m <= 0.0) return text;
  const JsonCommandParse parsed = parse_json_command(text, JsonCommandLimits{});
  if (!parsed.command || parsed.command->kind != JsonCommand::Kind::kMove ||
      parsed.command->distance_m <= max_m) {
    return text;
  }
  return JsonCommand::move(max_m).to_json_text();
}

}  // namespace vla
