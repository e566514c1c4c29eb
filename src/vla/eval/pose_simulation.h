// Pose simulation of seed 001 §4.5: a command becomes a polar coordinate (distance, rotation)
// and is applied to a planar pose that starts at (0, 0, 0).
//
// Frames and units: x forward, y left, theta in radians, counter-clockwise positive (as
// JsonCommand::signature() and the nav world; the seed's own snippet adds clockwise turns with a
// positive sign, which flips the rotation axis but changes no distance or absolute error).
#pragma once

#include <vector>

namespace vla::eval {

struct Pose2D {
  double x = 0.0, y = 0.0;  // metres
  double theta = 0.0;       // radians, CCW positive, not wrapped (errors stay additive)
};

// One command as the seed's polar coordinate: a move sets distance, a rotation sets angle.
// [0, 0] is "did not move" — what an invalid prediction becomes.
struct Polar {
  double distance = 0.0;  // metres forward
  double angle = 0.0;     // radians, CCW positive
  friend bool operator==(const Polar&, const Polar&) = default;
};

// The seed's update_robot_pose(): distance only → drive along theta; angle only → turn;
// both zero → unchanged; both non-zero (a mixed coordinate the seed calls an error) → unchanged.
Pose2D update_pose(const Pose2D& pose, const Polar& polar);

// Applies the commands in order from `start`.
Pose2D simulate_pose(const std::vector<Polar>& commands, const Pose2D& start = Pose2D{});

}  // namespace vla::eval
