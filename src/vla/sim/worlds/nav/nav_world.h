// The `nav` world's descriptor (sim/world.h): the seed-001 ward, its targets, instructions,
// the front camera, twist and JSON-command interfaces, experts, arrival rule and map.
#pragma once

#include "vla/sim/world.h"

namespace vla::sim::nav {

const World& nav_world();

}  // namespace vla::sim::nav
