// The seed-001 label categories of a JSON command (Table 4.1 plus "stop"), read from the command
// itself so predictions and labels are classified by one rule:
//   rotate counter-clockwise by >= 20°  → not_visible  (the search turn is 30°)
//   rotate counter-clockwise by < 20°   → left         (10°)
//   rotate clockwise                    → right        (10°)
//   move by more than 0 m               → centre       (drive to the target)
//   move by 0 m                         → stop
// The 20° threshold splits the two counter-clockwise labels (10° and 30°) in the middle.
//
// vote_category is the label-free decision of k samples: the category most samples fall in.
// The seed's polar vote (polar_vote.h) is not used for categories: it maps every sample whose
// action kind differs from the *label's* to [0, 0], so those samples pool into one coordinate
// and out-vote a correct decision whose continuous distances all differ (10 samples: 6 moves of
// 6 different lengths against 4 rotations elect [0, 0]).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "vla/core/json_command.h"

namespace vla::eval {

inline constexpr std::array<const char*, 5> kCommandCategories = {"not_visible", "left", "right",
                                                                  "centre", "stop"};

// One of kCommandCategories.
std::string command_category(const JsonCommand& command);

// Index of the sample that stands for the winning category: the category with the most samples
// (invalid samples, std::nullopt, do not vote; ties go to the category seen first), and within
// it the most frequent command signature (ties: seen first). std::nullopt when no sample is
// valid.
std::optional<std::size_t> vote_category(const std::vector<std::optional<JsonCommand>>& samples);

}  // namespace vla::eval
