// The built-in worlds, listed explicitly (no static-initializer registration, which the linker
// drops from static libraries). Adding a world: see docs/howto-add-world.md.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vla/sim/env.h"

namespace vla::sim {

// Names of the built-in worlds, e.g. {"nav"}.
std::vector<std::string> world_names();

// A world with its default config; throws vla::Error (invalid argument) listing known worlds.
std::unique_ptr<Env> make_env(const std::string& world);

}  // namespace vla::sim
