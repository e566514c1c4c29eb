#include "vla/sim/nav_command.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>

namespace vla::sim {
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

NavCommandParse reject(std::string reason) {
  return NavCommandParse{std::nullopt, std::move(reason)};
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

NavCommand NavCommand::rotate_deg(double angle_deg, bool clockwise) {
  return {Kind::kRotate, 0.0, angle_deg * kDegToRad, clockwise};
}

double NavCommand::signed_angle_rad() const {
  if (kind != Kind::kRotate) return 0.0;
  return clockwise ? -angle_rad : angle_rad;
}

NavCommandParse parse_nav_command(const std::string& text, const NavCommandLimits& limits) {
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
    if (*distance > limits.max_distance_m) {
      return reject("distance " + format_two_places(*distance) + " m exceeds the limit of " +
                    format_two_places(limits.max_distance_m) + " m");
    }
    return NavCommandParse{NavCommand::move(*distance), {}};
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
    if (*angle > limits.max_angle_deg) {
      return reject("angle " + format_two_places(*angle) + " degrees exceeds the limit of " +
                    format_two_places(limits.max_angle_deg));
    }
    return NavCommandParse{NavCommand::rotate_deg(*angle, clockwise->get<bool>()), {}};
  }
  return reject("unknown action '" + name + "' (expected \"move\" or \"rotate\")");
}

std::string to_json(const NavCommand& command) {
  if (command.kind == NavCommand::Kind::kMove) {
    return R"({"action": "move", "params": {"distance": )" + format_two_places(command.distance_m) +
           "}}";
  }
  const double degrees = command.angle_rad / kDegToRad;
  const double whole = std::round(degrees);
  std::string angle;
  if (std::abs(degrees - whole) < 1e-6) {
    angle = std::to_string(static_cast<long long>(whole));
  } else {
    angle = format_two_places(degrees);
  }
  return R"({"action": "rotate", "params": {"angle": )" + angle + R"(, "is_clockwise": )" +
         (command.clockwise ? "true" : "false") + "}}";
}

std::string shorten_move(const std::string& text, double max_m) {
  if (max_m <= 0.0) return text;
  const NavCommandParse parsed = parse_nav_command(text);
  if (!parsed.command || parsed.command->kind != NavCommand::Kind::kMove ||
      parsed.command->distance_m <= max_m) {
    return text;
  }
  NavCommand shortened = *parsed.command;
  shortened.distance_m = max_m;
  return to_json(shortened);
}

}  // namespace vla::sim
