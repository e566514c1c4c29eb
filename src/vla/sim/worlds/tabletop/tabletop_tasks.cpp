#include "vla/sim/worlds/tabletop/tabletop_tasks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <optional>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/tabletop/tabletop_choice.h"
#include "vla/sim/worlds/tabletop/tabletop_instruct_families.h"

namespace vla::sim::tabletop {
namespace {

constexpr double kGripperReach = 0.05;  // room behind a pushed object for the fingers, metres

struct Choice {
  int index = -1;
  Reference ref;
};

bool eligible(const TabletopScene& scene, int i) {
  return object_at(scene, i).graspable() && container_of(scene, i) < 0;
}

bool fits(const TabletopObject& object, const TabletopObject& container) {
  return object.size_m <= 0.75 * container.size_m;
}

// Containers (with their plainest clear reference) that `object` fits in.
std::vector<Choice> containers_for(const TabletopScene& scene, int object) {
  std::vector<Choice> out;
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    const TabletopObject& c = scene.objects[j];
    if (!is_container(c) || !fits(object_at(scene, object), c)) continue;
    if (auto r = simplest_reference(scene, static_cast<int>(j))) {
      out.push_back({static_cast<int>(j), *r});
    }
  }
  return out;
}

// Every (object, reference) with a reference that passes `keep` and a container to go to.
std::vector<Choice> collect(const TabletopScene& scene,
                            const std::function<bool(int, const Reference&)>& keep) {
  std::vector<Choice> out;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const int idx = static_cast<int>(i);
    if (!eligible(scene, idx) || containers_for(scene, idx).empty()) continue;
    for (const Reference& r : unique_references(scene, idx)) {
      if (keep(idx, r)) out.push_back({idx, r});
    }
  }
  return out;
}

// The first non-empty tier, so a family falls back to plainer wording only when it must.
std::vector<Choice> first_tier(
    const TabletopScene& scene,
    const std::vector<std::function<bool(int, const Reference&)>>& tiers) {
  for (const auto& keep : tiers) {
    std::vector<Choice> c = collect(scene, keep);
    if (!c.empty()) return c;
  }
  return {};
}

std::size_t count_kind(const TabletopScene& scene, const std::string& kind) {
  return static_cast<std::size_t>(
      std::count_if(scene.objects.begin(), scene.objects.end(),
                    [&](const TabletopObject& o) { return o.kind == kind; }));
}

// Picks a template of the split; returns its index in the kAll list.
std::size_t choose_paraphrase_template(const std::string& family, InstructionSplit split,
                                       Rng& rng) {
  const std::size_t n = paraphrase_templates(family, InstructionSplit::kAll).size();
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < n; ++i) {
    const bool held = is_held_out_index(i);
    if (split == InstructionSplit::kAll || (split == InstructionSplit::kHeldOut) == held) {
      idx.push_back(i);
    }
  }
  return choose(idx, rng);
}

std::string phrase(const Reference& r, Rng& rng) {
  return describe(r, static_cast<int>(rng.uniform_int(0, kDescribeStyles - 1)));
}

TaskStep make_step(const std::string& verb, const std::string& object, const std::string& target) {
  TaskStep s;
  s.verb = verb;
  s.object = object;
  s.target = target;
  return s;
}

TaskStep pick_place_step(const TabletopScene& scene, int object, int container) {
  return make_step("pick_place", object_at(scene, object).name, object_at(scene, container).name);
}

[[noreturn]] void impossible(const std::string& family, const std::string& why) {
  throw_invalid_argument("tabletop: scene cannot support task family '" + family + "': " + why);
}

// Single pick-and-place families: an object reference from the family's tiers into a container.
TaskDraft single_transfer(const TabletopScene& scene, const std::string& family,
                          const std::vector<Choice>& choices, InstructionSplit split, Rng& rng) {
  if (choices.empty()) impossible(family, "no graspable object can be named unambiguously");
  const Choice& c = choose(choices, rng);
  std::vector<Choice> places = containers_for(scene, c.index);
  // "Put the cube left of the bowl in the bowl" reads badly: another container if there is one.
  std::vector<Choice> others = places;
  std::erase_if(others, [&](const Choice& p) {
    return c.ref.relation != Relation::kNone &&
           object_at(scene, p.index).kind == c.ref.anchor_category;
  });
  if (!others.empty()) places = std::move(others);
  const Choice& place = choose(places, rng);
  TaskDraft d;
  d.task.family = family;
  d.task.steps = {pick_place_step(scene, c.index, place.index)};
  const std::string object_words = phrase(c.ref, rng);
  const std::string place_words = describe(place.ref, 0);
  d.template_index = choose_paraphrase_template(family, split, rng);
  d.task.instruction =
      fill_template(paraphrase_templates(family, InstructionSplit::kAll)[d.template_index],
                    {{"object", object_words}, {"place", place_words}});
  d.mentions = {{object_at(scene, c.index).name, c.ref, object_words},
                {object_at(scene, place.index).name, place.ref, place_words}};
  return d;
}

bool is_form(const Reference& r, std::initializer_list<ReferenceForm> forms) {
  return std::find(forms.begin(), forms.end(), r.form()) != forms.end();
}

// The plainest wording for a multi-step task. Later steps happen after the first has moved
// things, so they may not use spatial relations (size and colour words still hold).
std::optional<Reference> plain_reference(const TabletopScene& scene, int i, bool first_step) {
  auto r = simplest_reference(scene, i);
  if (r && (first_step || r->form() != ReferenceForm::kRelational)) return r;
  return std::nullopt;
}

double segment_distance(std::array<double, 2> p, std::array<double, 2> a, std::array<double, 2> b) {
  const double vx = b[0] - a[0], vy = b[1] - a[1];
  const double len2 = vx * vx + vy * vy;
  double t = len2 > 0 ? ((p[0] - a[0]) * vx + (p[1] - a[1]) * vy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p[0] - (a[0] + t * vx), p[1] - (a[1] + t * vy));
}

// Push directions that keep the object on the workspace and its sweep (plus the fingers behind
// it) clear of every other object except `ignore` (the object the first step moves away).
std::vector<std::array<double, 2>> push_directions(const TabletopScene& scene, int object,
                                                   int ignore, const TaskOptions& opt) {
  const TabletopObject& o = object_at(scene, object);
  const double r = o.size_m / 2;
  std::vector<std::array<double, 2>> out;
  for (const std::array<double, 2> dir : {std::array<double, 2>{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
    const std::array<double, 2> start = {o.position[0] - dir[0] * (r + kGripperReach),
                                         o.position[1] - dir[1] * (r + kGripperReach)};
    const std::array<double, 2> end = {o.position[0] + dir[0] * opt.push_m,
                                       o.position[1] + dir[1] * opt.push_m};
    const Workspace& w = opt.workspace;
    if (end[0] - r < w.x_min || end[0] + r > w.x_max || end[1] - r < w.y_min ||
        end[1] + r > w.y_max || (opt.push_end_ok && !opt.push_end_ok(end[0], end[1], r))) {
      continue;
    }
    bool free = true;
    for (std::size_t j = 0; j < scene.objects.size() && free; ++j) {
      const int jj = static_cast<int>(j);
      if (jj == object || jj == ignore || container_of(scene, jj) == object) continue;
      const TabletopObject& other = scene.objects[j];
      const double need = r + other.size_m / 2 + opt.clearance_m;
      free = segment_distance({other.position[0], other.position[1]}, start, end) >= need;
    }
    if (free) out.push_back(dir);
  }
  return out;
}

struct Clause {
  TaskStep step;
  std::string text;
  std::vector<Mention> mentions;
};

std::string clause_text(const std::string& verb, Rng& rng,
                        const std::map<std::string, std::string>& slots) {
  return fill_template(choose(step_clauses(verb), rng), slots, /*capitalise=*/false);
}

std::vector<Clause> stack_clauses(const TabletopScene& scene, Rng& rng) {
  constexpr bool kFirst = true;  // stacking is only ever the first step
  std::vector<Clause> out;
  for (std::size_t a = 0; a < scene.objects.size(); ++a) {
    const TabletopObject& top = scene.objects[a];
    if (!eligible(scene, static_cast<int>(a)) || (top.kind != kCube && top.kind != kCylinder)) {
      continue;
    }
    const auto top_ref = plain_reference(scene, static_cast<int>(a), kFirst);
    if (!top_ref) continue;
    for (std::size_t b = 0; b < scene.objects.size(); ++b) {
      const TabletopObject& base = scene.objects[b];
      if (a == b || base.kind != kCube || !eligible(scene, static_cast<int>(b)) ||
          top.size_m > 1.1 * base.size_m) {
        continue;
      }
      std::optional<Reference> base_ref = plain_reference(scene, static_cast<int>(b), kFirst);
      if (!base_ref) continue;
      const std::string top_words = phrase(*top_ref, rng);
      std::string base_words = describe(*base_ref, 0);
      // "stack the green cube on the red one": the kind was just said.
      const Reference one = make_reference(base.kind, base.color);
      if (top_ref->category == base.kind && is_clear(scene, one, static_cast<int>(b)) &&
          rng.bernoulli(0.5)) {
        base_words = "the " + base.color + " one";
        base_ref = one;
      }
      Clause c;
      c.step = make_step("stack", top.name, base.name);
      c.text = clause_text("stack", rng, {{"object", top_words}, {"target", base_words}});
      c.mentions = {{top.name, *top_ref, top_words}, {base.name, *base_ref, base_words}};
      out.push_back(std::move(c));
    }
  }
  return out;
}

std::vector<Clause> transfer_clauses(const TabletopScene& scene, const std::vector<int>& used,
                                     bool first_step, Rng& rng) {
  std::vector<Clause> out;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const int idx = static_cast<int>(i);
    if (!eligible(scene, idx) || std::find(used.begin(), used.end(), idx) != used.end()) continue;
    const auto ref = plain_reference(scene, idx, first_step);
    if (!ref) continue;
    for (const Choice& place : containers_for(scene, idx)) {
      const std::string words = phrase(*ref, rng), place_words = describe(place.ref, 0);
      Clause c;
      c.step = pick_place_step(scene, idx, place.index);
      c.text = clause_text("pick_place", rng, {{"object", words}, {"target", place_words}});
      c.mentions = {{scene.objects[i].name, *ref, words},
                    {object_at(scene, place.index).name, place.ref, place_words}};
      out.push_back(std::move(c));
    }
  }
  return out;
}

std::vector<Clause> push_clauses(const TabletopScene& scene, const std::vector<int>& used,
                                 int moved, const TaskOptions& opt, Rng& rng) {
  std::vector<Clause> out;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const int idx = static_cast<int>(i);
    const TabletopObject& o = scene.objects[i];
    // The bowl or a free graspable object; the bin is the fixed drop-off.
    const bool pushable = o.kind == kBowl || eligible(scene, idx);
    if (!pushable || std::find(used.begin(), used.end(), idx) != used.end()) continue;
    const auto ref = plain_reference(scene, idx, /*first_step=*/false);
    if (!ref) continue;
    for (const auto& dir : push_directions(scene, idx, moved, opt)) {
      const std::string words = phrase(*ref, rng);
      Clause c;
      c.step.verb = "push";
      c.step.object = o.name;
      c.step.push_dir = dir;
      c.step.push_m = opt.push_m;
      c.text = clause_text(
          "push", rng,
          {{"object", words},
           {"direction",
            direction_phrase(dir[0], dir[1], static_cast<int>(rng.uniform_int(0, 1)))}});
      c.mentions = {{o.name, *ref, words}};
      out.push_back(std::move(c));
    }
  }
  return out;
}

// Shuffles each list, then concatenates them: a seeded order that keeps the preference.
std::vector<Clause> preferred(std::vector<Clause> a, std::vector<Clause> b, Rng& rng) {
  std::shuffle(a.begin(), a.end(), rng.engine());
  std::shuffle(b.begin(), b.end(), rng.engine());
  a.insert(a.end(), std::make_move_iterator(b.begin()), std::make_move_iterator(b.end()));
  return a;
}

TaskDraft two_step(const TabletopScene& scene, InstructionSplit split, const TaskOptions& opt,
                   Rng& rng) {
  // Stacking first most of the time ("stack the green cube on the red one, then …").
  std::vector<Clause> firsts =
      rng.bernoulli(0.6)
          ? preferred(stack_clauses(scene, rng), transfer_clauses(scene, {}, true, rng), rng)
          : preferred(transfer_clauses(scene, {}, true, rng), stack_clauses(scene, rng), rng);
  if (firsts.empty()) impossible("two_step", "no object can be stacked or put in a container");
  // Try first steps in that order until one leaves a possible second step.
  for (const Clause& first : firsts) {
    std::vector<int> used = {scene.index_of(first.step.object), scene.index_of(first.step.target)};
    const int moved = used[0];
    // The container of a transfer may be pushed afterwards; a stack base may not.
    std::vector<int> push_used = used;
    if (first.step.verb == "pick_place") push_used.pop_back();
    std::vector<Clause> pushes = push_clauses(scene, push_used, moved, opt, rng);
    std::vector<Clause> transfers = transfer_clauses(scene, used, false, rng);
    const std::vector<Clause> seconds =
        rng.bernoulli(0.65) ? preferred(std::move(pushes), std::move(transfers), rng)
                            : preferred(std::move(transfers), std::move(pushes), rng);
    if (seconds.empty()) continue;
    const Clause& second = seconds.front();
    TaskDraft d;
    d.task.family = "two_step";
    d.task.steps = {first.step, second.step};
    d.template_index = choose_paraphrase_template("two_step", split, rng);
    d.task.instruction =
        fill_template(paraphrase_templates("two_step", InstructionSplit::kAll)[d.template_index],
                      {{"first", first.text}, {"second", second.text}});
    d.mentions = first.mentions;
    d.mentions.insert(d.mentions.end(), second.mentions.begin(), second.mentions.end());
    return d;
  }
  impossible("two_step", "no second step fits after any first step");
}

TaskDraft context(const TabletopScene& scene, InstructionSplit split, Rng& rng) {
  std::vector<Choice> unique_kind, with_colour;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const int idx = static_cast<int>(i);
    const TabletopObject& o = scene.objects[i];
    if (!eligible(scene, idx) || containers_for(scene, idx).empty()) continue;
    const bool known = std::any_of(context_needs().begin(), context_needs().end(),
                                   [&](const ContextNeed& n) { return n.kind == o.kind; });
    if (!known) continue;
    Reference r = make_reference(o.kind);
    if (is_clear(scene, r, idx)) {
      unique_kind.push_back({idx, r});
      continue;
    }
    r.colour = o.color;
    if (is_clear(scene, r, idx)) with_colour.push_back({idx, r});
  }
  const std::vector<Choice>& pool = unique_kind.empty() ? with_colour : unique_kind;
  if (pool.empty()) impossible("context", "no sponge, tape, cylinder or cube is nameable");
  const Choice& c = choose(pool, rng);
  const ContextNeed& need = context_need_for(object_at(scene, c.index).kind);
  // "Hand me" means the bowl; the bin only when the bowl is missing or too small.
  const std::vector<Choice> places = containers_for(scene, c.index);
  const Choice* place = &places.front();
  for (const Choice& p : places) {
    if (object_at(scene, p.index).kind == kBowl) place = &p;
  }
  const std::string colour = c.ref.colour.empty() ? "" : " " + c.ref.colour;
  const std::string want = fill_template(choose(need.wants, rng), {{"c", colour}}, false);
  const std::string place_words = describe(place->ref, 0);
  TaskDraft d;
  d.task.family = "context";
  d.task.steps = {pick_place_step(scene, c.index, place->index)};
  d.template_index = choose_paraphrase_template("context", split, rng);
  d.task.instruction = fill_template(
      paraphrase_templates("context", InstructionSplit::kAll)[d.template_index],
      {{"situation", choose(need.situations, rng)}, {"want", want}, {"place", place_words}});
  // A hand-over template ("Hand me …") implies the bowl without naming it.
  const bool named = paraphrase_templates("context", InstructionSplit::kAll)[d.template_index].find(
                         "{place}") != std::string::npos;
  d.mentions = {{object_at(scene, c.index).name, c.ref, want},
                {object_at(scene, place->index).name, place->ref, named ? place_words : ""}};
  return d;
}

TaskDraft bell(const TabletopScene& scene, InstructionSplit split, Rng& rng) {
  const int bin = [&] {
    for (std::size_t j = 0; j < scene.objects.size(); ++j) {
      if (scene.objects[j].kind == kBin) return static_cast<int>(j);
    }
    return -1;
  }();
  if (bin < 0 || count_kind(scene, kBin) != 1) impossible("bell", "needs exactly one bin");
  const auto tiers = std::vector<std::function<bool(int, const Reference&)>>{
      [&](int i, const Reference& r) {
        return object_at(scene, i).kind == kTape &&
               fits(object_at(scene, i), object_at(scene, bin)) &&
               is_form(r, {ReferenceForm::kKind, ReferenceForm::kColourKind}) &&
               r.category == kTape;
      },
      // Two tapes of one colour: any clear wording ("the biggest tape", "the tape left of …").
      [&](int i, const Reference&) {
        return object_at(scene, i).kind == kTape &&
               fits(object_at(scene, i), object_at(scene, bin));
      },
  };
  std::vector<Choice> tapes = first_tier(scene, tiers);
  if (tapes.empty()) impossible("bell", "no free tape roll that fits the bin can be named");
  // The plainest wording: "the tape" when there is one, "the red tape" otherwise.
  const bool plain_tier =
      is_form(tapes.front().ref, {ReferenceForm::kKind, ReferenceForm::kColourKind});
  std::stable_sort(tapes.begin(), tapes.end(), [](const Choice& a, const Choice& b) {
    return a.ref.colour.empty() && !b.ref.colour.empty();
  });
  const std::size_t plain = static_cast<std::size_t>(std::count_if(
      tapes.begin(), tapes.end(), [](const Choice& c) { return c.ref.colour.empty(); }));
  if (plain_tier && plain > 0) tapes.resize(plain);
  const Choice& c = choose(tapes, rng);
  const Reference bin_ref = make_reference(kBin);
  const std::string words = phrase(c.ref, rng), bin_words = describe(bin_ref, 0);
  TaskDraft d;
  d.task.family = "bell";
  d.task.requires_bell = true;
  d.task.steps = {pick_place_step(scene, c.index, bin)};
  d.template_index = choose_paraphrase_template("bell", split, rng);
  d.task.instruction =
      fill_template(paraphrase_templates("bell", InstructionSplit::kAll)[d.template_index],
                    {{"object", words}, {"place", bin_words}});
  d.mentions = {{object_at(scene, c.index).name, c.ref, words},
                {object_at(scene, bin).name, bin_ref, bin_words}};
  return d;
}

std::uint64_t family_stream(const std::string& family) {
  const auto& f = task_families();
  return 0x7AB1E700u +
         static_cast<std::uint64_t>(std::find(f.begin(), f.end(), family) - f.begin());
}

}  // namespace

int fitting_container(const TabletopScene& scene, int object, const std::string& prefer) {
  const std::vector<Choice> places = containers_for(scene, object);
  for (const Choice& p : places) {
    if (object_at(scene, p.index).kind == prefer) return p.index;
  }
  return places.empty() ? -1 : places.front().index;
}

TaskDraft draft_task(const TabletopScene& scene, const std::string& family, std::uint64_t seed,
                     InstructionSplit split, const TaskOptions& options) {
  check_family(family);
  if (is_instruct_family(family)) return draft_instruct_task(scene, family, seed, split, options);
  Rng rng(mix_seed(seed, family_stream(family)));
  using Keep = std::function<bool(int, const Reference&)>;
  auto forms = [](std::initializer_list<ReferenceForm> f) -> Keep {
    const std::vector<ReferenceForm> list(f);
    return [list](int, const Reference& r) {
      return std::find(list.begin(), list.end(), r.form()) != list.end();
    };
  };
  const Keep any = [](int, const Reference&) { return true; };
  if (family == "pick_place") {
    const Keep colour_kind = [&](int i, const Reference& r) {
      return r.form() == ReferenceForm::kColourKind && r.category == object_at(scene, i).kind;
    };
    const Keep kind = [&](int i, const Reference& r) {
      return r.form() == ReferenceForm::kKind && r.category == object_at(scene, i).kind;
    };
    return single_transfer(scene, family, first_tier(scene, {colour_kind, kind, any}), split, rng);
  }
  if (family == "attribute") {
    return single_transfer(
        scene, family,
        first_tier(scene, {forms({ReferenceForm::kSuperlative, ReferenceForm::kNegation}),
                           forms({ReferenceForm::kColourOnly}), any}),
        split, rng);
  }
  if (family == "relational") {
    // Informative first: the category holds several objects, so the relation does the work.
    const Keep informative = [&](int, const Reference& r) {
      if (r.form() != ReferenceForm::kRelational) return false;
      return r.category == "object" || count_kind(scene, r.category) >= 2;
    };
    return single_transfer(
        scene, family, first_tier(scene, {informative, forms({ReferenceForm::kRelational}), any}),
        split, rng);
  }
  if (family == "two_step") return two_step(scene, split, options, rng);
  if (family == "context") return context(scene, split, rng);
  return bell(scene, split, rng);
}

TabletopTask sample_task(const TabletopScene& scene, const std::string& family, std::uint64_t seed,
                         InstructionSplit split, const TaskOptions& options) {
  return draft_task(scene, family, seed, split, options).task;
}

}  // namespace vla::sim::tabletop
