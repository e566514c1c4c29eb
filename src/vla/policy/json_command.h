// The seed-001 robot command as text and as a value:
//   {"action": "move", "params": {"distance": 1.5}}
//   {"action": "rotate", "params": {"angle": 10, "is_clockwise": false}}
// Degrees stay at this boundary (seed 001 uses them); signature() converts to radians.
// Torch-free so that eval, runtime and server can use it without libtorch.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vla::policy {

struct JsonCommand {
  enum class Kind { kMove, kRotate };
  Kind kind = Kind::kMove;
  double distance_m = 0.0;    // move only, metres forward
  double angle_deg = 0.0;     // rotate only, degrees (non-negative)
  bool is_clockwise = false;  // rotate only

  // (distance m, signed angle rad): counter-clockwise positive, as seed 001's polar coordinate.
  std::pair<double, double> signature() const;
  std::string to_json_text() const;  // the canonical text the grammar accepts
  // "move 0.0": seed 001's stop (the policy says it has arrived).
  bool is_stop() const { return kind == Kind::kMove && distance_m == 0.0; }
  friend bool operator==(const JsonCommand&, const JsonCommand&) = default;
};

// Parses and schema-checks a command; std::nullopt when the text is not a valid command (bad
// JSON, unknown action, missing/extra keys, wrong value types, negative values).
std::optional<JsonCommand> parse_command(const std::string& text);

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
