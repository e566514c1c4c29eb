#include "vla/sim/worlds/tabletop/tabletop_instruct_suite.h"

#include <algorithm>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/tabletop/name_stream.h"
#include "vla/sim/worlds/tabletop/tabletop_held_out_combinations.h"
#include "vla/sim/worlds/tabletop/tabletop_instructions.h"
#include "vla/sim/worlds/tabletop/tabletop_options.h"
#include "vla/sim/worlds/tabletop/tabletop_task_source.h"

namespace vla::sim::tabletop {
namespace {

constexpr std::size_t kTrainTemplatesPerCategory = 6;
constexpr std::size_t kHeldOutTemplatesPerFamily = 2;
// A template is chosen with probability 1/36 (training) or 1/12 (held out) per scene that
// supports its family, so this bound is only reached by a family the scenes cannot support.
constexpr std::uint64_t kMaxInstructSeedTries = 20000;
constexpr std::uint64_t kMaxSparseSeedTries = 2000;

struct CategorySource {
  const char* category;
  std::vector<std::string> families;
  bool held_out;
  // The attribute family also words some tasks as negations; in the suite those belong to the
  // negation category, so its attribute episodes skip them (by seed, the family is unchanged).
  bool no_negation = false;
};

const std::vector<CategorySource>& sources() {
  static const std::vector<CategorySource> s = {
      {"atomic", {"pick_place"}, false},
      {"attribute", {"attribute"}, false, true},
      {"relational", {"relational"}, false},
      {"negation", {"negation"}, false},
      {"context", {"context"}, false},
      {"tool_use", {"tool_use"}, false},
      {"subtask", {"subtask"}, false},
      {"novel_combination", {kNovelComboFamily}, false},
      {"held_out_paraphrase", {"pick_place", "attribute", "relational", "context"}, true, true},
  };
  return s;
}

// Indices (into the kAll list) of the split's templates, spread evenly: `count` of them.
std::vector<std::size_t> spread(const std::string& family, bool held_out, std::size_t count) {
  const std::size_t n = paraphrase_templates(family, InstructionSplit::kAll).size();
  std::vector<std::size_t> in_split;
  for (std::size_t i = 0; i < n; ++i) {
    if (is_held_out_index(i) == held_out) in_split.push_back(i);
  }
  std::vector<std::size_t> out;
  const std::size_t step = in_split.size() / count;
  for (std::size_t k = 0; k < count; ++k) out.push_back(in_split[k * step]);
  return out;
}

std::vector<SuiteTemplate> category_templates(const CategorySource& c) {
  std::vector<SuiteTemplate> out;
  const std::size_t per_family =
      c.held_out ? kHeldOutTemplatesPerFamily : kTrainTemplatesPerCategory;
  for (const std::string& family : c.families) {
    for (std::size_t index : spread(family, c.held_out, per_family)) {
      SuiteTemplate t;
      t.category = c.category;
      t.family = family;
      t.template_index = index;
      t.held_out = c.held_out;
      t.id = t.category + "/" + family + "#" + std::to_string(index);
      t.text = paraphrase_templates(family, InstructionSplit::kAll)[index];
      out.push_back(std::move(t));
    }
  }
  return out;
}

// The first `count` seeds of the template's stream whose episode uses the template.
bool has_negation(const TaskDraft& d) {
  return std::any_of(d.mentions.begin(), d.mentions.end(), [](const Mention& m) {
    return m.reference.form() == ReferenceForm::kNegation;
  });
}

std::vector<SuiteEpisode> episodes_of(const SuiteTemplate& t, bool no_negation, int count,
                                      std::uint64_t seed, int graspables) {
  const std::uint64_t base = mix_seed(mix_seed(seed, 0x696E737472756374ULL), name_stream(t.id));
  std::vector<SuiteEpisode> out;
  // Sparse scenes cannot support some templates at all: give up on those sooner.
  const std::uint64_t tries = graspables > 0 ? kMaxSparseSeedTries : kMaxInstructSeedTries;
  for (std::uint64_t k = 0; k < tries && static_cast<int>(out.size()) < count; ++k) {
    const std::uint64_t s = mix_seed(base, k);
    const TabletopScene scene = episode_scene(s, t.family, graspables);
    TaskDraft draft;
    try {
      draft = make_task_draft(scene, t.family, s, t.held_out);
    } catch (const Error&) {
      continue;  // the scene cannot support the family
    }
    if (draft.template_index != t.template_index) continue;
    if (no_negation && has_negation(draft)) continue;
    SuiteEpisode e;
    e.template_id = t.id;
    e.category = t.category;
    e.seed = s;
    e.task.target = t.family;
    e.task.held_out_instructions = t.held_out;
    e.instruction = draft.task.instruction;
    out.push_back(std::move(e));
  }
  if (static_cast<int>(out.size()) < count && graspables == 0) {
    throw Error(ErrorCategory::kInternal,
                "tabletop instruct suite: no seeds found for template " + t.id);
  }
  return out;
}

}  // namespace

BenchmarkSuite instruct_suite(const SuiteRequest& request) {
  if (request.episodes_per_template < 1 || request.templates_per_category < 0) {
    throw_invalid_argument(
        "tabletop instruct suite: episodes_per_template must be >= 1 and templates_per_category "
        ">= 0 (0 = all)");
  }
  // The episodes' scenes are the env's: a sparse scene (the "graspables" setting) drops the
  // templates it cannot support instead of naming objects the env will not show.
  EnvOptions options;
  options.settings = request.settings;
  const int graspables = tabletop_config(options).graspables;
  BenchmarkSuite suite;
  suite.name = kInstructSuite;
  suite.description =
      "SimplerEnv-Instruct-style tabletop suite: atomic pick-and-place and instructions that "
      "need reasoning (attributes, relations, negation, context, tool use, subtasks), held-out "
      "paraphrases and held-out object-colour combinations";
  std::string left_out;  // templates no sparse scene supports
  for (const CategorySource& c : sources()) {
    bool any = false;
    std::vector<SuiteTemplate> templates = category_templates(c);
    const auto limit = static_cast<std::size_t>(request.templates_per_category);
    if (limit > 0 && templates.size() > limit) templates.resize(limit);
    for (SuiteTemplate& t : templates) {
      std::vector<SuiteEpisode> found =
          episodes_of(t, c.no_negation, request.episodes_per_template, request.seed, graspables);
      if (found.empty()) {
        left_out += (left_out.empty() ? "" : ", ") + t.id;
        continue;
      }
      for (SuiteEpisode& e : found) suite.episodes.push_back(std::move(e));
      suite.templates.push_back(std::move(t));
      any = true;
    }
    if (any) suite.categories.push_back(c.category);
  }
  if (!left_out.empty()) {
    suite.notes.push_back("left out (no scene with " + std::to_string(graspables) +
                          " graspable objects supports them): " + left_out);
  }
  return suite;
}

}  // namespace vla::sim::tabletop
