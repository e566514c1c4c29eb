// Small helpers the tabletop language files share: an object by index and a seeded choice from
// a list. Header-only because they are two lines each.
#pragma once

#include <cstdint>
#include <vector>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/tabletop/tabletop_scene.h"

namespace vla::sim::tabletop {

inline const TabletopObject& object_at(const TabletopScene& scene, int i) {
  return scene.objects[static_cast<std::size_t>(i)];
}

// A uniform choice; an empty list is a bug in the caller (ErrorCategory::kInternal).
template <typename T>
const T& choose(const std::vector<T>& items, Rng& rng) {
  if (items.empty()) throw Error(ErrorCategory::kInternal, "tabletop: choice from an empty list");
  return items[static_cast<std::size_t>(
      rng.uniform_int(0, static_cast<std::int64_t>(items.size()) - 1))];
}

}  // namespace vla::sim::tabletop
