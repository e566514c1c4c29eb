// MJCF for the `nav` world: the ward of nav_layout.h, a differential-drive robot with a front
// RGB-D camera, the furniture pool and the three targets as mocap bodies (placed per episode
// through mjData, so one compiled model serves every episode).
#pragma once

#include <string>

namespace vla::sim::nav {

struct NavModelOptions {
  double timestep_s = 0.005;  // physics step
  double fovy_deg = 60.0;     // front camera vertical field of view
  int offscreen_width = 640;  // renderer buffers must fit in these
  int offscreen_height = 480;
};

std::string nav_model_xml(const NavModelOptions& options);

// Names the env looks up.
inline constexpr const char* kRobotBody = "robot";
inline constexpr const char* kFrontCamera = "front";
inline constexpr const char* kChaseCamera = "chase";
// Hidden objects wait here, below the floor, out of every camera's view.
inline constexpr double kHiddenZ = -20.0;

}  // namespace vla::sim::nav
