// Scene QA for the `tabletop` world (sim/recording.h QaSource): the VLM side of tabletop-Instruct
// (docs/evaluation.md) — caption, question answering and referring-expression rows drawn from
// the symbolic scene, so a policy's backbone can be scored on what it still knows about a scene
// after action training (seed 002's forgetting question).
//
// Contract:
//  * Three kinds of rows, each with its own first two words so eval::question_kind groups them:
//      caption    "Describe the scene."  → caption(scene) of tabletop_annotations.h, verbatim;
//      qa         scene_questions(scene) of tabletop_annotations.h ("how many", "is there",
//                 "what colour", "where is", "which object", …), answers as written there;
//      referring  "Identify <reference>." → the object's name, "the green cube" (answer_name());
//                 the reference is one of unique_references(), so is_clear() holds.
//  * Scenes come from episode_scene(seed, family): the training split uses "pick_place" (no
//    held-out kind–colour pair, tabletop_held_out_combinations.h); the held-out split uses
//    kNovelComboFamily (exactly one object shows a held-out pair) and its referring row, when
//    the scene has one, names that object.
//  * Caption and referring questions have four paraphrases each, index 3 held out
//    (paraphrase_split.h); the annotation questions have a single wording and appear in both.
//  * Deterministic in (scene, count, seed, held_out); QA and referring rows do not repeat
//    within a scene until its pool runs out.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vla/sim/paraphrase_split.h"
#include "vla/sim/recording.h"
#include "vla/sim/worlds/tabletop/tabletop_env.h"
#include "vla/sim/worlds/tabletop/tabletop_scene.h"

namespace vla::sim::tabletop {

enum class SceneQaKind { kCaption, kQa, kReferring };
std::string to_string(SceneQaKind kind);  // "caption", "qa", "referring"

struct SceneQaRow {
  SceneQaKind kind = SceneQaKind::kCaption;
  std::string question, answer;
  std::string type;  // qa: the annotation's QaPair::type; referring: the ReferenceForm's name
  int object = -1;   // referring: index of the object the reference picks out
};

// The caption questions and the referring templates ("{ref}" = describe(reference)) in a split.
std::vector<std::string> caption_questions(InstructionSplit split);
std::vector<std::string> referring_questions(InstructionSplit split);

// The family whose episode_scene() a split's QA scenes are: "pick_place" or kNovelComboFamily.
std::string scene_qa_family(bool held_out);

// "the green cube", "the blue tape roll": the canonical answer to a referring question.
std::string answer_name(const TabletopObject& object);

// `count` rows about `scene`: the three kinds in a rotation whose start the seed picks, then
// alternating qa and referring. Throws vla::Error (invalid argument) for count < 1.
std::vector<SceneQaRow> scene_qa_rows(const TabletopScene& scene, int count, std::uint64_t seed,
                                      bool held_out);

// The QaSource: resets an env of `config` into the scene of each scene seed and takes the
// "front" image (the camera tabletop policies read).
std::unique_ptr<QaSource> make_scene_qa_source(const TabletopConfig& config);

}  // namespace vla::sim::tabletop
