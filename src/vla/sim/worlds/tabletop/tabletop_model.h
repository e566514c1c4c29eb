// MJCF for the `tabletop` world: the table, the 6-DoF arm with its parallel gripper, the
// cameras, and one episode's objects (free bodies, so the arm can push, lift and drop them).
//
// Object sizes and counts change between episodes, so the model is generated from the episode's
// TabletopScene and compiled at every reset (a few milliseconds; cheaper than a pool of hidden
// objects with resized geoms, and every geom's inertia stays right).
#pragma once

#include <array>
#include <string>

#include "vla/sim/worlds/tabletop/tabletop_scene.h"

namespace vla::sim::tabletop {

// Per-episode lighting and table look (drawn by the env from the seed).
struct Appearance {
  std::array<double, 3> light_pos = {0.3, 0.1, 1.6};
  std::array<double, 3> light_diffuse = {0.7, 0.7, 0.7};
  double ambient = 0.3;
  std::array<double, 3> table_rgb = {0.72, 0.6, 0.45};
};

struct TabletopModelOptions {
  double timestep_s = 0.002;
  int offscreen_width = 640;  // renderer buffers must fit in these
  int offscreen_height = 480;
  double fovy_deg = 55.0;  // overhead and front cameras
  Appearance appearance;
};

std::string tabletop_model_xml(const TabletopScene& scene, const TabletopModelOptions& options);

// Names the env looks up.
inline constexpr const char* kOverheadCamera = "overhead";
inline constexpr const char* kFrontCamera = "front";
inline constexpr const char* kWristCamera = "wrist";
inline constexpr const char* kTcpSite = "tcp";
inline constexpr const char* kFingerLeftJoint = "finger_left";
inline constexpr const char* kFingerRightJoint = "finger_right";
inline constexpr const char* kFingerLeftGeom = "finger_left_pad";
inline constexpr const char* kFingerRightGeom = "finger_right_pad";
inline constexpr const char* kPalmGeom = "palm";         // collides, with the pads
inline constexpr const char* kWristGeom = "wrist_body";  // and this wrist link
inline constexpr const char* kTableGeom = "table_top";
// Actuators: "motor_<joint name>" for the arm, "finger_left_servo"/"finger_right_servo".
std::string arm_motor_name(int joint);

}  // namespace vla::sim::tabletop
