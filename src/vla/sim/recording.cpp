#include "vla/sim/recording.h"

#include "vla/core/error.h"

namespace vla::sim {

nlohmann::json Recording::env_kwargs(const EnvOptions&) const {
  return nlohmann::json::object();
}

ActionInterface Recording::default_interface(const World& world) const {
  const auto& actions = world.features().actions;
  if (actions.empty()) {
    throw Error(ErrorCategory::kInternal, "the " + world.name() + " world takes no actions");
  }
  return actions.front().interface;
}

ActionLabel Recording::label(const Env&, ActionInterface, const Action& action) const {
  return {action.values, action.text, {}};
}

const Recording& World::recording() const {
  static const Recording plain;
  return plain;
}

}  // namespace vla::sim
