// Helpers of the tabletop ros2 tests: the scripted expert's joint targets for one episode,
// planned in a private env, and the JointTrajectory that carries them to `ros2-sim --task
// tabletop` (one point per control period, the gripper as a finger gap in metres).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "trajectory_msgs/msg/JointTrajectory.h"
#include "vla/ros2/tabletop_bridge.h"
#include "vla/sim/worlds/tabletop/tabletop_expert.h"
#include "vla/sim/worlds/tabletop/tabletop_layout.h"

namespace vla::ros2::testing {

inline trajectory_msgs::msg::JointTrajectoryPoint trajectory_point(std::vector<double> positions,
                                                                   double t) {
  trajectory_msgs::msg::JointTrajectoryPoint p;
  p.positions(std::move(positions));
  builtin_interfaces::msg::Duration d;
  d.sec(static_cast<std::int32_t>(std::floor(t)));
  d.nanosec(static_cast<std::uint32_t>(std::llround((t - std::floor(t)) * 1e9)));
  p.time_from_start(d);
  return p;
}

struct ExpertPlan {
  std::vector<std::vector<double>> targets;  // [q* (rad), s] per control step, until done
  bool success = false;                      // the expert's own episode succeeded
  double end_time_s = 0.0;
  std::vector<double> end_state;  // [q, gap] when the episode ended
  double control_hz = 10.0;
};

inline ExpertPlan plan_expert(std::uint64_t seed, const std::string& family) {
  sim::tabletop::TabletopConfig config;
  config.render = false;
  sim::tabletop::TabletopEnv env(config);
  sim::TaskSpec task;
  task.target = family;
  task.action_interface = sim::ActionInterface::kJointPosition;
  env.reset(seed, task);
  sim::tabletop::TabletopExpert expert;
  expert.reset(env);
  ExpertPlan plan;
  sim::StepResult r;
  do {
    plan.targets.push_back(expert.act(env).joint_position());
    r = env.step(sim::Action::vector(plan.targets.back()));
  } while (!r.done);
  plan.success = r.info.value("success", false);
  plan.end_time_s = env.time_s();
  plan.end_state = env.observe().state;
  plan.control_hz = env.control_hz();
  return plan;
}

// The plan as one JointTrajectory; `reversed` lists the joints back to front (names, not
// order, bind positions to joints).
inline trajectory_msgs::msg::JointTrajectory expert_trajectory(const ExpertPlan& plan,
                                                               bool reversed) {
  std::vector<std::string> names = TabletopBridge::joint_names();
  if (reversed) std::reverse(names.begin(), names.end());
  trajectory_msgs::msg::JointTrajectory msg;
  msg.joint_names(names);
  for (std::size_t k = 0; k < plan.targets.size(); ++k) {
    std::vector<double> q = plan.targets[k];
    q.back() *= sim::tabletop::arm_spec().max_opening;
    if (reversed) std::reverse(q.begin(), q.end());
    msg.points().push_back(trajectory_point(q, static_cast<double>(k + 1) / plan.control_hz));
  }
  return msg;
}

}  // namespace vla::ros2::testing
