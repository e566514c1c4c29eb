// The loco world's MJCF: a room with the robot (loco_robot.h) and the props of one episode
// (loco_layout.h), or the robot alone on an open floor for training its low-level controller.
#pragma once

#include <string>

namespace vla::sim::loco {

struct LocoScene;  // loco_layout.h

struct LocoModelOptions {
  double timestep_s = 0.004;  // 250 Hz physics: five steps per 50 Hz controller period
  int offscreen_width = 256, offscreen_height = 256;
};

// The robot alone on a flat floor (no walls, no props, no lights beyond the headlight).
std::string gait_model_xml(const LocoModelOptions& options);
// The room, its props and the robot at the scene's start pose.
std::string scene_model_xml(const LocoScene& scene, const LocoModelOptions& options);

}  // namespace vla::sim::loco
