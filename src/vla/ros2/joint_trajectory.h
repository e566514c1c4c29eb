// A trajectory_msgs/JointTrajectory checked against a robot's joints and sampled in time: what
// the sim bridge follows on a joint-space world (ros2/sim_bridge.h).
//
// A valid trajectory names every joint (any order, each once) and holds at most
// kMaxTrajectoryPoints points whose positions are finite, one per joint, with time_from_start
// non-negative and non-decreasing. Sampling interpolates linearly between points (from the
// target it started at before the first point) and holds the last point after the end; an empty
// trajectory holds the target it started at. Internal to vla_ros2 and its tests (it includes a
// generated message header).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "trajectory_msgs/msg/JointTrajectory.h"

namespace vla::ros2 {

inline constexpr std::size_t kMaxTrajectoryPoints = 100000;

// A validated trajectory in the robot's joint order.
struct JointTrajectoryPlan {
  std::vector<double> times;                // time_from_start, s, non-decreasing
  std::vector<std::vector<double>> points;  // joint positions, the robot's order
  std::vector<double> start;  // the target when it started (interpolation before the first point)
  int step = 0;               // control steps executed since it started
};

// The reason `m` is refused ("" when valid), else the trajectory in `out` (its points in the
// order of `joints`).
std::string parse_joint_trajectory(const trajectory_msgs::msg::JointTrajectory& m,
                                   const std::vector<std::string>& joints,
                                   JointTrajectoryPlan& out);

// The trajectory's positions at `t` seconds after its start.
std::vector<double> sample(const JointTrajectoryPlan& plan, double t);

}  // namespace vla::ros2
