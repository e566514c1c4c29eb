// A top-down map of the ward for people checking an episode: walls, furniture, the targets
// (goal ringed), the robot with its heading and camera field of view, and the path so far.
// Drawn in software from the same layout the MJCF is built from.
#pragma once

#include "vla/core/image.h"
#include "vla/sim/worlds/nav/nav_env.h"

namespace vla::sim::nav {

// `pixels_per_metre` sets the size: the whole ward is 16 m × 12 m.
Image draw_top_down_map(const NavEnv& env, double pixels_per_metre = 30.0);

}  // namespace vla::sim::nav
