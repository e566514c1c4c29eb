// The tabletop families that SimplerEnv-Instruct-style evaluation adds to the recorded ones
// (tabletop_instructions.h): instructions that need a step of reasoning before the arm moves.
//
//   negation:    "Put the block that is not red in the bin." — always a negated colour, and some
//                other object of the category has that colour (the negation does the work).
//   tool_use:    "I need to scrub a burnt pan. Put the right tool for it in the bowl." — a use
//                from tool_uses(); the kind is never said, the object is the only one of the
//                kind whose use fits (sponge, tape or a lone cylinder).
//   subtask:     "I want the red cylinder on the blue cube, and the blue cube on the green cube.
//                Build it from the bottom up: do only the first move." — a goal stated as an
//                outcome (a three-block tower); the task is its first required step, stacking
//                the middle block on the bottom one.
//   novel_combo: pick_place wording ("the orange cube") of the one object the scene shows in a
//                held-out (kind, colour) pair (tabletop_held_out_combinations.h).
//
// Contract: as for every family — deterministic in (scene, family, seed, split, options); every
// object the instruction names is clear (TaskDraft::mentions; tool_use's object and subtask's
// nothing-implied phrases are the exception: the mention phrase is "" when the words only imply
// it); 48 templates with every fourth held out. negation reuses attribute's templates and
// novel_combo pick_place's (the reasoning is in the reference, not the sentence); tool_use and
// subtask have their own. Steps are pick_place or stack, which the scripted expert executes.
// These families are not World::targets(): recorders never cycle through them by default, and
// novel_combo must never be recorded (it exists to be unseen).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vla/sim/worlds/tabletop/tabletop_tasks.h"

namespace vla::sim::tabletop {

// {"negation", "tool_use", "subtask", "novel_combo"}.
const std::vector<std::string>& instruct_families();
bool is_instruct_family(const std::string& family);

// The family's templates in the split; nullptr for a family that is not one of these.
const std::vector<std::string>* instruct_templates(const std::string& family,
                                                   InstructionSplit split);

// Commonsense uses of the graspable kinds: the tool a person would reach for.
struct ToolUse {
  std::string kind;
  std::vector<std::string> uses;  // full sentences: "I need to scrub a burnt pan."
};
const std::vector<ToolUse>& tool_uses();

// draft_task() for these families. Throws vla::Error (invalid argument) when the scene cannot
// support the family (no negation does work, no lone kind with a use, no three-block tower).
TaskDraft draft_instruct_task(const TabletopScene& scene, const std::string& family,
                              std::uint64_t seed, InstructionSplit split,
                              const TaskOptions& options = {});

}  // namespace vla::sim::tabletop
