// One recorded episode (data::Episode) as `vla view` sends it to the page: every per-step array
// (state, actions, extra action spaces, rewards, dones, timestamps, command texts) with the
// names of each dimension, the cameras' sizes, the sound as a waveform envelope, and the
// annotations and metadata JSON. Frames and samples themselves are served separately.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/data/episode_dataset.h"

namespace vla::serve {

inline constexpr int kWaveformBuckets = 800;

// Dimension names for `space` ("state", "actions" or "actions_<interface>") of a dataset with
// `env_args` (its env_name's world features, when that world is built in and the count fits),
// else "state[0]", "actions[1]", ...
std::vector<std::string> dimension_names(const nlohmann::json& env_args, const std::string& space,
                                         std::size_t dims);

// {min, max} per bucket over `samples` split into at most `buckets` equal runs: what a
// waveform needs to be drawn at any width up to `buckets` pixels.
std::vector<std::array<float, 2>> waveform_peaks(const std::vector<float>& samples, int buckets);

// The episode's JSON (docs/view.md, GET /v1/episode).
nlohmann::json episode_view_json(const data::Episode& episode, int index,
                                 const nlohmann::json& env_args);

}  // namespace vla::serve
