// The built-in worlds, listed explicitly in registry.cpp, one line each (no static-initializer
// registration, which the linker drops from static libraries). Adding a world: see
// docs/howto-add-world.md.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vla/sim/env.h"
#include "vla/sim/world.h"

namespace vla::sim {

// Names of the built-in worlds, in registry order, e.g. {"nav", "tabletop"}.
std::vector<std::string> world_names();

// The world's descriptor; throws vla::Error (invalid argument) listing the known worlds.
const World& find_world(const std::string& name);

// find_world(world).make_env() with the world's defaults.
std::unique_ptr<Env> make_env(const std::string& world);

}  // namespace vla::sim
