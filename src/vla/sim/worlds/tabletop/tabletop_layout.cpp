#include "vla/sim/worlds/tabletop/tabletop_layout.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vla/core/error.h"
#include "vla/core/rng.h"

namespace vla::sim::tabletop {
namespace {

// Sponge footprint: size_m is its length, the width is this fraction of it.
constexpr double kSpongeWidthRatio = 0.62;

// Picks `n` distinct palette indices.
std::vector<int> distinct_colours(Rng& rng, int n) {
  std::vector<int> all(palette().size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  for (int i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(rng.uniform_int(i, static_cast<int>(all.size()) - 1));
    std::swap(all[static_cast<std::size_t>(i)], all[j]);
  }
  all.resize(static_cast<std::size_t>(n));
  return all;
}

// `n` sizes in [lo, hi] at least `gap` apart (so "the biggest" is always visible), shuffled.
std::vector<double> distinct_sizes(Rng& rng, int n, double lo, double hi, double gap) {
  std::vector<double> sizes;
  for (int attempt = 0; attempt < 200 && static_cast<int>(sizes.size()) < n; ++attempt) {
    const double s = rng.uniform(lo, hi);
    bool ok = true;
    for (double t : sizes) ok = ok && std::abs(s - t) >= gap;
    if (ok) sizes.push_back(s);
  }
  // Fallback (never hit with the ranges used here): evenly spaced.
  while (static_cast<int>(sizes.size()) < n) {
    sizes.push_back(lo + (hi - lo) * static_cast<double>(sizes.size()) / std::max(1, n - 1));
  }
  return sizes;
}

TabletopObject make_object(const std::string& name, const char* kind, int colour, Rng& rng) {
  TabletopObject o;
  o.name = name;
  o.kind = kind;
  const NamedColor& c = palette()[static_cast<std::size_t>(colour)];
  o.color = c.name;
  for (int i = 0; i < 3; ++i) o.rgb[i] = std::clamp(c.rgb[i] + rng.uniform(-0.04, 0.04), 0.0, 1.0);
  return o;
}

}  // namespace

static bool place_all(TabletopScene& scene, const ReachRegion& ws, Rng& rng);

const std::vector<NamedColor>& palette() {
  static const std::vector<NamedColor> colours = {
      {"red", {0.85, 0.12, 0.1}},    {"green", {0.15, 0.7, 0.2}},   {"blue", {0.12, 0.3, 0.85}},
      {"yellow", {0.95, 0.85, 0.1}}, {"orange", {0.95, 0.5, 0.08}}, {"purple", {0.55, 0.2, 0.7}},
      {"white", {0.93, 0.93, 0.92}}, {"black", {0.08, 0.08, 0.09}},
  };
  return colours;
}

const ArmSpec& arm_spec() {
  static const ArmSpec spec;
  return spec;
}

const ReachRegion& reach_region() {
  static const ReachRegion ws;
  return ws;
}

bool ReachRegion::contains(double x, double y, double margin) const {
  const double r = std::hypot(x, y);
  const double bearing = std::atan2(y, x);
  return r >= r0 + margin && r <= r1 - margin && std::abs(bearing) <= max_bearing;
}

double footprint_radius(const TabletopObject& o) {
  if (o.kind == kCube || o.kind == kBin) return o.size_m * std::numbers::sqrt2 / 2;
  if (o.kind == kSponge) return 0.5 * o.size_m * std::hypot(1.0, kSpongeWidthRatio);
  return o.size_m / 2;
}

double sponge_width(const TabletopObject& sponge) {
  return sponge.size_m * kSpongeWidthRatio;
}

TabletopScene sample_scene(std::uint64_t seed) {
  Rng rng(mix_seed(seed, 0x7461626C65));  // "table"
  TabletopScene scene;
  const int n_cubes = static_cast<int>(rng.uniform_int(2, 4));
  const int n_cylinders = static_cast<int>(rng.uniform_int(1, 3));
  const int n_colours = static_cast<int>(palette().size());
  auto any_colour = [&] { return static_cast<int>(rng.uniform_int(0, n_colours - 1)); };

  TabletopObject bin = make_object("bin", kBin, any_colour(), rng);
  bin.size_m = kBinOuter;
  bin.height_m = kBinHeight;
  TabletopObject bowl = make_object("bowl", kBowl, any_colour(), rng);
  bowl.size_m = kBowlDiameter * rng.uniform(0.95, 1.05);
  bowl.height_m = kBowlHeight;
  TabletopObject tape = make_object("tape", kTape, any_colour(), rng);
  tape.size_m = rng.uniform(0.055, 0.065);
  tape.height_m = rng.uniform(0.024, 0.03);
  TabletopObject sponge = make_object("sponge", kSponge, any_colour(), rng);
  sponge.size_m = rng.uniform(0.085, 0.095);
  sponge.height_m = rng.uniform(0.025, 0.032);
  scene.objects = {bin, bowl, tape, sponge};

  const std::vector<int> cube_colours = distinct_colours(rng, n_cubes);
  const std::vector<double> cube_sizes = distinct_sizes(rng, n_cubes, 0.03, 0.05, 0.006);
  for (int i = 0; i < n_cubes; ++i) {
    TabletopObject c = make_object("cube_" + std::to_string(i), kCube,
                                   cube_colours[static_cast<std::size_t>(i)], rng);
    c.size_m = c.height_m = cube_sizes[static_cast<std::size_t>(i)];
    scene.objects.push_back(c);
  }
  const std::vector<int> cylinder_colours = distinct_colours(rng, n_cylinders);
  const std::vector<double> cylinder_sizes = distinct_sizes(rng, n_cylinders, 0.03, 0.05, 0.006);
  for (int i = 0; i < n_cylinders; ++i) {
    TabletopObject c = make_object("cylinder_" + std::to_string(i), kCylinder,
                                   cylinder_colours[static_cast<std::size_t>(i)], rng);
    c.size_m = cylinder_sizes[static_cast<std::size_t>(i)];
    c.height_m = rng.uniform(0.04, 0.065);
    scene.objects.push_back(c);
  }

  // Rejection sampling, biggest first. Containers stay a little inside the workspace so the
  // arm can reach over them and push the bowl; everything keeps a gap to its neighbours.
  const ReachRegion& ws = reach_region();
  for (int round = 0; round < 50; ++round) {
    if (place_all(scene, ws, rng)) return scene;
  }
  throw Error(ErrorCategory::kInternal,
              "tabletop: could not place the scene for seed " + std::to_string(seed));
}

TabletopScene keep_graspables(TabletopScene scene, int graspables, std::uint64_t seed) {
  if (graspables < 0) {
    throw Error(ErrorCategory::kInvalidArgument,
                "tabletop: graspables must be >= 0 (0 keeps every object), got " +
                    std::to_string(graspables));
  }
  std::vector<std::size_t> candidates;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (scene.objects[i].graspable()) candidates.push_back(i);
  }
  if (graspables == 0 || static_cast<std::size_t>(graspables) >= candidates.size()) return scene;
  Rng rng(mix_seed(seed, 0x7370617273ULL));                  // "spars"
  for (std::size_t i = 0; i + 1 < candidates.size(); ++i) {  // Fisher–Yates
    const auto j = static_cast<std::size_t>(
        rng.uniform_int(static_cast<int>(i), static_cast<int>(candidates.size()) - 1));
    std::swap(candidates[i], candidates[j]);
  }
  std::vector<bool> drop(scene.objects.size(), false);
  for (std::size_t k = static_cast<std::size_t>(graspables); k < candidates.size(); ++k) {
    drop[candidates[k]] = true;
  }
  std::vector<TabletopObject> kept;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (!drop[i]) kept.push_back(std::move(scene.objects[i]));
  }
  scene.objects = std::move(kept);
  return scene;
}

static bool place_all(TabletopScene& scene, const ReachRegion& ws, Rng& rng) {
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    TabletopObject& o = scene.objects[i];
    const double r = footprint_radius(o);
    const bool container = !o.graspable();
    bool placed = false;
    for (int attempt = 0; attempt < 2000 && !placed; ++attempt) {
      const double radius = rng.uniform(ws.r0, ws.r1);
      const double bearing = rng.uniform(-ws.max_bearing, ws.max_bearing);
      const double x = radius * std::cos(bearing), y = radius * std::sin(bearing);
      const double margin = container ? (o.kind == kBowl ? 0.09 : 0.04) : 0.0;
      if (!ws.contains(x, y, margin)) continue;
      if (container && std::hypot(x, y) + r > ws.r1 + 0.02) continue;
      bool clash = false;
      for (std::size_t j = 0; j < i && !clash; ++j) {
        const TabletopObject& other = scene.objects[j];
        const double gap = (container || !other.graspable()) ? 0.045 : 0.03;
        clash = std::hypot(x - other.position[0], y - other.position[1]) <
                r + footprint_radius(other) + gap;
      }
      if (clash) continue;
      o.position = {x, y, o.height_m / 2};
      o.yaw_rad = rng.uniform(-std::numbers::pi, std::numbers::pi);
      placed = true;
    }
    if (!placed) return false;
  }
  return true;
}

}  // namespace vla::sim::tabletop
