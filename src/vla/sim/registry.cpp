#include "vla/sim/registry.h"

#include "vla/core/error.h"
#include "vla/sim/worlds/nav/nav_env.h"
#include "vla/sim/worlds/tabletop/tabletop_env.h"

namespace vla::sim {

std::vector<std::string> world_names() {
  return {"nav", "tabletop"};
}

std::unique_ptr<Env> make_env(const std::string& world) {
  if (world == "nav") return std::make_unique<nav::NavEnv>();
  if (world == "tabletop") return std::make_unique<tabletop::TabletopEnv>();
  std::string known;
  for (const auto& name : world_names()) known += (known.empty() ? "" : ", ") + name;
  throw_invalid_argument("unknown world '" + world + "'; known: " + known);
}

}  // namespace vla::sim
