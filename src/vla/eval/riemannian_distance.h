// The Riemannian pose distance of seed 001 (Eq. IV.1):
//   d = sqrt((x_p - x_l)^2 + (y_p - y_l)^2 + alpha * (theta_p - theta_l)^2),  alpha = 1 by default.
// Metres and radians, so alpha = 1 weighs one radian like one metre. Theta is not wrapped, as in
// the seed. Throws vla::Error (invalid argument) when alpha is negative or not finite.
#pragma once

#include "vla/eval/pose_simulation.h"

namespace vla::eval {

double riemannian_distance(const Pose2D& predicted, const Pose2D& label, double alpha = 1.0);

}  // namespace vla::eval
