// The `probe` world: test-only, the smallest world that exercises every part of sim::World —
// a pointer on a 2 m × 2 m plane moved by per-step deltas [dx, dy] (m) toward the "left" or
// "right" mark, seen by one software-rendered camera. It exists to prove that a world is a
// plugin (this folder plus one registry line, nothing else), and is built only with the CMake
// option VLA_TEST_WORLDS (on by default; off for release builds).
#pragma once

#include "vla/sim/world.h"

namespace vla::sim::probe {

const World& probe_world();

}  // namespace vla::sim::probe
