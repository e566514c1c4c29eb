// The tabletop world's TabletopConfig for generic EnvOptions (sim/world.h): the world's
// make_env and its recording (tabletop_recording.h) build the same config from the same options.
#pragma once

#include "vla/sim/world.h"
#include "vla/sim/worlds/tabletop/tabletop_env.h"

namespace vla::sim::tabletop {

// TabletopConfig defaults overridden by `options`; EnvOptions::settings may name
// "bell_episode_s" and "max_episode_s". Throws vla::Error (invalid argument) for any other.
TabletopConfig tabletop_config(const EnvOptions& options);

}  // namespace vla::sim::tabletop
