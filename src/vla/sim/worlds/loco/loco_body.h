// LocoBody: the robot's joints and actuators looked up once in a compiled model, and what the
// controller and the world read from an mjData — base pose and velocities in the frames the
// seed's proprioception uses, joint positions and velocities, falls.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <numbers>

#include "vla/sim/worlds/loco/loco_robot.h"

namespace vla::sim::loco {

// An angle in (-π, π].
inline double wrap_angle(double a) {
  return std::remainder(a, 2.0 * std::numbers::pi);
}

struct BaseState {
  double x = 0.0, y = 0.0, z = 0.0, yaw = 0.0;
  std::array<double, 3> gravity{};      // world gravity direction in the base frame (unit)
  std::array<double, 3> angular_vel{};  // base frame (rad/s)
  std::array<double, 3> heading_vel{};  // linear velocity in the heading frame: forward, left, up
};

class LocoBody {
 public:
  // Throws vla::Error (invalid argument) when the model lacks one of the robot's joints.
  explicit LocoBody(const mjModel* model);

  BaseState base(const mjData* d) const;
  std::array<double, kLegJoints> leg_q(const mjData* d) const;
  std::array<double, kLegJoints> leg_qd(const mjData* d) const;
  std::array<double, kUpperJoints> upper_q(const mjData* d) const;
  // Opening of each gripper in [0, 1] (1 = open).
  std::array<double, kGrippers> grippers(const mjData* d) const;
  // Leg actuator forces (N·m) of the last step.
  std::array<double, kLegJoints> leg_torque(const mjData* d) const;

  // The targets the servos hold now (the last ones set).
  std::array<double, kLegJoints> leg_targets_now(const mjData* d) const;
  std::array<double, kUpperJoints> upper_targets_now(const mjData* d) const;

  void set_leg_targets(mjData* d, const std::array<double, kLegJoints>& q) const;
  void set_upper_targets(mjData* d, const std::array<double, kUpperJoints>& q) const;
  void set_grippers(mjData* d, const std::array<double, kGrippers>& open) const;

  // Puts the robot standing at (x, y, yaw) in the default pose, at rest, targets matching.
  void place_standing(mjData* d, double x, double y, double yaw) const;
  // The base, torso or head touches the floor, or the base is below kFallHeightM or tilted
  // past 60°.
  bool fallen(const mjModel* m, const mjData* d) const;

 private:
  int base_qpos_ = 0, base_qvel_ = 0;
  std::array<int, kLegJoints> leg_qpos_{}, leg_qvel_{}, leg_act_{};
  std::array<int, kUpperJoints> upper_qpos_{}, upper_act_{};
  std::array<int, kGrippers> finger_qpos_{}, finger_qpos2_{}, gripper_act_{};
  int floor_ = -1, base_geom_ = -1, torso_geom_ = -1, head_geom_ = -1;
};

}  // namespace vla::sim::loco
