// The loco world's robot (seed 004): a four-legged base carrying a humanoid upper body — a
// waist (yaw, pitch), two three-joint arms with parallel grippers and an egocentric head camera.
//
// Why legs and not a biped: the seed's low-level controller is trained here by reinforcement
// learning on two CPU cores within two hours. A quadruped base stands by itself and learns a
// gait in a few million control steps; a biped's balance needs orders of magnitude more
// samples than two cores give in that time. The upper body, the camera and the discrete
// command interface (walk, sidestep, turn, squat) are the seed's.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace vla::sim::loco {

constexpr int kLegJoints = 12;   // per leg: hip abduction, hip pitch, knee (FL, FR, HL, HR)
constexpr int kUpperJoints = 8;  // waist yaw, waist pitch, per arm: shoulder pitch, roll, elbow
constexpr int kGrippers = 2;     // left, right: 1 = open, 0 = closed

// Leg joint names in actuator order ("fl_hip_abd", "fl_hip_pitch", "fl_knee", "fr_…", …).
const std::vector<std::string>& leg_joint_names();
// "waist_yaw", "waist_pitch", "l_shoulder_pitch", "l_shoulder_roll", "l_elbow", "r_…".
const std::vector<std::string>& upper_joint_names();

// Standing pose of the legs (rad): every leg's hip pitch and knee bent so the base stands at
// kStandHeightM.
const std::array<double, kLegJoints>& default_leg_pose();
// Upper body at rest: arms down at the sides, bent a little, waist straight.
const std::array<double, kUpperJoints>& default_upper_pose();
// Joint ranges (rad), as in the model.
const std::array<std::array<double, 2>, kLegJoints>& leg_joint_ranges();
const std::array<std::array<double, 2>, kUpperJoints>& upper_joint_ranges();

constexpr double kThighM = 0.2, kShankM = 0.2;  // leg segments
constexpr double kFootM = 0.022;                // foot sphere radius
constexpr double kFingerOpenM = 0.045;          // each finger's travel
constexpr double kStandHeightM = 0.36;          // base centre above the floor in the default pose
constexpr double kMinStanceM = 0.24;            // deepest squat the stance command asks for
constexpr double kMaxStanceM = 0.38;
constexpr double kFallHeightM = 0.14;  // base centre below this: fallen

// The robot's MJCF: <default> classes, then one <body name="base"> (a free joint at `x y`,
// standing) to place inside <worldbody>, then its <actuator> and <equality> elements.
struct RobotXml {
  std::string defaults;
  std::string body;
  std::string actuators;
  std::string equality;
};
RobotXml robot_xml(double x, double y, double yaw_rad);

}  // namespace vla::sim::loco
