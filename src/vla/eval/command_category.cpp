#include "vla/eval/command_category.h"

namespace vla::eval {

std::string command_category(const policy::JsonCommand& c) {
  if (c.kind == policy::JsonCommand::Kind::kMove) return c.distance_m > 0.0 ? "centre" : "stop";
  if (c.is_clockwise) return "right";
  return c.angle_deg >= 20.0 ? "not_visible" : "left";
}

}  // namespace vla::eval
