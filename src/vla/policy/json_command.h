// Votes over sampled seed-001 commands (the one command type is vla::JsonCommand,
// vla/core/json_command.h): how the JSON head's k samples become the one command it sends.
// Torch-free so that eval, runtime and server can use it without libtorch.
#pragma once

#include <optional>
#include <vector>

#include "vla/core/json_command.h"

namespace vla::policy {

// Seed 001 §4.5: the index of the command whose (distance, angle) signature occurs most often;
// ties go to the signature seen first. Invalid samples (nullopt) do not vote. Returns nullopt
// when no sample is valid.
std::optional<std::size_t> majority_vote(const std::vector<std::optional<JsonCommand>>& samples);

// A vote that departs from the seed for the distance (policy.json.vote: median_distance): the
// samples vote on what to do, a stop ("move 0.0"), a move, or a rotation by one signed angle,
// ties to the choice seen first; when a move wins, the index of the move with the median
// distance (the lower middle one of an even count, the first such sample). Under the seed's
// vote the k sampled distances of a move are nearly always all different, so the first one
// wins: one draw's noise, which near a target drives the robot past it. Invalid samples do not
// vote; nullopt when no sample is valid.
std::optional<std::size_t> median_distance_vote(
    const std::vector<std::optional<JsonCommand>>& samples);

}  // namespace vla::policy
