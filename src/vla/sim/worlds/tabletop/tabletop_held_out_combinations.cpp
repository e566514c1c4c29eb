#include "vla/sim/worlds/tabletop/tabletop_held_out_combinations.h"

#include <algorithm>

#include "vla/core/rng.h"
#include "vla/sim/worlds/tabletop/tabletop_layout.h"

namespace vla::sim::tabletop {
namespace {

int palette_index(const std::string& colour) {
  const auto& p = palette();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (colour == p[i].name) return static_cast<int>(i);
  }
  return 0;
}

bool colour_taken(const TabletopScene& scene, std::size_t self, const std::string& colour) {
  const TabletopObject& o = scene.objects[self];
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    if (j != self && scene.objects[j].kind == o.kind && scene.objects[j].color == colour) {
      return true;
    }
  }
  return false;
}

// Keeps the object's rendering jitter around the new palette colour.
void recolour(TabletopObject& o, int to) {
  const NamedColor& from = palette()[static_cast<std::size_t>(palette_index(o.color))];
  const NamedColor& c = palette()[static_cast<std::size_t>(to)];
  for (int k = 0; k < 3; ++k) {
    o.rgb[k] = std::clamp(c.rgb[k] + (o.rgb[k] - from.rgb[k]), 0.0, 1.0);
  }
  o.color = c.name;
}

}  // namespace

const std::vector<KindColour>& held_out_combinations() {
  // Colours every kind otherwise wears; each pair is the only gap in its kind's palette.
  static const std::vector<KindColour> pairs = {
      {kCube, "orange"}, {kCylinder, "white"}, {kTape, "green"}, {kSponge, "blue"}};
  return pairs;
}

bool is_held_out_combination(const std::string& kind, const std::string& colour) {
  const auto& pairs = held_out_combinations();
  return std::find(pairs.begin(), pairs.end(), KindColour{kind, colour}) != pairs.end();
}

std::vector<int> held_out_objects(const TabletopScene& scene) {
  std::vector<int> out;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const TabletopObject& o = scene.objects[i];
    if (o.graspable() && is_held_out_combination(o.kind, o.color)) {
      out.push_back(static_cast<int>(i));
    }
  }
  return out;
}

void exclude_held_out_combinations(TabletopScene& scene) {
  const int n = static_cast<int>(palette().size());
  for (int i : held_out_objects(scene)) {
    TabletopObject& o = scene.objects[static_cast<std::size_t>(i)];
    const int start = palette_index(o.color);
    for (int step = 1; step < n; ++step) {
      const int c = (start + step) % n;
      const std::string name = palette()[static_cast<std::size_t>(c)].name;
      if (is_held_out_combination(o.kind, name)) continue;
      if (colour_taken(scene, static_cast<std::size_t>(i), name)) continue;
      recolour(o, c);
      break;
    }
  }
}

int introduce_held_out_combination(TabletopScene& scene, std::uint64_t seed) {
  std::vector<int> candidates;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const TabletopObject& o = scene.objects[i];
    if (!o.graspable()) continue;
    for (const KindColour& p : held_out_combinations()) {
      if (p.kind == o.kind && !colour_taken(scene, i, p.colour)) {
        candidates.push_back(static_cast<int>(i));
      }
    }
  }
  if (candidates.empty()) return -1;
  Rng rng(mix_seed(seed, 0x6E6F76656CULL));  // "novel"
  const int pick = candidates[static_cast<std::size_t>(
      rng.uniform_int(0, static_cast<int>(candidates.size()) - 1))];
  TabletopObject& o = scene.objects[static_cast<std::size_t>(pick)];
  for (const KindColour& p : held_out_combinations()) {
    if (p.kind == o.kind) recolour(o, palette_index(p.colour));
  }
  return pick;
}

TabletopScene episode_scene(std::uint64_t seed, const std::string& family, int graspables) {
  TabletopScene scene = keep_graspables(sample_scene(seed), graspables, seed);
  exclude_held_out_combinations(scene);
  if (family == kNovelComboFamily) introduce_held_out_combination(scene, seed);
  return scene;
}

}  // namespace vla::sim::tabletop
