// Task sampling for the tabletop world: given a scene, a family and a seed, a TabletopTask whose
// steps the expert can execute and whose instruction names every object unambiguously.
//
// Contract:
//  * Deterministic in (scene, family, seed, split, options).
//  * Every object the instruction names is picked out by its words alone (tabletop_reference.h:
//    is_clear() on the scene as sampled); draft_task() returns those references as mentions.
//  * Objects already inside a container are never the object of a step.
//  * A container target must fit the object (object size ≤ 0.75 × the container's opening).
//  * Families and their wording: tabletop_instructions.h; the sampler tries every object and
//    wording the family allows and throws vla::Error (invalid argument) only when none exists
//    (unknown family; no tape or no bin for "bell"; nothing nameable).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vla/sim/worlds/tabletop/tabletop_instructions.h"
#include "vla/sim/worlds/tabletop/tabletop_reference.h"
#include "vla/sim/worlds/tabletop/tabletop_scene.h"

namespace vla::sim::tabletop {

struct TaskOptions {
  Workspace workspace = arm_workspace();  // pushes must end inside it (layout words use it)
  // When set, also required of a push's end point: (x, y, footprint radius) → reachable.
  std::function<bool(double, double, double)> push_end_ok;
  double push_m = 0.08;       // push distance (TaskStep::push_m)
  double clearance_m = 0.02;  // free gap required around a push's path and end point
};

// One object the instruction talks about, and the words used for it.
struct Mention {
  std::string object;   // TabletopObject::name
  Reference reference;  // resolves (clearly) to exactly `object`
  std::string phrase;   // the words in the instruction; for "context" the want phrase for the
                        // object and "" for a hand-over container the template only implies
};

struct TaskDraft {
  TabletopTask task;
  std::vector<Mention> mentions;
  std::size_t template_index = 0;  // index into paraphrase_templates(family, kAll)
};

TaskDraft draft_task(const TabletopScene& scene, const std::string& family, std::uint64_t seed,
                     InstructionSplit split = InstructionSplit::kTrain,
                     const TaskOptions& options = {});

// draft_task(...).task.
TabletopTask sample_task(const TabletopScene& scene, const std::string& family, std::uint64_t seed,
                         InstructionSplit split = InstructionSplit::kTrain,
                         const TaskOptions& options = {});

// A container for `object` (the bin or the bowl, whichever fits; `prefer` first if it fits),
// or -1. The hand-over container for "context" requests is the bowl.
int fitting_container(const TabletopScene& scene, int object, const std::string& prefer = "");

}  // namespace vla::sim::tabletop
