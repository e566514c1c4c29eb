// The one vocabulary of observation and action keys, shared by datasets, checkpoints, the
// runtime and the server, so that all of them agree on names without glue code.
#pragma once

#include <string>
#include <string_view>

namespace vla::keys {

inline constexpr std::string_view kImagePrefix = "observation.images.";  // + camera name
inline constexpr std::string_view kState = "observation.state";
inline constexpr std::string_view kAudio = "observation.audio";
inline constexpr std::string_view kInstruction = "observation.instruction";
inline constexpr std::string_view kAction = "action";

// "front" -> "observation.images.front"
inline std::string image_key(std::string_view camera) {
  return std::string(kImagePrefix) + std::string(camera);
}

}  // namespace vla::keys
