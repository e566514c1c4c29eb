// Parameter-name patterns of a stage's `trainable` list (train_config.h has the syntax):
// "re:<regex>", a glob with '*' / '?', or a plain dotted prefix ("vision" = "vision" and
// "vision.…"). Torch-free so it is testable on names alone.
#pragma once

#include <string>
#include <vector>

namespace vla::train {

// True when `name` is selected by `pattern`. Throws vla::Error (kBadConfig) for a bad regex.
bool matches_pattern(const std::string& name, const std::string& pattern);

// The names selected by any of `patterns` (all names when `patterns` is empty), in input order.
// Throws kBadConfig naming `key`[i] when a pattern selects no name at all (a typo would otherwise
// silently freeze the whole model).
std::vector<std::string> select_names(const std::vector<std::string>& names,
                                      const std::vector<std::string>& patterns,
                                      const std::string& key);

}  // namespace vla::train
