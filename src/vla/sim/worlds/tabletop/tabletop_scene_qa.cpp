#include "vla/sim/worlds/tabletop/tabletop_scene_qa.h"

#include <algorithm>
#include <map>
#include <optional>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/tabletop/tabletop_annotations.h"
#include "vla/sim/worlds/tabletop/tabletop_held_out_combinations.h"
#include "vla/sim/worlds/tabletop/tabletop_reference.h"

namespace vla::sim::tabletop {
namespace {

// Every wording keeps the first two words ("describe the", "identify the": describe() always
// starts with "the"), so qa_eval's per-kind grouping does not split a kind by paraphrase.
const ParaphraseSplits& caption_splits() {
  static const ParaphraseSplits s = make_paraphrase_splits(
      {"Describe the scene.", "Describe the table.", "Describe the objects on the table.",
       "Describe the whole tabletop."});
  return s;
}

const ParaphraseSplits& referring_splits() {
  static const ParaphraseSplits s = make_paraphrase_splits(
      {"Identify {ref}.", "Identify the object that is {ref}.", "Identify the one meant by {ref}.",
       "Identify the item called {ref}."});
  return s;
}

std::string form_name(ReferenceForm form) {
  switch (form) {
    case ReferenceForm::kKind:
      return "kind";
    case ReferenceForm::kColourKind:
      return "colour_kind";
    case ReferenceForm::kColourOnly:
      return "colour_only";
    case ReferenceForm::kSuperlative:
      return "superlative";
    case ReferenceForm::kNegation:
      return "negation";
    case ReferenceForm::kRelational:
      return "relational";
  }
  return "unknown";
}

std::string fill(std::string text, const std::string& ref) {
  const std::size_t at = text.find("{ref}");
  if (at != std::string::npos) text.replace(at, 5, ref);
  return text;
}

template <class T>
const T& pick(const std::vector<T>& list, Rng& rng) {
  return list[static_cast<std::size_t>(
      rng.uniform_int(0, static_cast<std::int64_t>(list.size()) - 1))];
}

// The annotation questions, types in a seeded order and round-robin over them, so a scene's few
// qa rows cover several skills instead of, say, every count question first.
std::vector<QaPair> qa_pool(const TabletopScene& scene, Rng& rng) {
  std::map<std::string, std::vector<QaPair>> by_type;
  std::vector<std::string> types;
  for (QaPair& p : scene_questions(scene, arm_workspace())) {
    if (by_type[p.type].empty()) types.push_back(p.type);
    by_type[p.type].push_back(std::move(p));
  }
  std::shuffle(types.begin(), types.end(), rng.engine());
  for (auto& [type, list] : by_type) std::shuffle(list.begin(), list.end(), rng.engine());
  std::vector<QaPair> out;
  for (std::size_t round = 0;; ++round) {
    bool any = false;
    for (const std::string& t : types) {
      if (round < by_type[t].size()) {
        out.push_back(by_type[t][round]);
        any = true;
      }
    }
    if (!any) break;
  }
  return out;
}

// Referring targets: graspable objects in a seeded order; held out, the object showing the
// held-out pair comes first so the split's referring rows test the novel combination.
std::vector<int> referring_targets(const TabletopScene& scene, bool held_out, Rng& rng) {
  std::vector<int> objects;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (scene.objects[i].graspable()) objects.push_back(static_cast<int>(i));
  }
  std::shuffle(objects.begin(), objects.end(), rng.engine());
  if (held_out) {
    for (int h : held_out_objects(scene)) {
      auto it = std::find(objects.begin(), objects.end(), h);
      if (it != objects.end()) std::rotate(objects.begin(), it, it + 1);
    }
  }
  return objects;
}

// A clear reference to `index`, preferring the forms that need reasoning (superlative,
// negation, relation) over colour + kind, which would let the answer be copied.
std::optional<Reference> referring_reference(const TabletopScene& scene, int index, Rng& rng) {
  const std::vector<Reference> all = unique_references(scene, index);
  std::vector<Reference> hard;
  for (const Reference& r : all) {
    if (r.form() != ReferenceForm::kKind && r.form() != ReferenceForm::kColourKind) {
      hard.push_back(r);
    }
  }
  if (!hard.empty()) return pick(hard, rng);
  if (!all.empty()) return pick(all, rng);
  return std::nullopt;
}

std::vector<SceneQaRow> referring_pool(const TabletopScene& scene, bool held_out, Rng& rng) {
  const auto& templates =
      referring_questions(held_out ? InstructionSplit::kHeldOut : InstructionSplit::kTrain);
  std::vector<SceneQaRow> out;
  for (int index : referring_targets(scene, held_out, rng)) {
    const std::optional<Reference> r = referring_reference(scene, index, rng);
    if (!r) continue;
    out.push_back({SceneQaKind::kReferring, fill(pick(templates, rng), describe(*r, 0)),
                   answer_name(scene.objects[static_cast<std::size_t>(index)]),
                   form_name(r->form()), index});
  }
  return out;
}

// Reads the front image of the scene of each seed from an env of its own.
class TabletopQaSource : public QaSource {
 public:
  explicit TabletopQaSource(const TabletopConfig& config) : env_(config) {}
  QaScene scene(std::uint64_t scene_seed, int questions, bool held_out) override {
    TaskSpec spec;
    spec.target = scene_qa_family(held_out);
    spec.action_interface = ActionInterface::kJointPosition;
    env_.reset(scene_seed, spec);
    QaScene out;
    out.image = env_.observe().images.at("front");
    for (const SceneQaRow& row :
         scene_qa_rows(env_.scene(), questions, mix_seed(scene_seed, 0x717565), held_out)) {
      out.rows.emplace_back(row.question, row.answer);
    }
    return out;
  }

 private:
  TabletopEnv env_;
};

}  // namespace

std::string to_string(SceneQaKind kind) {
  switch (kind) {
    case SceneQaKind::kCaption:
      return "caption";
    case SceneQaKind::kQa:
      return "qa";
    case SceneQaKind::kReferring:
      return "referring";
  }
  return "unknown";
}

std::vector<std::string> caption_questions(InstructionSplit split) {
  return caption_splits().get(split);
}

std::vector<std::string> referring_questions(InstructionSplit split) {
  return referring_splits().get(split);
}

std::string scene_qa_family(bool held_out) {
  return held_out ? kNovelComboFamily : "pick_place";
}

std::string answer_name(const TabletopObject& object) {
  const std::string n = object.kind == kTape ? "tape roll" : noun(object.kind);
  return object.color.empty() ? "the " + n : "the " + object.color + " " + n;
}

std::vector<SceneQaRow> scene_qa_rows(const TabletopScene& scene, int count, std::uint64_t seed,
                                      bool held_out) {
  if (count < 1) throw_invalid_argument("tabletop scene QA: count must be >= 1");
  Rng rng(seed);
  const InstructionSplit split = held_out ? InstructionSplit::kHeldOut : InstructionSplit::kTrain;
  const std::vector<QaPair> qa = qa_pool(scene, rng);
  const std::vector<SceneQaRow> referring = referring_pool(scene, held_out, rng);
  const SceneQaRow caption_row{SceneQaKind::kCaption, pick(caption_questions(split), rng),
                               caption(scene, arm_workspace()), "caption", -1};
  // caption, qa, referring rotated by the seed (a dataset with one row per scene still sees all
  // three kinds equally often), then qa and referring alternating; a pool that runs out starts
  // over, so there are always `count` rows.
  const int start = static_cast<int>(rng.uniform_int(0, 2));
  std::size_t next_qa = 0, next_ref = 0;
  std::vector<SceneQaRow> out;
  for (int k = 0; k < count; ++k) {
    int slot = k < 3 ? (start + k) % 3 : 1 + (k - 3) % 2;
    if (slot == 2 && referring.empty()) slot = 1;
    if (slot == 1 && qa.empty()) slot = referring.empty() ? 0 : 2;
    if (slot == 0) {
      out.push_back(caption_row);
    } else if (slot == 1) {
      const QaPair& p = qa[next_qa++ % qa.size()];
      out.push_back({SceneQaKind::kQa, p.question, p.answer, p.type, -1});
    } else {
      out.push_back(referring[next_ref++ % referring.size()]);
    }
  }
  return out;
}

std::unique_ptr<QaSource> make_scene_qa_source(const TabletopConfig& config) {
  return std::make_unique<TabletopQaSource>(config);
}

}  // namespace vla::sim::tabletop
