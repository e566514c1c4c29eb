#include "vla/sim/worlds/tabletop/tabletop_task_source.h"

#include "vla/core/rng.h"
#include "vla/sim/worlds/tabletop/tabletop_annotations.h"
#include "vla/sim/worlds/tabletop/tabletop_instructions.h"
#include "vla/sim/worlds/tabletop/tabletop_tasks.h"

namespace vla::sim::tabletop {

namespace {

// A plain task per family for worlds without the language side's sampler (kept small: the
// sampler is the real source of tasks and paraphrases).
TabletopTask basic_task(const TabletopScene& scene, const std::string& family, std::uint64_t seed) {
  Rng rng(mix_seed(seed, 0x62617369));  // "basi"
  std::vector<int> graspable, cubes;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const TabletopObject& o = scene.objects[i];
    if (o.graspable()) graspable.push_back(static_cast<int>(i));
    if (o.kind == kCube) cubes.push_back(static_cast<int>(i));
  }
  auto pick = [&](const std::vector<int>& v) {
    return scene.objects[static_cast<std::size_t>(
        v[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(v.size()) - 1))])];
  };
  auto words = [](const TabletopObject& o) { return o.color + " " + o.kind; };
  TabletopTask t;
  t.family = family;
  if (family == "bell") {
    t.steps = {TaskStep{"pick_place", "tape", "bin", {1, 0}, 0.08}};
    t.instruction = "If the bell rings, pick up the tape and put it in the bin.";
    t.requires_bell = true;
  } else if (family == "context") {
    t.steps = {TaskStep{"pick_place", "sponge", "bowl", {1, 0}, 0.08}};
    t.instruction = "I spilled something, hand me something to clean it.";
  } else if (family == "two_step") {
    const TabletopObject a = pick(cubes);
    TabletopObject b = pick(cubes);
    while (b.name == a.name) b = pick(cubes);
    const TabletopObject& bowl = scene.objects[static_cast<std::size_t>(scene.index_of("bowl"))];
    const double dy = bowl.position[1] > 0 ? -1.0 : 1.0;  // toward the middle
    t.steps = {TaskStep{"stack", a.name, b.name, {1, 0}, 0.08},
               TaskStep{"push", "bowl", "", {0.0, dy}, 0.08}};
    t.instruction = "Stack the " + words(a) + " on the " + words(b) + ", then push the bowl.";
  } else {
    const TabletopObject o = pick(graspable);
    const char* place = rng.bernoulli(0.5) ? "bin" : "bowl";
    t.steps = {TaskStep{"pick_place", o.name, place, {1, 0}, 0.08}};
    t.instruction = "Put the " + words(o) + " in the " + place + ".";
  }
  return t;
}

// The language side's sampler is in progress; until it is stable the plain tasks stand in.
constexpr bool kUseLanguageSampler = true;

}  // namespace

TabletopTask make_task(const TabletopScene& scene, const std::string& family, std::uint64_t seed,
                       bool held_out) {
  check_family(family);
  if (!kUseLanguageSampler) return basic_task(scene, family, seed);
  return make_task_draft(scene, family, seed, held_out).task;
}

TaskDraft make_task_draft(const TabletopScene& scene, const std::string& family, std::uint64_t seed,
                          bool held_out) {
  TaskOptions options;  // workspace: arm_workspace(), fitted to the arm's reach region
  return draft_task(scene, family, mix_seed(seed, 0x7461736B),  // "task"
                    held_out ? InstructionSplit::kHeldOut : InstructionSplit::kTrain, options);
}

nlohmann::json annotation_json(const TabletopScene& scene, const TabletopTask& task,
                               std::uint64_t seed) {
  const SceneAnnotations a =
      annotate(scene, task, mix_seed(seed, 0x616E6E6F), arm_workspace());  // "anno"
  nlohmann::json qa = nlohmann::json::array();
  for (const QaPair& p : a.qa) {
    qa.push_back({{"question", p.question}, {"answer", p.answer}, {"type", p.type}});
  }
  return {{"caption", a.caption},
          {"qa", qa},
          {"rewritten_commands", a.rewritten_commands},
          {"context_instruction", a.context_instruction}};
}

}  // namespace vla::sim::tabletop
