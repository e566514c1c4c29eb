// Instruction wording for the tabletop task families: paraphrase templates with a fixed
// train / held-out split, the clause phrasings that two-step templates join, push directions,
// and the table of context requests (seed 002's context creation: a need that implies a kind).
//
// Contract:
//  * Every family has 48 templates. The split is fixed by position, as for nav: every fourth
//    template (indices 3, 7, 11, …) is held out — 12 of 48 — and training never sees it. Add new
//    templates at the end, in groups of four, so existing indices keep their split.
//  * Placeholders: {object} (a definite referring expression, "the red cube"), {place} (the
//    container, "the bin"), {first}/{second} (two_step: imperative clauses), {situation} and
//    {want} (context: "I spilled my coffee." / "something to clean it up"). fill_template()
//    replaces them and capitalises the first letter.
//  * Context requests never name the object's kind; "hand me" means the hand-over container, the
//    bowl (the bin when there is no bowl).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "vla/sim/paraphrase_split.h"

namespace vla::sim::tabletop {

// The shared split (paraphrase_split.h: every fourth template is held out).
using sim::InstructionSplit;
using sim::is_held_out_index;

// {"pick_place", "attribute", "relational", "two_step", "context", "bell"}.
const std::vector<std::string>& task_families();
// Throws vla::Error (invalid argument) naming the known families.
void check_family(const std::string& family);

// The family's templates in the split, in list order. Throws vla::Error for an unknown family.
const std::vector<std::string>& paraphrase_templates(
    const std::string& family, InstructionSplit split = InstructionSplit::kAll);

// Replaces every "{key}" with its value and (unless told otherwise) capitalises the first
// letter. Throws vla::Error (invalid argument) if a placeholder is left without a value.
std::string fill_template(const std::string& text, const std::map<std::string, std::string>& slots,
                          bool capitalise = true);

// Imperative clauses for two_step templates, with {object}, {target} (stack base or container)
// and {direction} placeholders, lower case. verb: "pick_place", "stack" or "push".
const std::vector<std::string>& step_clauses(const std::string& verb);
// "away from you" (+x), "toward you" (-x), "to the left" (+y), "to the right" (-y), with a
// synonym chosen by `style`. Throws vla::Error unless dir is one of the four unit axes.
std::string direction_phrase(double dx, double dy, int style = 0);

// A context request: situations that imply the need, and ways to ask for the object. Each want
// starts with "something{c}"/"anything{c}", where {c} is "" or " <colour>" when the kind alone
// would be ambiguous ("something green to clean it up").
struct ContextNeed {
  std::string need;  // short id: "spill", "seal", "roll", "stack"
  std::string kind;  // the object kind it implies
  std::vector<std::string> situations;
  std::vector<std::string> wants;
};
const std::vector<ContextNeed>& context_needs();
// The need for a kind; throws vla::Error if no request implies it.
const ContextNeed& context_need_for(const std::string& kind);

}  // namespace vla::sim::tabletop
