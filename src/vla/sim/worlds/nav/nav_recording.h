// The nav world's Recording (sim/recording.h): env_kwargs of a nav dataset, the front camera
// with its depth in millimetres (not the 8-bit depth camera), and the JSON command's numeric
// label [is_rotate, distance_m, signed yaw change rad (CCW +)].
#pragma once

#include "vla/sim/recording.h"

namespace vla::sim::nav {

const Recording& nav_recording();

}  // namespace vla::sim::nav
