#include "vla/eval/arrival.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "vla/core/error.h"
#include "vla/sim/worlds/nav/nav_layout.h"

namespace vla::eval {

void ArrivalCriteria::validate() const {
  if (!(radius_m > 0.0)) throw_bad_config("arrival.radius_m must be > 0");
  if (!(facing_deg > 0.0 && facing_deg <= 180.0)) {
    throw_bad_config("arrival.facing_deg must be in (0, 180]");
  }
}

Arrival check_arrival(const sim::nav::NavEnv& env, const ArrivalCriteria& c) {
  const double facing_rad = c.facing_deg * std::numbers::pi / 180.0;
  auto at = [&](const sim::nav::TargetView& v) {
    return v.present && v.distance_m <= c.radius_m && std::abs(v.bearing_rad) <= facing_rad;
  };
  Arrival out;
  const std::string& goal = env.task().target;
  const sim::nav::TargetView gv = env.view(goal);
  out.at_goal = at(gv);
  out.goal_distance_m = gv.distance_m;
  out.goal_bearing_deg = gv.bearing_rad * 180.0 / std::numbers::pi;
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& spec : sim::nav::target_specs()) {
    if (spec.name == goal) continue;
    const sim::nav::TargetView v = env.view(spec.name);
    if (at(v) && v.distance_m < nearest) {
      nearest = v.distance_m;
      out.other_target = spec.name;
    }
  }
  return out;
}

}  // namespace vla::eval
