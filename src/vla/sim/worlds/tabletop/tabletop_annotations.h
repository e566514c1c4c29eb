// Seed 002's four annotation types for a tabletop episode, generated from the symbolic scene (no
// rendering, no language model): a scene caption, question-answer pairs, rewritten commands and
// a context-style instruction.
//
// Contract:
//  * Everything is computed from TabletopScene poses and attributes with the geometry of
//    tabletop_reference.h, so answers are correct by construction; a question whose answer would
//    depend on a borderline position (within kRelationMargin / kDistanceGap / kBignessRatio) is
//    not asked.
//  * Layout words split the Workspace (default: arm_workspace(), the reachable part of the table)
//    into thirds: y → "on the left" / "in the middle" / "on the right" (robot's view, left = +y),
//    x → "near the robot" / (nothing) / "far from the robot".
//  * Answers are short, lower case and canonical: digits for counts, "yes"/"no", a colour name,
//    "a red cube and a blue tape roll" / "nothing" for lists, "the red cube" for one object,
//    "on the left, near the robot" / "in the bin" for places.
//  * Rewritten commands and context instructions use only training-split templates, so the
//    held-out paraphrases never leak into training annotations; every object they name is
//    picked out clearly by its words (resolve()).
//  * Deterministic in (scene, task, seed).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vla/sim/worlds/tabletop/tabletop_reference.h"
#include "vla/sim/worlds/tabletop/tabletop_scene.h"

namespace vla::sim::tabletop {

inline constexpr int kQaPerEpisode = 8;
inline constexpr int kRewritesPerEpisode = 5;

struct QaPair {
  std::string question, answer;
  std::string type;  // "task", "count", "count_colour", "exists", "colour", "relation",
                     // "in_container", "closest", "where", "size"
};

struct SceneAnnotations {
  std::string caption;
  std::vector<QaPair> qa;
  std::vector<std::string> rewritten_commands;
  std::string context_instruction;
};

// "on the left, near the robot", "in the centre of the table", "in the bin".
std::string layout_phrase(const TabletopScene& scene, int index,
                          const Workspace& ws = arm_workspace());

// "On the table there are 4 objects: a red cube on the left, near the robot; …. The bin is …"
std::string caption(const TabletopScene& scene, const Workspace& ws = arm_workspace());

// Every question the scene supports, in a fixed order (see the header comment for answers).
std::vector<QaPair> scene_questions(const TabletopScene& scene,
                                    const Workspace& ws = arm_workspace());

// Up to `count` distinct re-phrasings of the task (synonyms, attribute, relational and negated
// references, other templates), none equal to task.instruction. Throws vla::Error (invalid
// argument) if a step names an object the scene lacks.
std::vector<std::string> rewrite_commands(const TabletopScene& scene, const TabletopTask& task,
                                          std::uint64_t seed, int count = kRewritesPerEpisode);

// A request for the task's first object through a need ("I spilled my coffee. Hand me something
// to clean it up."); "" when the object's kind has no context request (e.g. pushing the bowl).
std::string context_instruction(const TabletopScene& scene, const TabletopTask& task,
                                std::uint64_t seed);

// caption + kQaPerEpisode questions (a "task" question first, then types in a seeded rotation)
// + rewrite_commands + context_instruction. Pass the TaskOptions::workspace the task was
// sampled with (both default to arm_workspace()), so layout words fit the world's table.
SceneAnnotations annotate(const TabletopScene& scene, const TabletopTask& task, std::uint64_t seed,
                          const Workspace& ws = arm_workspace());

}  // namespace vla::sim::tabletop
