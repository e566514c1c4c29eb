#include "vla/eval/arrival.h"

#include "vla/core/error.h"

namespace vla::eval {

void ArrivalCriteria::validate() const {
  if (!(radius_m > 0.0)) throw_bad_config("arrival.radius_m must be > 0");
  if (!(facing_deg > 0.0 && facing_deg <= 180.0)) {
    throw_bad_config("arrival.facing_deg must be in (0, 180]");
  }
}

Arrival check_arrival(const sim::World& world, const sim::Env& env, const ArrivalCriteria& c) {
  const sim::Judgement j = world.judge(env, sim::ArrivalTolerance{c.radius_m, c.facing_deg});
  Arrival out;
  out.at_goal = j.success;
  out.other_target = j.other_target;
  out.goal_distance_m = j.goal_distance_m;
  out.goal_bearing_deg = j.goal_bearing_deg;
  return out;
}

}  // namespace vla::eval
