#include "vla/ros2/joint_trajectory.h"

#include <algorithm>
#include <cmath>

namespace vla::ros2 {
namespace {

constexpr double kTimeEps_s = 1e-9;

}  // namespace

std::string parse_joint_trajectory(const trajectory_msgs::msg::JointTrajectory& m,
                                   const std::vector<std::string>& joints,
                                   JointTrajectoryPlan& out) {
  const auto& wire = m.joint_names();
  if (wire.size() != joints.size()) {
    return "names " + std::to_string(wire.size()) + " joints, the robot has " +
           std::to_string(joints.size());
  }
  std::vector<std::size_t> to_robot(wire.size(), 0);
  std::vector<bool> seen(joints.size(), false);
  for (std::size_t w = 0; w < wire.size(); ++w) {
    const auto it = std::find(joints.begin(), joints.end(), wire[w]);
    if (it == joints.end()) return "unknown joint '" + wire[w] + "'";
    const auto e = static_cast<std::size_t>(it - joints.begin());
    if (seen[e]) return "joint '" + wire[w] + "' named twice";
    seen[e] = true;
    to_robot[w] = e;
  }
  if (m.points().size() > kMaxTrajectoryPoints) {
    return std::to_string(m.points().size()) + " points, at most " +
           std::to_string(kMaxTrajectoryPoints) + " are taken";
  }
  double previous = 0.0;
  for (std::size_t i = 0; i < m.points().size(); ++i) {
    const auto& p = m.points()[i];
    const std::string at = "point " + std::to_string(i) + ": ";
    if (p.positions().size() != wire.size()) {
      return at + std::to_string(p.positions().size()) + " positions for " +
             std::to_string(wire.size()) + " joints";
    }
    std::vector<double> q(joints.size(), 0.0);
    for (std::size_t w = 0; w < wire.size(); ++w) {
      if (!std::isfinite(p.positions()[w])) {
        return at + "position of '" + wire[w] + "' is not finite";
      }
      q[to_robot[w]] = p.positions()[w];
    }
    const double t = static_cast<double>(p.time_from_start().sec()) +
                     static_cast<double>(p.time_from_start().nanosec()) * 1e-9;
    if (t < 0) return at + "negative time_from_start";
    if (t < previous) return at + "time_from_start goes back";
    previous = t;
    out.times.push_back(t);
    out.points.push_back(std::move(q));
  }
  return "";
}

std::vector<double> sample(const JointTrajectoryPlan& plan, double t) {
  if (plan.points.empty()) return plan.start;
  if (t >= plan.times.back() - kTimeEps_s) return plan.points.back();
  std::size_t i = 0;
  while (plan.times[i] < t - kTimeEps_s) ++i;
  if (std::abs(plan.times[i] - t) <= kTimeEps_s) return plan.points[i];
  const double t0 = i == 0 ? 0.0 : plan.times[i - 1];
  const std::vector<double>& a = i == 0 ? plan.start : plan.points[i - 1];
  const double span = plan.times[i] - t0;
  if (!(span > kTimeEps_s)) return plan.points[i];
  const double w = (t - t0) / span;
  std::vector<double> out(a.size());
  for (std::size_t j = 0; j < a.size(); ++j) out[j] = a[j] + w * (plan.points[i][j] - a[j]);
  return out;
}

}  // namespace vla::ros2
