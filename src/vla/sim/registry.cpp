#include "vla/sim/registry.h"

#include "vla/core/error.h"
#include "vla/sim/worlds/loco/loco_world.h"
#include "vla/sim/worlds/nav/nav_world.h"
#include "vla/sim/worlds/tabletop/tabletop_world.h"
#if VLA_TEST_WORLDS
#include "vla/sim/worlds/probe/probe_world.h"
#endif

namespace vla::sim {
namespace {

using WorldGetter = const World& (*)();

// One line per world.
const std::vector<WorldGetter>& worlds() {
  static const std::vector<WorldGetter> list = {
    &nav::nav_world,
    &tabletop::tabletop_world,
    &loco::loco_world,
#if VLA_TEST_WORLDS
    &probe::probe_world,  // test-only (CMake option VLA_TEST_WORLDS)
#endif
  };
  return list;
}

}  // namespace

std::vector<std::string> world_names() {
  std::vector<std::string> names;
  for (WorldGetter get : worlds()) names.push_back(get().name());
  return names;
}

const World& find_world(const std::string& name) {
  for (WorldGetter get : worlds()) {
    if (get().name() == name) return get();
  }
  std::string known;
  for (const auto& n : world_names()) known += (known.empty() ? "" : ", ") + n;
  throw_invalid_argument("unknown world '" + name + "'; known: " + known);
}

std::unique_ptr<Env> make_env(const std::string& world) {
  return find_world(world).make_env(EnvOptions{});
}

}  // namespace vla::sim
