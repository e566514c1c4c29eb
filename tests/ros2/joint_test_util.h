// Helpers of the joint-space ros2 tests (tabletop, probe): a world's scripted expert planned in a
// private env for one episode, and the JointTrajectory that carries its targets to
// `ros2-sim --task <world>` (one point per control period, in the wire's units: the state's).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "trajectory_msgs/msg/JointTrajectory.h"
#include "vla/sim/world.h"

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
  std::vector<std::string> joints;           // the world's joint names
  std::vector<std::vector<double>> targets;  // the expert's joint-position actions, until done
  bool success = false;                      // the expert's own episode succeeded
  double end_time_s = 0.0;
  std::vector<double> end_state;  // the state when the episode ended
  double control_hz = 10.0;
  // Per joint, wire position = action / scale: World::joint_action of a kJointPosition world
  // is a per-joint scale (tabletop: 1 per arm joint, the gripper's 1 / max_opening).
  std::vector<double> scale;
};

// The expert of a kJointPosition world (its first interface) for episode (seed, target).
inline ExpertPlan plan_expert(const sim::World& world, std::uint64_t seed,
                              const std::string& target) {
  sim::EnvOptions options;
  options.render = false;
  auto env = world.make_env(options);
  sim::TaskSpec task;
  task.target = target;
  task.action_interface = sim::ActionInterface::kJointPosition;
  env->reset(seed, task);
  auto expert = world.make_expert(task.action_interface);
  ExpertPlan plan;
  plan.joints = world.joint_names();
  sim::StepResult r;
  do {
    plan.targets.push_back(expert->next(*env).values);
    r = env->step(sim::Action::vector(plan.targets.back()));
  } while (!r.done);
  plan.success = r.success;
  plan.end_time_s = env->observe().time_s;
  plan.end_state = env->observe().state;
  plan.control_hz = env->control_hz();
  plan.scale = world.joint_action(std::vector<double>(plan.joints.size(), 1.0),
                                  std::vector<double>(plan.joints.size(), 0.0));
  return plan;
}

// The plan as one JointTrajectory; `reversed` lists the joints back to front (names, not
// order, bind positions to joints).
inline trajectory_msgs::msg::JointTrajectory expert_trajectory(const ExpertPlan& plan,
                                                               bool reversed) {
  std::vector<std::string> names = plan.joints;
  if (reversed) std::reverse(names.begin(), names.end());
  trajectory_msgs::msg::JointTrajectory msg;
  msg.joint_names(names);
  for (std::size_t k = 0; k < plan.targets.size(); ++k) {
    std::vector<double> q = plan.targets[k];
    for (std::size_t j = 0; j < q.size(); ++j) q[j] /= plan.scale[j];
    if (reversed) std::reverse(q.begin(), q.end());
    msg.points().push_back(trajectory_point(q, static_cast<double>(k + 1) / plan.control_hz));
  }
  return msg;
}

}  // namespace vla::ros2::testing
