// Resuming a recording is safe only with the settings it was started with: a re-run with others
// would leave one folder holding two datasets under one description. Every resumable recorder
// (expert and DAgger episodes, JSON DAgger frames, scene QA) stores its settings as JSON and
// checks them here before it writes anything.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

namespace vla::collect {

// Throws vla::Error (bad config) when `stored` (the recording's settings) and `wanted` (this
// run's) differ in any key; objects are compared key by key. A key missing from `stored` takes
// its value from `absent` (what recordings from before that key was stored were made with). The
// message names `dir`, each differing setting as a dotted path with both values, and the fix.
void check_same_settings(const std::filesystem::path& dir, nlohmann::json stored,
                         const nlohmann::json& wanted,
                         const nlohmann::json& absent = nlohmann::json::object());

}  // namespace vla::collect
