#pragma once

#include <cstdint>
#include <string_view>

namespace vla::sim::tabletop {

// FNV-1a of a name: a stream number for mix_seed that stays the same across runs and builds
// (std::hash does not promise that), so a suite task's seeds follow from its id.
inline std::uint64_t name_stream(std::string_view name) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : name) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

}  // namespace vla::sim::tabletop
