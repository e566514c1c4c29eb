// NavCommand: the seed-001 JSON command for a mobile robot, parsed and validated at the boundary.
//
//   {"action": "move",   "params": {"distance": 1.5}}                      metres, forward
//   {"action": "rotate", "params": {"angle": 10, "is_clockwise": false}}   degrees
//
// Degrees stay at this boundary (seed 001's convention); inside, everything is radians.
#pragma once

#include <optional>
#include <string>

namespace vla::sim {

struct NavCommandLimits {
  double max_distance_m = 5.0;  // a longer move is rejected, not clipped
  double max_angle_deg = 180.0;
};

struct NavCommand {
  enum class Kind { kMove, kRotate };
  Kind kind = Kind::kMove;
  double distance_m = 0.0;  // kMove: >= 0
  double angle_rad = 0.0;   // kRotate: >= 0 (the magnitude)
  bool clockwise = false;   // kRotate: seen from above; false = counter-clockwise = left

  static NavCommand move(double distance_m) { return {Kind::kMove, distance_m, 0.0, false}; }
  static NavCommand rotate_deg(double angle_deg, bool clockwise);

  // Signed yaw change in radians, CCW positive (0 for a move).
  double signed_angle_rad() const;
  // "move 0.0": seed 001's stop (the policy says it has arrived).
  bool is_stop() const { return kind == Kind::kMove && distance_m == 0.0; }
  friend bool operator==(const NavCommand&, const NavCommand&) = default;
};

struct NavCommandParse {
  std::optional<NavCommand> command;  // set when valid
  std::string reason;                 // why it was rejected, when not
};

// Never throws on bad text: a policy's output is data, and a rejected command is an outcome.
NavCommandParse parse_nav_command(const std::string& text,
                                  const NavCommandLimits& limits = NavCommandLimits{});

// The canonical text, as in seed 001's CSV: distance rounded to 0.01 m ("1.92", "1.9", "0.0"),
// angle in whole degrees when integral, booleans lower-case (valid JSON).
std::string to_json(const NavCommand& command);

// `text` with a move longer than max_m shortened to max_m (max_m <= 0: no limit); anything else,
// invalid text included, unchanged. A receding-horizon executor (vla eval --max-move, DAgger
// recording) runs a long move in parts and asks the policy again in between.
std::string shorten_move(const std::string& text, double max_m);

}  // namespace vla::sim
