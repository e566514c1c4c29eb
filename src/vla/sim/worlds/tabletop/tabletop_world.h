// The `tabletop` world's descriptor (sim/world.h): the 6-DoF arm at a table, its task
// families, instruction templates, the overhead and front cameras, the arm interfaces, the
// scripted expert, the task detectors as success rule and a top-down scene of table and arm.
#pragma once

#include "vla/sim/world.h"

namespace vla::sim::tabletop {

const World& tabletop_world();

}  // namespace vla::sim::tabletop
