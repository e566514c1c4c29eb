// Task drafting for the instruct families (tabletop_instruct_families.h).
#include <algorithm>
#include <optional>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/tabletop/tabletop_choice.h"
#include "vla/sim/worlds/tabletop/tabletop_held_out_combinations.h"
#include "vla/sim/worlds/tabletop/tabletop_instruct_families.h"

namespace vla::sim::tabletop {
namespace {

struct Pick {
  int object = -1;
  Reference ref;
};

bool free_graspable(const TabletopScene& scene, int i) {
  return object_at(scene, i).graspable() && container_of(scene, i) < 0;
}

// Containers `object` fits in (size ≤ 0.75 × opening, as tabletop_tasks.h), with their
// plainest clear reference.
std::vector<Pick> places_for(const TabletopScene& scene, int object) {
  std::vector<Pick> out;
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    const TabletopObject& c = scene.objects[j];
    if (!is_container(c) || object_at(scene, object).size_m > 0.75 * c.size_m) continue;
    if (auto r = simplest_reference(scene, static_cast<int>(j))) {
      out.push_back({static_cast<int>(j), *r});
    }
  }
  return out;
}

[[noreturn]] void impossible(const std::string& family, const std::string& why) {
  throw_invalid_argument("tabletop: scene cannot support task family '" + family + "': " + why);
}

std::size_t choose_instruct_template(const std::string& family, InstructionSplit split, Rng& rng) {
  const std::size_t n = instruct_templates(family, InstructionSplit::kAll)->size();
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < n; ++i) {
    if (split == InstructionSplit::kAll ||
        (split == InstructionSplit::kHeldOut) == is_held_out_index(i)) {
      idx.push_back(i);
    }
  }
  return choose(idx, rng);
}

const std::string& template_at(const std::string& family, std::size_t index) {
  return (*instruct_templates(family, InstructionSplit::kAll))[index];
}

TaskStep step_of(const std::string& verb, const TabletopObject& object,
                 const TabletopObject& target) {
  TaskStep s;
  s.verb = verb;
  s.object = object.name;
  s.target = target.name;
  return s;
}

// A "put {object} in {place}" draft for one of the candidate references.
TaskDraft transfer(const TabletopScene& scene, const std::string& family,
                   const std::vector<Pick>& candidates, InstructionSplit split, Rng& rng) {
  const Pick& c = choose(candidates, rng);
  const std::vector<Pick> places = places_for(scene, c.object);
  const Pick& place = choose(places, rng);
  const std::string words =
      describe(c.ref, static_cast<int>(rng.uniform_int(0, kDescribeStyles - 1)));
  const std::string place_words = describe(place.ref, 0);
  TaskDraft d;
  d.task.family = family;
  d.task.steps = {
      step_of("pick_place", object_at(scene, c.object), object_at(scene, place.object))};
  d.template_index = choose_instruct_template(family, split, rng);
  d.task.instruction = fill_template(template_at(family, d.template_index),
                                     {{"object", words}, {"place", place_words}});
  d.mentions = {{object_at(scene, c.object).name, c.ref, words},
                {object_at(scene, place.object).name, place.ref, place_words}};
  return d;
}

// "The block that is not red", where another block is red: the negation excludes something.
TaskDraft negation(const TabletopScene& scene, InstructionSplit split, Rng& rng) {
  std::vector<Pick> picks;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const int idx = static_cast<int>(i);
    if (!free_graspable(scene, idx) || places_for(scene, idx).empty()) continue;
    for (const Reference& r : unique_references(scene, idx)) {
      if (r.form() != ReferenceForm::kNegation) continue;
      const bool excludes =
          std::any_of(scene.objects.begin(), scene.objects.end(), [&](const TabletopObject& o) {
            return o.name != scene.objects[i].name && in_category(o, r.category) &&
                   o.color == r.not_colour;
          });
      if (excludes) picks.push_back({idx, r});
    }
  }
  if (picks.empty()) impossible("negation", "no negated colour singles out an object");
  return transfer(scene, "negation", picks, split, rng);
}

// The lone object of a kind whose use is in tool_uses(), named only by that use.
TaskDraft tool_use(const TabletopScene& scene, InstructionSplit split, Rng& rng) {
  struct Option {
    int object;
    const ToolUse* use;
  };
  std::vector<Option> options;
  for (const ToolUse& u : tool_uses()) {
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const int idx = static_cast<int>(i);
      if (scene.objects[i].kind != u.kind || !free_graspable(scene, idx)) continue;
      if (!is_clear(scene, make_reference(u.kind), idx) || places_for(scene, idx).empty()) continue;
      options.push_back({idx, &u});
    }
  }
  if (options.empty()) impossible("tool_use", "no lone sponge, tape or cylinder");
  const Option& o = choose(options, rng);
  const std::vector<Pick> places = places_for(scene, o.object);
  const Pick& place = choose(places, rng);
  const std::string place_words = describe(place.ref, 0);
  TaskDraft d;
  d.task.family = "tool_use";
  d.task.steps = {
      step_of("pick_place", object_at(scene, o.object), object_at(scene, place.object))};
  d.template_index = choose_instruct_template("tool_use", split, rng);
  d.task.instruction = fill_template(template_at("tool_use", d.template_index),
                                     {{"use", choose(o.use->uses, rng)}, {"place", place_words}});
  d.mentions = {
      {object_at(scene, o.object).name, make_reference(object_at(scene, o.object).kind), ""},
      {object_at(scene, place.object).name, place.ref, place_words}};
  return d;
}

// Kind or colour + kind: the words for a tower's blocks, which must hold after things move.
std::optional<Reference> plain_words(const TabletopScene& scene, int i) {
  auto r = simplest_reference(scene, i);
  if (r && (r->form() == ReferenceForm::kKind || r->form() == ReferenceForm::kColourKind)) return r;
  return std::nullopt;
}

// A three-block tower, top → middle → bottom; the task is its first move (middle on bottom).
TaskDraft subtask(const TabletopScene& scene, InstructionSplit split, Rng& rng) {
  struct Tower {
    int top, middle, bottom;
  };
  std::vector<Tower> towers;
  const int n = static_cast<int>(scene.objects.size());
  auto block = [&](int i, bool cube_only) {
    const std::string& k = object_at(scene, i).kind;
    return free_graspable(scene, i) && (k == kCube || (!cube_only && k == kCylinder)) &&
           plain_words(scene, i).has_value();
  };
  // Stacks put a block on a cube at most 1.1× its size (tabletop_tasks.h).
  auto fits_on = [&](int a, int b) {
    return object_at(scene, a).size_m <= 1.1 * object_at(scene, b).size_m;
  };
  for (int b = 0; b < n; ++b) {
    if (!block(b, true)) continue;
    for (int m = 0; m < n; ++m) {
      if (m == b || !block(m, true) || !fits_on(m, b)) continue;
      for (int t = 0; t < n; ++t) {
        if (t != b && t != m && block(t, false) && fits_on(t, m)) towers.push_back({t, m, b});
      }
    }
  }
  if (towers.empty()) impossible("subtask", "no three blocks make a tower");
  const Tower& w = choose(towers, rng);
  const Reference rt = *plain_words(scene, w.top), rm = *plain_words(scene, w.middle),
                  rb = *plain_words(scene, w.bottom);
  const std::string top = describe(rt, 0), middle = describe(rm, 0), bottom = describe(rb, 0);
  const std::string goal =
      top + " on top of " + middle + ", and " + middle + " on top of " + bottom;
  TaskDraft d;
  d.task.family = "subtask";
  d.task.steps = {step_of("stack", object_at(scene, w.middle), object_at(scene, w.bottom))};
  d.template_index = choose_instruct_template("subtask", split, rng);
  d.task.instruction = fill_template(template_at("subtask", d.template_index), {{"goal", goal}});
  d.mentions = {{object_at(scene, w.top).name, rt, top},
                {object_at(scene, w.middle).name, rm, middle},
                {object_at(scene, w.bottom).name, rb, bottom}};
  return d;
}

// The object in a held-out (kind, colour) pair, by exactly those words.
TaskDraft novel_combo(const TabletopScene& scene, InstructionSplit split, Rng& rng) {
  std::vector<Pick> picks;
  for (int i : held_out_objects(scene)) {
    const Reference r = make_reference(object_at(scene, i).kind, object_at(scene, i).color);
    if (free_graspable(scene, i) && is_clear(scene, r, i) && !places_for(scene, i).empty()) {
      picks.push_back({i, r});
    }
  }
  if (picks.empty()) {
    impossible(kNovelComboFamily, "no object shows a held-out combination (use episode_scene)");
  }
  return transfer(scene, kNovelComboFamily, picks, split, rng);
}

}  // namespace

TaskDraft draft_instruct_task(const TabletopScene& scene, const std::string& family,
                              std::uint64_t seed, InstructionSplit split, const TaskOptions&) {
  const auto& f = instruct_families();
  const auto at_family = std::find(f.begin(), f.end(), family);
  if (at_family == f.end()) {
    throw_invalid_argument("tabletop: '" + family + "' is not an instruct family");
  }
  Rng rng(mix_seed(seed, 0x1A57C700u + static_cast<std::uint64_t>(at_family - f.begin())));
  if (family == "negation") return negation(scene, split, rng);
  if (family == "tool_use") return tool_use(scene, split, rng);
  if (family == "subtask") return subtask(scene, split, rng);
  return novel_combo(scene, split, rng);
}

}  // namespace vla::sim::tabletop
