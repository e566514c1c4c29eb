#include "vla/eval/riemannian_distance.h"

#include <cmath>
#include <string>

#include "vla/core/error.h"

namespace vla::eval {

double riemannian_distance(const Pose2D& p, const Pose2D& l, double alpha) {
  if (!(alpha >= 0.0) || !std::isfinite(alpha)) {
    throw_invalid_argument("riemannian_distance: alpha must be finite and >= 0, got " +
                           std::to_string(alpha));
  }
  const double dx = p.x - l.x, dy = p.y - l.y, dt = p.theta - l.theta;
  return std::sqrt(dx * dx + dy * dy + alpha * dt * dt);
}

}  // namespace vla::eval
