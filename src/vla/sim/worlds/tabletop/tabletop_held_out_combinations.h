// Held-out object–attribute combinations (SimplerEnv-Instruct's novel compositions): a fixed set
// of (kind, colour) pairs no training scene ever shows, so a policy evaluated on them has never
// seen, say, an orange cube, although it has seen orange things and cubes of other colours.
//
// Contract:
//  * Every scene an episode runs in goes through episode_scene(seed, family). For every family
//    but kNovelComboFamily it holds none of the pairs: objects that sample_scene() gave one are
//    recoloured, deterministically, to the next palette colour that is neither held out for
//    their kind nor worn by another object of the same kind (so cube and cylinder colours stay
//    distinct). The recorders reset the env, so no recorded episode shows a held-out pair.
//  * For kNovelComboFamily the scene is the excluded one with exactly one graspable object
//    recoloured into a held-out pair (chosen by the seed); nothing else has one.
//  * Only the geometry-free colour fields change: positions, sizes and yaw are sample_scene's.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vla/sim/worlds/tabletop/tabletop_scene.h"

namespace vla::sim::tabletop {

struct KindColour {
  std::string kind, colour;
  bool operator==(const KindColour&) const = default;
};

// The family whose scenes show one held-out pair (an evaluation-only family).
inline constexpr const char* kNovelComboFamily = "novel_combo";

// The held-out pairs: one per graspable kind.
const std::vector<KindColour>& held_out_combinations();
bool is_held_out_combination(const std::string& kind, const std::string& colour);
// Indices of the objects that show a held-out pair.
std::vector<int> held_out_objects(const TabletopScene& scene);

// Recolours every object showing a held-out pair (see the contract).
void exclude_held_out_combinations(TabletopScene& scene);
// Recolours one graspable object into its kind's held-out pair and returns its index, or -1
// when no object can take one (never with sample_scene's scenes). Call on an excluded scene.
int introduce_held_out_combination(TabletopScene& scene, std::uint64_t seed);

// sample_scene(seed), thinned to `graspables` objects (keep_graspables; 0 keeps all), then
// excluded, or for kNovelComboFamily given one held-out pair.
TabletopScene episode_scene(std::uint64_t seed, const std::string& family, int graspables = 0);

}  // namespace vla::sim::tabletop
