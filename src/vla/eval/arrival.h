// Where an episode ended, judged by the world's success rule (sim::World::judge) from its
// privileged state: for nav, is the robot within `radius_m` of a target and facing it
// (|bearing| <= facing_deg)? Used for closed-loop success (the named target) and the
// wrong-target rate (some other target). Worlds without a goal place ignore the criteria.
//
// Nav distances are horizontal metres from the front camera to the target's surface; bearing is
// the horizontal angle from the camera axis. Visibility is not required: a robot pressed against
// the target may not see its centre, but it has arrived.
#pragma once

#include <string>

#include "vla/sim/world.h"

namespace vla::eval {

struct ArrivalCriteria {
  double radius_m = 0.6;
  double facing_deg = 20.0;
  template <class V>
  void visit(V& v) {
    v("radius_m", radius_m);
    v("facing_deg", facing_deg);
  }
  void validate() const;  // throws kBadConfig naming the field
};

struct Arrival {
  bool at_goal = false;      // the world's success rule holds (nav: at the task's target)
  std::string other_target;  // the nearest other present target the robot is at, else ""
  double goal_distance_m = 0.0;
  double goal_bearing_deg = 0.0;
};

// `env` must have been made by `world`.
Arrival check_arrival(const sim::World& world, const sim::Env& env,
                      const ArrivalCriteria& criteria);

}  // namespace vla::eval
