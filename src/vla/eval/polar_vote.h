// Seed 001 §4.5 prediction handling: each of the k sampled texts becomes a polar coordinate
// (validate_and_get_polar_coord), and the most frequent coordinate wins (majority vote).
//
// Validity follows the seed: the text must be a schema-valid command (parse_json_command)
// and, when `require_label_keys`, carry every parameter key of the label — with the strict
// schema that means the same action kind as the label. An invalid prediction becomes [0, 0]
// ("the robot does not move") and still votes, as in the seed; so k broken samples elect [0, 0].
// Unlike policy::majority_vote (which drops invalid samples), this is the offline protocol.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "vla/core/json_command.h"
#include "vla/eval/pose_simulation.h"

namespace vla::eval {

struct PolarPrediction {
  Polar polar;                         // [0, 0] when invalid
  std::optional<JsonCommand> command;  // the parsed command, when schema-valid
  bool schema_valid = false;           // parses as a JSON command at all
  bool valid = false;                  // schema-valid and label-consistent
};

// The seed's polar coordinate of a command: move → (distance, 0), rotate → (0, signed angle).
Polar polar_of(const JsonCommand& command);

// `label` is the ground-truth command (already parsed: a bad label is the dataset's fault).
PolarPrediction polar_of_prediction(const std::string& text, const JsonCommand& label,
                                    bool require_label_keys = true);

// Index of the winning sample: the polar coordinate that occurs most often (compared after
// rounding to 1e-9, so "1.5" and "1.50" agree); ties go to the coordinate seen first. Throws
// vla::Error (invalid argument) when `samples` is empty.
std::size_t vote_polar(const std::vector<Polar>& samples);

}  // namespace vla::eval
