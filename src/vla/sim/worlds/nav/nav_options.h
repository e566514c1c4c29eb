// The nav world's NavConfig for generic EnvOptions (sim/world.h): the world's make_env and its
// recording (nav_recording.h) build the same config from the same options.
#pragma once

#include "vla/sim/world.h"
#include "vla/sim/worlds/nav/nav_env.h"

namespace vla::sim::nav {

// NavConfig defaults overridden by `options`; EnvOptions::settings may name
// "max_command_steps" and "stop_radius_m". Throws vla::Error (invalid argument) for any other.
NavConfig nav_config(const EnvOptions& options);

}  // namespace vla::sim::nav
