#include "vla/sim/worlds/tabletop/tabletop_annotations.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/tabletop/tabletop_choice.h"
#include "vla/sim/worlds/tabletop/tabletop_instructions.h"
#include "vla/sim/worlds/tabletop/tabletop_tasks.h"

namespace vla::sim::tabletop {
namespace {

constexpr std::array<const char*, 4> kGraspableKinds = {kCube, kCylinder, kTape, kSponge};
constexpr int kRewriteAttempts = 60;

std::string join_and(const std::vector<std::string>& parts, const std::string& sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += i + 1 == parts.size() ? " and " : sep;
    out += parts[i];
  }
  return out;
}

int find_object(const TabletopScene& scene, const std::string& name) {
  const int i = scene.index_of(name);
  if (i < 0)
    throw_invalid_argument("tabletop annotations: task names object '" + name +
                           "' that is not in the scene");
  return i;
}

// "the red cube" when plain words single it out, else "a red cube".
std::string name_of(const TabletopScene& scene, int i) {
  const auto r = simplest_reference(scene, i);
  if (r && (r->form() == ReferenceForm::kKind || r->form() == ReferenceForm::kColourKind)) {
    return describe(*r, 0);
  }
  return indefinite(object_at(scene, i));
}

std::optional<Reference> plain_reference(const TabletopScene& scene, int i) {
  const auto r = simplest_reference(scene, i);
  if (r && (r->form() == ReferenceForm::kKind || r->form() == ReferenceForm::kColourKind)) {
    return r;
  }
  return std::nullopt;
}

// The steps the task acts on; a negative bell episode (steps "stay") still talks about the tape.
std::vector<TaskStep> acting_steps(const TabletopScene& scene, const TabletopTask& task) {
  std::vector<TaskStep> out;
  for (const TaskStep& s : task.steps) {
    if (s.verb != "stay") out.push_back(s);
  }
  if (out.empty() && task.family == "bell") {
    try {
      return draft_task(scene, "bell", 0).task.steps;
    } catch (const Error&) {
      return {};
    }
  }
  for (const TaskStep& s : out) {
    find_object(scene, s.object);
    if (!s.target.empty()) find_object(scene, s.target);
  }
  return out;
}

std::string relation_words(Relation r) {
  switch (r) {
    case Relation::kLeftOf:
      return "to the left of";
    case Relation::kRightOf:
      return "to the right of";
    case Relation::kInFrontOf:
      return "in front of";
    case Relation::kBehind:
      return "behind";
    default:
      return "";
  }
}

std::string count_word(std::size_t n) {
  return std::to_string(n);
}

std::vector<std::string> train_templates_with(const std::string& family, const std::string& key) {
  std::vector<std::string> out;
  for (const std::string& t : paraphrase_templates(family, InstructionSplit::kTrain)) {
    if (t.find("{" + key + "}") != std::string::npos) out.push_back(t);
  }
  return out;
}

// "Stack the cube behind the red cube on the red cube", "put the thing nearest the bowl in the
// bowl": a reference anchored on the step's own target reads badly, so rewrites avoid it.
void drop_anchored_on(const TabletopScene& scene, int target, std::vector<Reference>& refs) {
  const TabletopObject& t = object_at(scene, target);
  std::erase_if(refs, [&](const Reference& r) {
    return r.relation != Relation::kNone && r.anchor_category == t.kind &&
           (r.anchor_colour.empty() || r.anchor_colour == t.color);
  });
}

// A clause for one step with freshly drawn wording; `any_form` allows attribute and relational
// references (first steps only: later steps happen after things have moved).
std::string step_clause(const TabletopScene& scene, const TaskStep& s, bool any_form, Rng& rng) {
  const int o = find_object(scene, s.object);
  std::vector<Reference> refs = unique_references(scene, o);
  if (!s.target.empty()) drop_anchored_on(scene, find_object(scene, s.target), refs);
  if (!any_form) {
    std::erase_if(refs, [](const Reference& r) {
      return r.form() == ReferenceForm::kRelational || r.form() == ReferenceForm::kNegation ||
             r.form() == ReferenceForm::kSuperlative;
    });
  }
  const std::string words =
      refs.empty() ? name_of(scene, o)
                   : describe(choose(refs, rng), static_cast<int>(rng.uniform_int(0, 2)));
  std::map<std::string, std::string> slots = {{"object", words}};
  if (!s.target.empty()) slots["target"] = name_of(scene, find_object(scene, s.target));
  if (s.verb == "push") {
    slots["direction"] =
        direction_phrase(s.push_dir[0], s.push_dir[1], static_cast<int>(rng.uniform_int(0, 1)));
  }
  return fill_template(choose(step_clauses(s.verb), rng), slots, false);
}

std::string context_want(const TabletopScene& scene, int o, Rng& rng) {
  const TabletopObject& obj = object_at(scene, o);
  const ContextNeed& need = context_need_for(obj.kind);
  const bool unique_kind = is_clear(scene, make_reference(obj.kind), o);
  return fill_template(choose(need.wants, rng), {{"c", unique_kind ? "" : " " + obj.color}}, false);
}

bool has_context(const std::string& kind) {
  for (const ContextNeed& n : context_needs()) {
    if (n.kind == kind) return true;
  }
  return false;
}

// One context-style sentence for a pick_place step (hand-over templates only when the target is
// the bowl, the hand-over container).
std::string context_sentence(const TabletopScene& scene, const TaskStep& s, Rng& rng) {
  const int o = find_object(scene, s.object);
  const ContextNeed& need = context_need_for(object_at(scene, o).kind);
  const std::string want = context_want(scene, o, rng);
  const std::string situation = choose(need.situations, rng);
  const std::string target = s.target.empty() ? "" : name_of(scene, find_object(scene, s.target));
  if (s.verb == "stack") return situation + " Put " + want + " on top of " + target + ".";
  if (s.verb == "push") {
    return situation + " Push " + want + " " + direction_phrase(s.push_dir[0], s.push_dir[1]) + ".";
  }
  const bool hand_over = object_at(scene, find_object(scene, s.target)).kind == kBowl;
  const std::vector<std::string> pool =
      hand_over ? paraphrase_templates("context", InstructionSplit::kTrain)
                : train_templates_with("context", "place");
  return fill_template(choose(pool, rng),
                       {{"situation", situation}, {"want", want}, {"place", target}});
}

std::string one_rewrite(const TabletopScene& scene, const TabletopTask& task,
                        const std::vector<TaskStep>& steps, Rng& rng) {
  if (steps.size() == 1 && steps[0].verb == "pick_place") {
    const TaskStep& s = steps[0];
    const int o = find_object(scene, s.object);
    if (task.family == "context" && has_context(object_at(scene, o).kind) && rng.bernoulli(0.5)) {
      return context_sentence(scene, s, rng);
    }
    std::vector<Reference> refs = unique_references(scene, o);
    drop_anchored_on(scene, find_object(scene, s.target), refs);
    const std::string words =
        refs.empty() ? name_of(scene, o)
                     : describe(choose(refs, rng), static_cast<int>(rng.uniform_int(0, 2)));
    const std::string place = name_of(scene, find_object(scene, s.target));
    // Transfers may borrow any single-transfer family's wording; the bell keeps its condition.
    static const std::vector<std::string> kTransfer = {"pick_place", "attribute", "relational"};
    const std::string family = task.family == "bell" ? "bell" : choose(kTransfer, rng);
    return fill_template(choose(paraphrase_templates(family, InstructionSplit::kTrain), rng),
                         {{"object", words}, {"place", place}});
  }
  std::vector<std::string> clauses;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    clauses.push_back(step_clause(scene, steps[i], i == 0, rng));
  }
  if (clauses.size() == 2) {
    return fill_template(choose(paraphrase_templates("two_step", InstructionSplit::kTrain), rng),
                         {{"first", clauses[0]}, {"second", clauses[1]}});
  }
  std::string out = clauses.empty() ? "" : clauses[0];
  for (std::size_t i = 1; i < clauses.size(); ++i) out += ", then " + clauses[i];
  return fill_template(out + ".", {});
}

// Size superlative over all graspable objects, asked only when it is clear.
void add_size_questions(const TabletopScene& scene, std::vector<QaPair>& out) {
  for (Superlative s : {Superlative::kBiggest, Superlative::kSmallest}) {
    Reference r = make_reference("object");
    r.superlative = s;
    const std::vector<int> found = resolve(scene, r);
    if (found.size() != 1 || !is_clear(scene, r, found[0])) continue;
    const std::string word = s == Superlative::kBiggest ? "biggest" : "smallest";
    out.push_back({"Which object is the " + word + "?", name_of(scene, found[0]), "size"});
  }
}

}  // namespace

std::string layout_phrase(const TabletopScene& scene, int index, const Workspace& ws) {
  const int c = container_of(scene, index);
  if (c >= 0) return "in the " + noun(object_at(scene, c).kind);
  if (!(ws.x_max > ws.x_min && ws.y_max > ws.y_min)) {
    throw_invalid_argument(
        "tabletop layout_phrase: the workspace is empty (x_min < x_max and "
        "y_min < y_max expected)");
  }
  const TabletopObject& o = object_at(scene, index);
  const double fy = (o.position[1] - ws.y_min) / (ws.y_max - ws.y_min);
  const double fx = (o.position[0] - ws.x_min) / (ws.x_max - ws.x_min);
  const std::string side = fy > 2.0 / 3 ? "on the left" : fy < 1.0 / 3 ? "on the right" : "";
  const std::string depth = fx < 1.0 / 3   ? "near the robot"
                            : fx > 2.0 / 3 ? "far from the robot"
                                           : "";
  if (side.empty() && depth.empty()) return "in the centre of the table";
  if (side.empty()) return "in the middle, " + depth;
  return depth.empty() ? side : side + ", " + depth;
}

std::string caption(const TabletopScene& scene, const Workspace& ws) {
  std::vector<std::string> items, containers;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const TabletopObject& o = scene.objects[i];
    const std::string where = layout_phrase(scene, static_cast<int>(i), ws);
    if (o.graspable()) {
      items.push_back(indefinite(o) + " " + where);
    } else {
      const bool only =
          std::count_if(scene.objects.begin(), scene.objects.end(),
                        [&](const TabletopObject& x) { return x.kind == o.kind; }) == 1;
      containers.push_back((only ? "the " + noun(o.kind) : indefinite(o)) + " is " + where);
    }
  }
  std::string out;
  if (items.empty()) {
    out = "There is nothing to pick up on the table.";
  } else if (items.size() == 1) {
    out = "On the table there is one object: " + items[0] + ".";
  } else {
    out = "On the table there are " + count_word(items.size()) +
          " objects: " + join_and(items, "; ") + ".";
  }
  if (!containers.empty()) {
    std::string c = join_and(containers, "; ");
    c[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(c[0])));
    out += " " + c + ".";
  }
  return out;
}

std::vector<QaPair> scene_questions(const TabletopScene& scene, const Workspace& ws) {
  std::vector<QaPair> out;
  std::vector<int> grasp, containers;
  std::vector<std::string> colours;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const TabletopObject& o = scene.objects[i];
    (o.graspable() ? grasp : containers).push_back(static_cast<int>(i));
    if (o.graspable() && std::find(colours.begin(), colours.end(), o.color) == colours.end()) {
      colours.push_back(o.color);
    }
  }
  auto count_if = [&](auto pred) {
    return static_cast<std::size_t>(std::count_if(
        grasp.begin(), grasp.end(), [&](int i) { return pred(object_at(scene, i)); }));
  };
  for (const char* kind : kGraspableKinds) {
    const std::size_t n = count_if([&](const TabletopObject& o) { return o.kind == kind; });
    out.push_back({"How many " + plural(kind) + " are there?", count_word(n), "count"});
    out.push_back({"Is there " +
                       std::string(kind == kTape ? "a tape roll" : std::string("a ") + kind) +
                       " on the table?",
                   n > 0 ? "yes" : "no", "exists"});
  }
  out.push_back({"How many objects could you pick up?", count_word(grasp.size()), "count"});
  for (const std::string& c : colours) {
    out.push_back({"How many " + c + " objects are there?",
                   count_word(count_if([&](const TabletopObject& o) { return o.color == c; })),
                   "count_colour"});
  }
  // Colour questions name the object without its colour.
  for (int i : grasp) {
    for (const Reference& r : unique_references(scene, i)) {
      if (!r.colour.empty() || !r.not_colour.empty() || !r.anchor_colour.empty()) continue;
      if (r.category == "block") continue;
      out.push_back(
          {"What colour is " + describe(r, 0) + "?", object_at(scene, i).color, "colour"});
      break;
    }
  }
  // What lies on each side of a container, asked only when nobody sits on the borderline.
  for (int c : containers) {
    const TabletopObject& anchor = object_at(scene, c);
    const std::size_t same =
        std::count_if(scene.objects.begin(), scene.objects.end(),
                      [&](const TabletopObject& x) { return x.kind == anchor.kind; });
    if (same != 1) continue;
    for (Relation rel :
         {Relation::kLeftOf, Relation::kRightOf, Relation::kInFrontOf, Relation::kBehind}) {
      Reference r = make_reference("object");
      r.relation = rel;
      r.anchor_category = anchor.kind;
      bool borderline = false;
      std::vector<std::string> names;
      const std::vector<int> found = resolve(scene, r);
      for (int i : grasp) {
        if (container_of(scene, i) >= 0) continue;
        const TabletopObject& o = object_at(scene, i);
        const double off = rel == Relation::kLeftOf      ? o.position[1] - anchor.position[1]
                           : rel == Relation::kRightOf   ? anchor.position[1] - o.position[1]
                           : rel == Relation::kInFrontOf ? anchor.position[0] - o.position[0]
                                                         : o.position[0] - anchor.position[0];
        if (std::abs(off) < kRelationMargin) borderline = true;
        if (std::find(found.begin(), found.end(), i) != found.end()) names.push_back(indefinite(o));
      }
      if (borderline) continue;
      out.push_back({"What is " + relation_words(rel) + " the " + noun(anchor.kind) + "?",
                     names.empty() ? "nothing" : join_and(names), "relation"});
    }
  }
  for (int i : grasp) {
    const auto r = plain_reference(scene, i);
    if (!r) continue;
    const std::string words = describe(*r, 0);
    out.push_back({"Where is " + words + "?", layout_phrase(scene, i, ws), "where"});
    for (int c : containers) {
      out.push_back({"Is " + words + " in the " + noun(object_at(scene, c).kind) + "?",
                     container_of(scene, i) == c ? "yes" : "no", "in_container"});
    }
  }
  for (int c : containers) {
    Reference r = make_reference("object");
    r.relation = Relation::kClosestTo;
    r.anchor_category = object_at(scene, c).kind;
    const std::vector<int> found = resolve(scene, r);
    if (found.size() != 1 || !is_clear(scene, r, found[0])) continue;
    out.push_back({"Which object is closest to the " + noun(object_at(scene, c).kind) + "?",
                   name_of(scene, found[0]), "closest"});
  }
  add_size_questions(scene, out);
  return out;
}

std::vector<std::string> rewrite_commands(const TabletopScene& scene, const TabletopTask& task,
                                          std::uint64_t seed, int count) {
  const std::vector<TaskStep> steps = acting_steps(scene, task);
  std::vector<std::string> out;
  if (steps.empty()) return out;
  Rng rng(mix_seed(seed, 0x2E3B17E));
  std::set<std::string> seen = {task.instruction};
  for (int k = 0; k < kRewriteAttempts && static_cast<int>(out.size()) < count; ++k) {
    std::string s = one_rewrite(scene, task, steps, rng);
    if (seen.insert(s).second) out.push_back(std::move(s));
  }
  return out;
}

std::string context_instruction(const TabletopScene& scene, const TabletopTask& task,
                                std::uint64_t seed) {
  const std::vector<TaskStep> steps = acting_steps(scene, task);
  if (steps.empty()) return "";
  const TaskStep& s = steps.front();
  if (!has_context(object_at(scene, find_object(scene, s.object)).kind)) return "";
  Rng rng(mix_seed(seed, 0xC07E47));
  std::string out;
  for (int k = 0; k < 8 && (out.empty() || out == task.instruction); ++k) {
    out = context_sentence(scene, s, rng);
  }
  if (task.requires_bell) out = "Wait for the bell. " + out;
  return out;
}

SceneAnnotations annotate(const TabletopScene& scene, const TabletopTask& task, std::uint64_t seed,
                          const Workspace& ws) {
  SceneAnnotations a;
  a.caption = caption(scene, ws);
  const std::vector<TaskStep> steps = acting_steps(scene, task);
  if (!steps.empty()) {
    a.qa.push_back({"Which object does the instruction ask you to move first?",
                    name_of(scene, find_object(scene, steps.front().object)), "task"});
  }
  // One question per type in a seeded rotation, so every type is seen equally often.
  std::map<std::string, std::vector<QaPair>> by_type;
  std::vector<std::string> types;
  for (QaPair& q : scene_questions(scene, ws)) {
    if (by_type[q.type].empty()) types.push_back(q.type);
    by_type[q.type].push_back(std::move(q));
  }
  Rng rng(mix_seed(seed, 0x0A0A));
  std::shuffle(types.begin(), types.end(), rng.engine());
  for (auto& [type, list] : by_type) std::shuffle(list.begin(), list.end(), rng.engine());
  std::map<std::string, std::size_t> used;
  for (bool added = true; added && static_cast<int>(a.qa.size()) < kQaPerEpisode;) {
    added = false;
    for (const std::string& t : types) {
      if (static_cast<int>(a.qa.size()) >= kQaPerEpisode) break;
      if (used[t] < by_type[t].size()) {
        a.qa.push_back(by_type[t][used[t]++]);
        added = true;
      }
    }
  }
  a.rewritten_commands = rewrite_commands(scene, task, seed);
  a.context_instruction = context_instruction(scene, task, seed);
  return a;
}

}  // namespace vla::sim::tabletop
