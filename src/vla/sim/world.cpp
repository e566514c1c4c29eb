#include "vla/sim/world.h"

#include <algorithm>

#include "vla/core/error.h"

namespace vla::sim {

bool Features::takes(ActionInterface interface) const {
  return std::any_of(actions.begin(), actions.end(),
                     [&](const ActionSpace& a) { return a.interface == interface; });
}

const ActionSpace& Features::action(ActionInterface interface) const {
  for (const auto& a : actions) {
    if (a.interface == interface) return a;
  }
  std::string known;
  for (const auto& a : actions) known += (known.empty() ? "" : ", ") + to_string(a.interface);
  throw_invalid_argument("this world takes no " + to_string(interface) +
                         " actions; it takes: " + known);
}

void World::check_target(const std::string& target) const {
  const std::vector<std::string> known = targets();
  if (std::find(known.begin(), known.end(), target) != known.end()) return;
  std::string names;
  for (const auto& t : known) names += (names.empty() ? "" : ", ") + t;
  throw_invalid_argument("unknown " + name() + " target '" + target + "'; known: " + names);
}

}  // namespace vla::sim
