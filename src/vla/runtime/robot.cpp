#include "vla/runtime/robot.h"

#include <cmath>

#include "vla/core/error.h"

namespace vla::runtime {

void ActionLimits::validate() const {
  const std::size_t d = min.size();
  auto same = [&](const std::vector<double>& v, const char* name) {
    if (v.size() != d) {
      throw_invalid_argument(std::string("action limits: ") + name + " has " +
                             std::to_string(v.size()) + " values, min has " + std::to_string(d));
    }
  };
  same(max, "max");
  same(max_velocity, "max_velocity");
  same(max_acceleration, "max_acceleration");
  same(max_step, "max_step");
  if (!names.empty()) same(std::vector<double>(names.size()), "names");
  if (d == 0) throw_invalid_argument("action limits: no action dimensions");
  for (std::size_t i = 0; i < d; ++i) {
    const std::string at = " of dimension " + std::to_string(i);
    if (std::isnan(min[i]) || std::isnan(max[i]) || !(min[i] <= max[i])) {
      throw_invalid_argument("action limits: min must be <= max" + at);
    }
    for (const auto* v : {&max_velocity, &max_acceleration, &max_step}) {
      if (!((*v)[i] > 0)) throw_invalid_argument("action limits: rate limits must be > 0" + at);
    }
  }
  if (workspace_min.size() != workspace_max.size()) {
    throw_invalid_argument("action limits: workspace_min and workspace_max differ in size");
  }
  for (std::size_t i = 0; i < workspace_min.size(); ++i) {
    if (!(workspace_min[i] <= workspace_max[i])) {
      throw_invalid_argument("action limits: workspace_min must be <= workspace_max");
    }
  }
  if (!(max_command_distance_m >= 0) || !(max_command_angle_deg >= 0)) {
    throw_invalid_argument("action limits: command limits must be >= 0");
  }
}

void Robot::play_sound(const std::string& kind, double) {
  throw Error(ErrorCategory::kUnsupported,
              "this robot has no simulated microphone: it cannot play a '" + kind + "' sound");
}

}  // namespace vla::runtime
