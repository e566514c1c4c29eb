#include "vla/eval/failure_classes.h"

#include <cmath>

namespace vla::eval {

FailureCounts classify_failures(const std::vector<EpisodeResult>& episodes,
                                const ClosedLoopConfig& config) {
  FailureCounts f;
  for (const EpisodeResult& e : episodes) {
    ++f.episodes;
    if (e.success) continue;
    ++f.failed;
    f.failed_with_collisions += e.collisions > 0 ? 1 : 0;
    if (e.wrong_target) {
      ++f.wrong_target;
    } else if (!e.stopped) {
      ++f.timed_out;
      f.timed_out_collided += e.collisions > 0 ? 1 : 0;
    } else if (e.final_distance_m > config.arrival.radius_m) {
      ++f.stopped_far;
    } else {
      ++f.stopped_not_facing;
    }
  }
  return f;
}

}  // namespace vla::eval
