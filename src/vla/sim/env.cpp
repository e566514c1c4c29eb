#include "vla/sim/env.h"

#include "vla/core/error.h"

namespace vla::sim {

std::string to_string(ActionInterface interface) {
  return interface == ActionInterface::kJsonCommand ? "json" : "twist";
}

ActionInterface parse_action_interface(const std::string& name) {
  if (name == "json") return ActionInterface::kJsonCommand;
  if (name == "twist") return ActionInterface::kTwist;
  throw_invalid_argument("unknown action interface '" + name + "'; known: json, twist");
}

}  // namespace vla::sim
