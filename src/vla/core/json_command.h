// JsonCommand: seed 001's robot command, one type with one parser and one printer for every
// module (the JSON head and its votes, eval, the runtime's safety layer, the nav world, the
// recorders):
//   {"action": "move",   "params": {"distance": 1.5}}                      metres, forward
//   {"action": "rotate", "params": {"angle": 10, "is_clockwise": false}}   degrees
// The value keeps degrees, as the text does; the radian accessors convert. Torch-free.
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace vla {

// A longer move or a larger turn is rejected, not clipped. The defaults are the nav world's.
struct JsonCommandLimits {
  double max_distance_m = 5.0;
  double max_angle_deg = 180.0;
};

struct JsonCommand {
  enum class Kind { kMove, kRotate };
  Kind kind = Kind::kMove;
  double distance_m = 0.0;    // kMove: metres forward, >= 0
  double angle_deg = 0.0;     // kRotate: degrees, >= 0 (the magnitude)
  bool is_clockwise = false;  // kRotate: seen from above; false = counter-clockwise = left

  static JsonCommand move(double distance_m) { return {Kind::kMove, distance_m, 0.0, false}; }
  static JsonCommand rotate(double angle_deg, bool is_clockwise) {
    return {Kind::kRotate, 0.0, angle_deg, is_clockwise};
  }

  // Signed yaw change in radians, CCW positive (0 for a move): what the drive controller turns.
  double signed_angle_rad() const;
  // (distance m, signed angle rad), CCW positive: seed 001's polar coordinate, which the votes,
  // the JSON head's action row and the offline metrics use. Its angle is angle_deg·π/180 while
  // signed_angle_rad() is angle_deg·(π/180); the two can differ in the last bit, and each keeps
  // the rounding its users always had (recorded trajectories and reports stay byte-identical).
  std::pair<double, double> signature() const;
  // "move 0.0": seed 001's stop (the policy says it has arrived).
  bool is_stop() const { return kind == Kind::kMove && distance_m == 0.0; }

  // The canonical text, as in seed 001's CSV and every recorded label: distance rounded to
  // 0.01 m with at least one decimal ("1.92", "1.9", "0.0"), the angle in whole degrees when
  // integral ("30") and otherwise like a distance ("12.5"), booleans lower-case.
  std::string to_json_text() const;

  friend bool operator==(const JsonCommand&, const JsonCommand&) = default;
};

struct JsonCommandParse {
  std::optional<JsonCommand> command;  // set when valid
  std::string reason;                  // why it was rejected, when not
};

// Parses and schema-checks a command: bad JSON, a non-object, unknown or missing keys, wrong
// value types, negative or non-finite numbers are rejected with a reason, and with `limits` a
// move or turn beyond them. Never throws: a policy's output is data, a rejection an outcome.
JsonCommandParse parse_json_command(const std::string& text,
                                    const std::optional<JsonCommandLimits>& limits = std::nullopt);

// `text` with a move longer than max_m shortened to max_m (max_m <= 0: no limit); anything else
// unchanged: a rotation, invalid text, and a move beyond the default JsonCommandLimits (which
// the env then rejects and counts). A receding-horizon executor (vla eval --max-move, DAgger
// recording) runs a long move in parts and asks the policy again in between.
std::string shorten_move(const std::string& text, double max_m);

}  // namespace vla
