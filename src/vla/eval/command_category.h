// The seed-001 label categories of a JSON command (Table 4.1 plus "stop"), read from the command
// itself so predictions and labels are classified by one rule:
//   rotate counter-clockwise by >= 20°  → not_visible  (the search turn is 30°)
//   rotate counter-clockwise by < 20°   → left         (10°)
//   rotate clockwise                    → right        (10°)
//   move by more than 0 m               → centre       (drive to the target)
//   move by 0 m                         → stop
// The 20° threshold splits the two counter-clockwise labels (10° and 30°) in the middle.
#pragma once

#include <array>
#include <string>

#include "vla/policy/json_command.h"

namespace vla::eval {

inline constexpr std::array<const char*, 5> kCommandCategories = {"not_visible", "left", "right",
                                                                  "centre", "stop"};

// One of kCommandCategories.
std::string command_category(const policy::JsonCommand& command);

}  // namespace vla::eval
