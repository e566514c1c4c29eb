#include "vla/sim/worlds/nav/nav_expert.h"

#include <algorithm>
#include <cmath>

namespace vla::sim::nav {

JsonCommand label_command(NavCategory category, const TargetView& view, double stop_radius_m) {
  switch (category) {
    case NavCategory::kNoTarget:
      return JsonCommand::rotate(30, /*is_clockwise=*/false);
    case NavCategory::kRotateLeft:
      return JsonCommand::rotate(10, false);
    case NavCategory::kRotateRight:
      return JsonCommand::rotate(10, true);
    case NavCategory::kStop:
      return JsonCommand::move(0.0);
    case NavCategory::kMoveForward:
      break;
  }
  // The distance is read to centimetres first, as in the seed's file names (2.33 → 1.92).
  const double measured = std::round(view.distance_m * 100.0) / 100.0;
  return JsonCommand::move(std::max(0.0, std::round((measured - stop_radius_m) * 100.0) / 100.0));
}

JsonCommand mirrored_label(const JsonCommand& label) {
  const JsonCommand left = label_command(NavCategory::kRotateLeft, {}, 0.0);
  const JsonCommand right = label_command(NavCategory::kRotateRight, {}, 0.0);
  if (label == left) return right;
  if (label == right) return left;
  return label;
}

JsonCommand json_expert(const NavEnv& env) {
  const TargetView view = env.goal_view();
  return label_command(env.category(view), view, env.config().stop_radius_m);
}

Twist twist_expert(const NavEnv& env) {
  const TargetView view = env.goal_view();
  const DriveLimits& limits = env.config().drive;
  if (!view.visible) return Twist{0.0, 0.6 * limits.max_yaw_rate_rps};
  Twist t;
  t.omega = std::clamp(2.5 * view.bearing_rad, -limits.max_yaw_rate_rps, limits.max_yaw_rate_rps);
  const double remaining = view.distance_m - env.config().stop_radius_m;
  // Drive only when roughly facing the goal; brake so the stop lands at the stop radius.
  const double facing = std::max(0.0, std::cos(view.bearing_rad * 3.0));
  const double v = std::sqrt(2.0 * 0.8 * limits.max_accel_mps2 * std::max(0.0, remaining));
  t.v = std::min(limits.max_speed_mps, v) * (std::abs(view.bearing_rad) < 0.5 ? facing : 0.0);
  return t;
}

}  // namespace vla::sim::nav
