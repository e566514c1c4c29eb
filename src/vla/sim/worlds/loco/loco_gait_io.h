// The low-level controller's inputs and outputs, shared by its training task (loco_gait_task.h)
// and by the world that runs the trained controller (so both see the same numbers).
//
// Observation (mostly proprioceptive, as in seed 004): base angular velocity, gravity in the
// base frame, the command (4), leg joint positions relative to the stance's nominal pose, leg
// joint velocities, the previous action, the upper body's joint positions (the disturbance it
// must carry) and a gait clock (sin, cos). Action: 12 offsets in [-1, 1] from the nominal pose
// of the commanded stance height, kActionScaleRad each.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "vla/sim/worlds/loco/loco_body.h"
#include "vla/sim/worlds/loco/loco_gait_schedule.h"

namespace vla::sim::loco {

constexpr int kGaitObservationDim = 3 + 3 + 4 + kLegJoints * 3 + kUpperJoints + 2;  // 56
constexpr int kGaitActionDim = kLegJoints;
constexpr double kActionScaleRad = 0.35;
constexpr double kControllerHz = 50.0;  // the controller's rate
constexpr double kGaitHz = 2.0;         // the clock's frequency: one stride every 0.5 s

using GaitObservation = std::array<float, kGaitObservationDim>;
using GaitAction = std::array<float, kGaitActionDim>;

// The 4 command inputs: the flags themselves (LMO) or velocities over the cruise speeds
// (baseline), then the stance height, centred and scaled.
std::array<float, 4> command_input(const LocoCommand& flags);
std::array<float, 4> command_input(const VelocityCommand& velocity);

struct GaitInputs {
  BaseState base;
  std::array<double, kLegJoints> leg_q{}, leg_qd{};
  std::array<double, kUpperJoints> upper_q{};
  GaitAction previous{};
  std::array<float, 4> command{};
  double clock_s = 0.0;
  double stance_m = kStandHeightM;
};
GaitObservation gait_observation(const GaitInputs& in);
GaitInputs read_gait_inputs(const LocoBody& body, const mjData* d);

// Legs folded so the base stands at `stance_m`, each foot under its hip.
std::array<double, kLegJoints> nominal_leg_pose(double stance_m);
// Joint targets for `action` (each clamped to [-1, 1]), within the joint ranges.
std::array<double, kLegJoints> leg_targets(const GaitAction& action, double stance_m);

const std::vector<std::string>& gait_observation_names();
const std::vector<std::string>& gait_action_names();

}  // namespace vla::sim::loco
