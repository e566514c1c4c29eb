// The loco world (seed 004): a legged robot with a humanoid upper body in a room with boxes,
// bags, carts, shelves and containers; bag packing, box loading and cart pushing, scored per
// subgoal; and the reinforcement-learning tasks that train its low-level controller.
#pragma once

#include "vla/sim/world.h"

namespace vla::sim::loco {

const World& loco_world();

}  // namespace vla::sim::loco
