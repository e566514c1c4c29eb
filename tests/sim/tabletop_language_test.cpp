// The tabletop world's language side: templates and their split, the referring-expression
// resolver, task sampling over random scenes, and the seed-002 annotations.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/tabletop/tabletop_annotations.h"
#include "vla/sim/worlds/tabletop/tabletop_instructions.h"
#include "vla/sim/worlds/tabletop/tabletop_layout.h"
#include "vla/sim/worlds/tabletop/tabletop_reference.h"
#include "vla/sim/worlds/tabletop/tabletop_task_source.h"
#include "vla/sim/worlds/tabletop/tabletop_tasks.h"

namespace vla::sim::tabletop {
namespace {

const std::array<const char*, 8> kColours = {"red",    "green",  "blue",  "yellow",
                                             "orange", "purple", "white", "black"};
const std::array<const char*, 4> kKinds = {kCube, kCylinder, kTape, kSponge};
const std::set<std::string> kVerbs = {"pick_place", "stack", "push", "stay"};

TabletopObject object(const std::string& name, const std::string& kind, const std::string& colour,
                      double x, double y, double size = 0.04, double height = 0.04) {
  TabletopObject o;
  o.name = name;
  o.kind = kind;
  o.color = colour;
  o.size_m = size;
  o.height_m = height;
  o.position = {x, y, height / 2};
  return o;
}

// 3–7 graspable objects of random kind, colour and size on the 0.6 × 0.8 m region in front of
// the robot, plus a bin and a bowl, none overlapping.
TabletopScene random_scene(std::uint64_t seed) {
  Rng rng(seed);
  TabletopScene s;
  auto place = [&](TabletopObject o) {
    for (int tries = 0; tries < 500; ++tries) {
      const double r = o.size_m / 2;
      o.position[0] = rng.uniform(0.15 + r, 0.75 - r);
      o.position[1] = rng.uniform(-0.40 + r, 0.40 - r);
      const bool free = std::all_of(s.objects.begin(), s.objects.end(), [&](const auto& p) {
        return std::hypot(p.position[0] - o.position[0], p.position[1] - o.position[1]) >
               r + p.size_m / 2 + 0.02;
      });
      if (free) {
        s.objects.push_back(o);
        return;
      }
    }
  };
  place(object("bin", kBin, "black", 0, 0, 0.18, 0.10));
  place(object("bowl", kBowl, "white", 0, 0, 0.15, 0.05));
  const int n = static_cast<int>(rng.uniform_int(3, 7));
  for (int i = 0; i < n; ++i) {
    const std::string kind = kKinds[static_cast<std::size_t>(rng.uniform_int(0, 3))];
    const std::string colour = kColours[static_cast<std::size_t>(rng.uniform_int(0, 7))];
    double size = rng.uniform(0.03, 0.06), height = size;
    if (kind == kCylinder) height = rng.uniform(0.04, 0.10);
    if (kind == kTape) height = rng.uniform(0.02, 0.03), size = rng.uniform(0.05, 0.07);
    if (kind == kSponge) size = rng.uniform(0.06, 0.09), height = 0.03;
    place(object(kind + "_" + std::to_string(i), kind, colour, 0, 0, size, height));
  }
  return s;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool has_kind(const TabletopScene& s, const std::string& kind) {
  return std::any_of(s.objects.begin(), s.objects.end(),
                     [&](const TabletopObject& o) { return o.kind == kind; });
}

ErrorCategory category_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.category();
  }
  ADD_FAILURE() << "expected vla::Error";
  return ErrorCategory::kInternal;
}

TEST(TabletopInstructions, FamiliesHaveFortyPlusTemplatesAndAFixedSplit) {
  ASSERT_EQ(task_families(), (std::vector<std::string>{"pick_place", "attribute", "relational",
                                                       "two_step", "context", "bell"}));
  for (const std::string& f : task_families()) {
    const auto& all = paraphrase_templates(f, InstructionSplit::kAll);
    const auto& train = paraphrase_templates(f, InstructionSplit::kTrain);
    const auto& held = paraphrase_templates(f, InstructionSplit::kHeldOut);
    EXPECT_GE(all.size(), 40u) << f;
    EXPECT_EQ(train.size() + held.size(), all.size()) << f;
    EXPECT_EQ(held.size(), all.size() / 4) << f;
    EXPECT_EQ(std::set<std::string>(all.begin(), all.end()).size(), all.size()) << f << " repeats";
    const std::set<std::string> held_set(held.begin(), held.end());
    for (const std::string& t : train) EXPECT_FALSE(held_set.count(t)) << f << ": " << t;
    for (std::size_t i = 0; i < all.size(); ++i) {
      EXPECT_EQ(held_set.count(all[i]) == 1, i % 4 == 3) << f << " index " << i;
      const std::vector<std::string> keys =
          f == "two_step"  ? std::vector<std::string>{"{first}", "{second}"}
          : f == "context" ? std::vector<std::string>{"{situation}", "{want}"}
                           : std::vector<std::string>{"{object}", "{place}"};
      for (const std::string& k : keys) EXPECT_NE(all[i].find(k), std::string::npos) << all[i];
    }
  }
}

TEST(TabletopInstructions, UnknownFamiliesAndPlaceholdersThrow) {
  const TabletopScene scene = random_scene(1);
  EXPECT_EQ(category_of([] { paraphrase_templates("dance"); }), ErrorCategory::kInvalidArgument);
  EXPECT_EQ(category_of([&] { sample_task(scene, "dance", 1, InstructionSplit::kTrain); }),
            ErrorCategory::kInvalidArgument);
  EXPECT_EQ(category_of([] {
              fill_template("Put {object} in {place}.", {{"object", "x"}});
            }),
            ErrorCategory::kInvalidArgument);
  EXPECT_EQ(fill_template("{object} goes in {place}.", {{"object", "the cube"}, {"place", "it"}}),
            "The cube goes in it.");
  EXPECT_EQ(category_of([] { direction_phrase(0.5, 0.5); }), ErrorCategory::kInvalidArgument);
}

// Robot at the origin facing +x: left = +y, in front = smaller x.
TEST(TabletopReference, ResolvesAttributesRelationsAndNegation) {
  TabletopScene s;
  s.objects = {object("bowl", kBowl, "white", 0.45, 0.0, 0.15, 0.05),
               object("bin", kBin, "black", 0.65, 0.0, 0.18, 0.10),
               object("cube_0", kCube, "red", 0.45, 0.20, 0.06),
               object("cube_1", kCube, "blue", 0.30, -0.20, 0.04),
               object("cyl_0", kCylinder, "blue", 0.60, 0.25, 0.04, 0.08)};
  auto ref = [](std::string cat, std::string colour = "") { return make_reference(cat, colour); };
  Reference left = ref(kCube);
  left.relation = Relation::kLeftOf;
  left.anchor_category = kBowl;
  EXPECT_EQ(resolve(s, left), (std::vector<int>{2}));
  EXPECT_TRUE(is_clear(s, left, 2));
  EXPECT_EQ(describe(left), "the cube left of the bowl");
  left.relation = Relation::kRightOf;
  EXPECT_EQ(resolve(s, left), (std::vector<int>{3}));
  left.relation = Relation::kInFrontOf;  // closer to the robot than the bowl
  EXPECT_EQ(resolve(s, left), (std::vector<int>{3}));
  left.relation = Relation::kBehind;
  EXPECT_TRUE(resolve(s, left).empty());  // the red cube is level with the bowl
  left.relation = Relation::kClosestTo;
  left.anchor_category = kBin;
  EXPECT_EQ(resolve(s, left), (std::vector<int>{2}));

  Reference not_blue = ref(kCube);
  not_blue.not_colour = "blue";
  EXPECT_EQ(resolve(s, not_blue), (std::vector<int>{2}));
  EXPECT_EQ(describe(not_blue), "the cube that is not blue");
  Reference biggest = ref(kCube);
  biggest.superlative = Superlative::kBiggest;
  EXPECT_EQ(resolve(s, biggest), (std::vector<int>{2}));
  EXPECT_TRUE(is_clear(s, biggest, 2));
  s.objects[3].size_m = 0.058;  // nearly the same size: true but not clear
  EXPECT_EQ(resolve(s, biggest), (std::vector<int>{2}));
  EXPECT_FALSE(is_clear(s, biggest, 2));

  EXPECT_EQ(resolve(s, ref(kCube)).size(), 2u);
  EXPECT_EQ(resolve(s, ref("block", "blue")), (std::vector<int>{3, 4}));
  EXPECT_EQ(resolve(s, ref("object", "red")), (std::vector<int>{2}));
  // An anchor that its words do not single out resolves nothing.
  Reference by_cube = ref(kCylinder);
  by_cube.relation = Relation::kLeftOf;
  by_cube.anchor_category = kCube;
  EXPECT_TRUE(resolve(s, by_cube).empty());
  by_cube.anchor_colour = "blue";
  EXPECT_EQ(resolve(s, by_cube), (std::vector<int>{4}));
  EXPECT_EQ(category_of([&] { resolve(s, ref("dragon")); }), ErrorCategory::kInvalidArgument);

  for (const Reference& r : unique_references(s, 2)) EXPECT_TRUE(is_clear(s, r, 2)) << describe(r);
  EXPECT_EQ(simplest_reference(s, 4)->form(), ReferenceForm::kKind);  // "the cylinder"
}

// Every family over 200 random scenes: achievable steps, valid verbs, and every mention picked
// out uniquely and clearly by the words in the instruction.
TEST(TabletopTasks, EveryFamilyOnRandomScenesNamesObjectsUniquely) {
  for (const std::string& family : task_families()) {
    int made = 0;
    std::map<ReferenceForm, int> forms;
    for (std::uint64_t seed = 0; seed < 200; ++seed) {
      const TabletopScene scene = random_scene(1000 + seed);
      if (family == "bell" && !has_kind(scene, kTape)) {
        EXPECT_EQ(category_of([&] { draft_task(scene, family, seed); }),
                  ErrorCategory::kInvalidArgument);
        continue;
      }
      const TaskDraft d = draft_task(scene, family, seed, InstructionSplit::kTrain);
      ++made;
      const TabletopTask& t = d.task;
      EXPECT_EQ(t.family, family);
      EXPECT_EQ(t.requires_bell, family == "bell");
      EXPECT_FALSE(is_held_out_index(d.template_index));
      EXPECT_EQ(t.instruction.find('{'), std::string::npos) << t.instruction;
      ASSERT_EQ(t.steps.size(), family == "two_step" ? 2u : 1u) << t.instruction;
      for (const TaskStep& st : t.steps) {
        EXPECT_TRUE(kVerbs.count(st.verb)) << st.verb;
        const int o = scene.index_of(st.object);
        ASSERT_GE(o, 0) << st.object;
        EXPECT_LT(container_of(scene, o), 0) << "object already in a container";
        if (st.verb == "pick_place" || st.verb == "stack") {
          const int target = scene.index_of(st.target);
          ASSERT_GE(target, 0) << st.target;
          EXPECT_EQ(is_container(scene.objects[static_cast<std::size_t>(target)]),
                    st.verb == "pick_place");
          EXPECT_TRUE(scene.objects[static_cast<std::size_t>(o)].graspable());
        }
        if (st.verb == "push") {
          EXPECT_NEAR(std::hypot(st.push_dir[0], st.push_dir[1]), 1.0, 1e-9);
          EXPECT_GT(st.push_m, 0.0);
        }
      }
      std::set<std::string> named;
      for (const Mention& m : d.mentions) {
        const int i = scene.index_of(m.object);
        ASSERT_GE(i, 0);
        EXPECT_TRUE(is_clear(scene, m.reference, i))
            << family << ": '" << m.phrase << "' in '" << t.instruction << "'";
        if (m.phrase.empty()) {  // "Hand me …": the bowl is implied
          EXPECT_EQ(family, "context");
          EXPECT_EQ(m.object, "bowl");
        } else {
          EXPECT_NE(lower(t.instruction).find(lower(m.phrase)), std::string::npos)
              << m.phrase << " / " << t.instruction;
        }
        named.insert(m.object);
      }
      for (const TaskStep& st : t.steps) {
        EXPECT_TRUE(named.count(st.object)) << st.object;
        if (!st.target.empty()) {
          EXPECT_TRUE(named.count(st.target)) << st.target;
        }
      }
      const ReferenceForm f = d.mentions.front().reference.form();
      ++forms[f];
      if (family == "context") {
        // The request names a need, never the kind.
        const std::string kind =
            scene.objects[static_cast<std::size_t>(scene.index_of(t.steps[0].object))].kind;
        EXPECT_EQ(lower(t.instruction).find(kind), std::string::npos) << t.instruction;
      }
      if (family == "bell") {
        EXPECT_EQ(scene.objects[static_cast<std::size_t>(scene.index_of(t.steps[0].object))].kind,
                  kTape);
        EXPECT_EQ(t.steps[0].target, "bin");
      }
    }
    EXPECT_GE(made, family == "bell" ? 100 : 200) << family;
    if (family == "attribute") {
      EXPECT_GT(forms[ReferenceForm::kSuperlative] + forms[ReferenceForm::kNegation], 100);
    }
    if (family == "relational") {
      EXPECT_GT(forms[ReferenceForm::kRelational], 190);
    }
  }
}

TEST(TabletopTasks, DeterministicInSeedAndVariedAcrossSeeds) {
  const TabletopScene scene = random_scene(77);
  for (const std::string& family : task_families()) {
    if (family == "bell" && !has_kind(scene, kTape)) continue;
    std::set<std::string> seen;
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
      const TabletopTask a = sample_task(scene, family, seed, InstructionSplit::kTrain);
      const TabletopTask b = sample_task(scene, family, seed, InstructionSplit::kTrain);
      EXPECT_EQ(a.instruction, b.instruction);
      ASSERT_EQ(a.steps.size(), b.steps.size());
      for (std::size_t i = 0; i < a.steps.size(); ++i) {
        EXPECT_EQ(a.steps[i].object, b.steps[i].object);
        EXPECT_EQ(a.steps[i].target, b.steps[i].target);
        EXPECT_EQ(a.steps[i].push_dir, b.steps[i].push_dir);
      }
      seen.insert(a.instruction);
    }
    EXPECT_GE(seen.size(), 10u) << family;
  }
}

TEST(TabletopTasks, HeldOutTemplatesNeverSampledForTraining) {
  const TabletopScene scene = random_scene(5);
  for (const std::string family : {"pick_place", "two_step", "context"}) {
    std::set<std::size_t> train, held;
    for (std::uint64_t seed = 0; seed < 300; ++seed) {
      train.insert(draft_task(scene, family, seed, InstructionSplit::kTrain).template_index);
      held.insert(draft_task(scene, family, seed, InstructionSplit::kHeldOut).template_index);
    }
    for (std::size_t i : train) EXPECT_FALSE(is_held_out_index(i)) << family << " " << i;
    for (std::size_t i : held) EXPECT_TRUE(is_held_out_index(i)) << family << " " << i;
    EXPECT_GE(train.size(), 30u);  // the sampler reaches most of the list
    EXPECT_GE(held.size(), 10u);
  }
}

TEST(TabletopTasks, FallsBackAndThrowsOnlyWhenImpossible) {
  // One red cube, one blue cylinder of the same volume: no superlative, but negation works.
  TabletopScene s;
  s.objects = {object("bin", kBin, "black", 0.6, -0.2, 0.18, 0.1),
               object("bowl", kBowl, "white", 0.6, 0.2, 0.15, 0.05),
               object("cube_0", kCube, "red", 0.35, 0.1),
               object("cyl_0", kCylinder, "blue", 0.35, -0.1)};
  const TaskDraft d = draft_task(s, "attribute", 3);
  EXPECT_EQ(d.mentions[0].reference.form(), ReferenceForm::kNegation) << d.task.instruction;
  // Two identical red cubes side by side: pick_place falls back to another wording.
  s.objects[3] = object("cube_1", kCube, "red", 0.35, -0.1);
  const TaskDraft p = draft_task(s, "pick_place", 3);
  EXPECT_NE(p.mentions[0].reference.form(), ReferenceForm::kColourKind) << p.task.instruction;
  EXPECT_TRUE(is_clear(s, p.mentions[0].reference, s.index_of(p.task.steps[0].object)));
  // No tape: the bell task cannot be posed.
  EXPECT_EQ(category_of([&] { draft_task(s, "bell", 1); }), ErrorCategory::kInvalidArgument);
  s.objects.push_back(object("tape_0", kTape, "yellow", 0.3, 0.3, 0.06, 0.025));
  const TabletopTask b = sample_task(s, "bell", 1);
  EXPECT_TRUE(b.requires_bell);
  EXPECT_EQ(b.steps[0].object, "tape_0");
  EXPECT_EQ(b.steps[0].target, "bin");
  // Context: the two identical red cubes cannot be asked for; the tape can.
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const TaskDraft c = draft_task(s, "context", seed);
    EXPECT_EQ(c.task.steps[0].object, "tape_0") << c.task.instruction;
    EXPECT_EQ(c.task.steps[0].target, "bowl");  // the hand-over container
  }
}

std::string answer(const std::vector<QaPair>& qa, const std::string& question) {
  for (const QaPair& q : qa) {
    if (q.question == question) return q.answer;
  }
  return "<not asked>";
}

TEST(TabletopAnnotations, AnswersAreCorrectOnAConstructedScene) {
  TabletopScene s;
  // Inside the arm's reach (arm_workspace(): x 0.09..0.46, y -0.41..0.41, thirds for layout).
  s.objects = {object("bowl", kBowl, "white", 0.32, 0.0, 0.13, 0.045),
               object("bin", kBin, "black", 0.30, -0.25, 0.16, 0.075),
               object("cube_0", kCube, "red", 0.28, 0.22),
               object("cube_1", kCube, "green", 0.31, -0.26),  // inside the bin
               object("cube_2", kCube, "blue", 0.45, 0.16),
               object("cyl_0", kCylinder, "red", 0.17, 0.05, 0.04, 0.08)};
  const std::vector<QaPair> qa = scene_questions(s);
  EXPECT_EQ(answer(qa, "How many cubes are there?"), "3");
  EXPECT_EQ(answer(qa, "How many cylinders are there?"), "1");
  EXPECT_EQ(answer(qa, "How many sponges are there?"), "0");
  EXPECT_EQ(answer(qa, "Is there a sponge on the table?"), "no");
  EXPECT_EQ(answer(qa, "How many red objects are there?"), "2");
  EXPECT_EQ(answer(qa, "How many objects could you pick up?"), "4");
  EXPECT_EQ(answer(qa, "Is the green cube in the bin?"), "yes");
  EXPECT_EQ(answer(qa, "Is the red cube in the bin?"), "no");
  EXPECT_EQ(answer(qa, "Where is the green cube?"), "in the bin");
  EXPECT_EQ(answer(qa, "Where is the red cube?"), "on the left");
  EXPECT_EQ(answer(qa, "Where is the cylinder?"), "in the middle, near the robot");
  EXPECT_EQ(layout_phrase(s, 4), "on the left, far from the robot");  // the blue cube
  // A box wider than the reach (the old default) would put the farthest cube in the middle.
  EXPECT_EQ(layout_phrase(s, 4, Workspace{0.15, 0.75, -0.40, 0.40}), "on the left");
  EXPECT_EQ(category_of([&] { layout_phrase(s, 4, Workspace{}); }),
            ErrorCategory::kInvalidArgument);
  EXPECT_EQ(answer(qa, "What colour is the cylinder?"), "red");
  EXPECT_EQ(answer(qa, "What is to the left of the bowl?"),
            "a red cube, a blue cube and a red cylinder");
  EXPECT_EQ(answer(qa, "What is behind the bowl?"), "a blue cube");
  EXPECT_EQ(answer(qa, "What is in front of the bowl?"), "a red cube and a red cylinder");
  EXPECT_EQ(answer(qa, "What is to the right of the bowl?"), "nothing");  // the green one is binned
  EXPECT_EQ(answer(qa, "Which object is closest to the bowl?"), "the cylinder");
  const std::string cap = caption(s);
  EXPECT_NE(cap.find("4 objects"), std::string::npos) << cap;
  EXPECT_NE(cap.find("a red cube on the left"), std::string::npos) << cap;
  EXPECT_NE(cap.find("a green cube in the bin"), std::string::npos) << cap;
  EXPECT_NE(cap.find("The bowl is in the centre of the table"), std::string::npos) << cap;
}

// The world's scenes (sample_scene) and annotation_json use the arm's workspace, so real
// episodes get every layout word, "far from the robot" included.
TEST(TabletopAnnotations, WorldScenesUseEveryLayoutWord) {
  std::map<std::string, int> seen;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const TabletopScene scene = sample_scene(seed);
    const std::string caption_text =
        annotation_json(scene, make_task(scene, "pick_place", seed, false), seed)["caption"];
    EXPECT_EQ(caption_text, caption(scene));
    for (const char* word :
         {"near the robot", "far from the robot", "on the left", "on the right"}) {
      if (caption_text.find(word) != std::string::npos) ++seen[word];
    }
  }
  for (const char* word : {"near the robot", "far from the robot", "on the left", "on the right"}) {
    EXPECT_GE(seen[word], 3) << word;
  }
}

TEST(TabletopAnnotations, EveryEpisodeGetsAllFourTypesDeterministically) {
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    const TabletopScene scene = random_scene(5000 + seed);
    const std::string& family = task_families()[seed % task_families().size()];
    if (family == "bell" && !has_kind(scene, kTape)) continue;
    const TabletopTask task = sample_task(scene, family, seed);
    const SceneAnnotations a = annotate(scene, task, seed);
    const SceneAnnotations b = annotate(scene, task, seed);
    EXPECT_EQ(a.caption, b.caption);
    EXPECT_EQ(a.rewritten_commands, b.rewritten_commands);
    EXPECT_EQ(a.context_instruction, b.context_instruction);
    ASSERT_EQ(a.qa.size(), b.qa.size());
    for (std::size_t i = 0; i < a.qa.size(); ++i) EXPECT_EQ(a.qa[i].question, b.qa[i].question);

    for (const TabletopObject& o : scene.objects) {
      if (o.graspable()) {
        EXPECT_NE(a.caption.find(indefinite(o)), std::string::npos) << a.caption;
      }
    }
    ASSERT_EQ(a.qa.size(), static_cast<std::size_t>(kQaPerEpisode));
    EXPECT_EQ(a.qa.front().type, "task");
    std::set<std::string> questions, types;
    for (const QaPair& q : a.qa) {
      questions.insert(q.question);
      types.insert(q.type);
      EXPECT_FALSE(q.answer.empty());
    }
    EXPECT_EQ(questions.size(), a.qa.size());
    EXPECT_GE(types.size(), 5u);
    EXPECT_GE(a.rewritten_commands.size(), 3u) << task.instruction;
    const std::set<std::string> distinct(a.rewritten_commands.begin(), a.rewritten_commands.end());
    EXPECT_EQ(distinct.size(), a.rewritten_commands.size());
    EXPECT_FALSE(distinct.count(task.instruction));
    for (const std::string& r : a.rewritten_commands) EXPECT_EQ(r.find('{'), std::string::npos);
    const std::string kind =
        scene.objects[static_cast<std::size_t>(scene.index_of(task.steps[0].object))].kind;
    if (task.steps[0].verb == "pick_place") {  // a stack target's name may say its kind
      EXPECT_FALSE(a.context_instruction.empty()) << task.instruction;
      EXPECT_EQ(lower(a.context_instruction).find(kind), std::string::npos)
          << a.context_instruction;
    }
  }
}

TEST(TabletopAnnotations, NegativeBellEpisodesStillTalkAboutTheTape) {
  TabletopScene s = random_scene(9);
  s.objects.push_back(object("tape_9", kTape, "orange", 0.2, 0.35, 0.06, 0.025));
  TabletopTask t = sample_task(s, "bell", 4);
  t.steps = {TaskStep{"stay", "", "", {1.0, 0.0}, 0.0}};
  const SceneAnnotations a = annotate(s, t, 4);
  EXPECT_FALSE(a.rewritten_commands.empty());
  EXPECT_EQ(a.context_instruction.rfind("Wait for the bell.", 0), 0u) << a.context_instruction;
  t.steps = {TaskStep{"pick_place", "ghost", "bin", {1.0, 0.0}, 0.0}};
  EXPECT_EQ(category_of([&] { annotate(s, t, 4); }), ErrorCategory::kInvalidArgument);
}

}  // namespace
}  // namespace vla::sim::tabletop
