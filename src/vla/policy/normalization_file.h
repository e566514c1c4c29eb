// normalization.json: the checkpoint's normalizer statistics again, as readable JSON
// ({"action": {"mode", "mean", "std", "min", "max", "q01", "q99"}, "state": {...}}), written by
// Policy::save next to model.safetensors. model.safetensors is what the policy runs on; this file
// is for people and tools. Because it is the copy a person would edit, Policy::load checks it
// against the loaded buffers and refuses a checkpoint whose file is missing or disagrees, instead
// of silently running on statistics other than the ones the file shows.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "vla/policy/normalizer.h"

namespace vla::policy {

// `normalizers`: ("action" | "state", the model's normalizer) for each one the model has.
// Throws vla::Error (bad file) naming the file and the first field that is missing or differs
// (e.g. "action.std[0] is 0, model.safetensors holds 0.237855").
void check_normalization_file(
    const std::filesystem::path& file,
    const std::vector<std::pair<std::string, const NormalizerImpl*>>& normalizers);

}  // namespace vla::policy
