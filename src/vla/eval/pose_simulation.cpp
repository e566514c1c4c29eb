#include "vla/eval/pose_simulation.h"

#include <cmath>

namespace vla::eval {

Pose2D update_pose(const Pose2D& pose, const Polar& polar) {
  Pose2D out = pose;
  const bool moves = polar.distance != 0.0, turns = polar.angle != 0.0;
  if (moves && !turns) {
    out.x += polar.distance * std::cos(pose.theta);
    out.y += polar.distance * std::sin(pose.theta);
  } else if (turns && !moves) {
    out.theta += polar.angle;
  }
  return out;
}

Pose2D simulate_pose(const std::vector<Polar>& commands, const Pose2D& start) {
  Pose2D pose = start;
  for (const Polar& c : commands) pose = update_pose(pose, c);
  return pose;
}

}  // namespace vla::eval
