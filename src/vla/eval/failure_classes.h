// Why closed-loop episodes failed, from how each one ended (closed_loop.h's EpisodeResult):
// every failed episode falls in exactly one class, so the classes add up to `failed`.
//   wrong_target        stopped at another target (arrival.h)
//   timed_out           the step budget ran out (timed_out_collided: of those, with contact)
//   stopped_far         the policy stopped farther than arrival.radius_m from the target
//   stopped_not_facing  stopped within the radius but not facing it (|bearing| > facing_deg)
#pragma once

#include <vector>

#include "vla/eval/closed_loop.h"

namespace vla::eval {

struct FailureCounts {
  int episodes = 0, failed = 0;
  int wrong_target = 0, timed_out = 0, timed_out_collided = 0, stopped_far = 0,
      stopped_not_facing = 0;
  int failed_with_collisions = 0;  // any class, at least one step ended in contact
};

FailureCounts classify_failures(const std::vector<EpisodeResult>& episodes,
                                const ClosedLoopConfig& config);

}  // namespace vla::eval
