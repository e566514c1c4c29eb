// A small built-in scene for toolchain checks (`vla render`, the renderer tests): a few lit,
// coloured objects on a checker floor, seen by the camera "main".
#pragma once

#include <string>

namespace vla::sim {

// MJCF text; the offscreen buffer is at least `max_width` x `max_height`.
std::string smoke_scene_xml(int max_width = 640, int max_height = 480);

inline constexpr const char* kSmokeCamera = "main";

}  // namespace vla::sim
