#include "vla/sim/env.h"

#include "vla/core/error.h"

namespace vla::sim {

std::string to_string(ActionInterface interface) {
  switch (interface) {
    case ActionInterface::kJsonCommand:
      return "json";
    case ActionInterface::kTwist:
      return "twist";
    case ActionInterface::kJointPosition:
      return "joint_position";
    case ActionInterface::kJointDelta:
      return "joint_delta";
    case ActionInterface::kEndEffectorDelta:
      return "ee_delta";
    case ActionInterface::kLocoCommand:
      return "loco_command";
  }
  return "?";
}

ActionInterface parse_action_interface(const std::string& name) {
  for (ActionInterface i : {ActionInterface::kJsonCommand, ActionInterface::kTwist,
                            ActionInterface::kJointPosition, ActionInterface::kJointDelta,
                            ActionInterface::kEndEffectorDelta, ActionInterface::kLocoCommand}) {
    if (to_string(i) == name) return i;
  }
  throw_invalid_argument("unknown action interface '" + name +
                         "'; known: json, twist, joint_position, joint_delta, ee_delta, "
                         "loco_command");
}

}  // namespace vla::sim

namespace vla::sim {

void Env::inject_sound(const std::string& kind, double) {
  throw Error(ErrorCategory::kUnsupported,
              "this world has no microphone: it cannot play a '" + kind +
                  "' sound (worlds with sound: those whose features list audio, e.g. tabletop's "
                  "bell family)");
}

}  // namespace vla::sim
