// The tabletop world's instruct families (negation, tool_use, subtask, novel_combo), the held-out
// (kind, colour) combinations and the "instruct" benchmark suite built from them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <set>
#include <string>

#include "vla/core/error.h"
#include "vla/sim/worlds/tabletop/tabletop_env.h"
#include "vla/sim/worlds/tabletop/tabletop_expert.h"
#include "vla/sim/worlds/tabletop/tabletop_held_out_combinations.h"
#include "vla/sim/worlds/tabletop/tabletop_instruct_families.h"
#include "vla/sim/worlds/tabletop/tabletop_instruct_suite.h"
#include "vla/sim/worlds/tabletop/tabletop_layout.h"
#include "vla/sim/worlds/tabletop/tabletop_task_source.h"
#include "vla/sim/worlds/tabletop/tabletop_world.h"

namespace vla::sim::tabletop {
namespace {

std::string lower_case(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

const TabletopObject& object(const TabletopScene& scene, const std::string& name) {
  return scene.objects[static_cast<std::size_t>(scene.index_of(name))];
}

// Every mention resolves clearly, and its words (when it has any) are in the instruction.
void expect_clear_mentions(const TabletopScene& scene, const TaskDraft& d) {
  for (const Mention& m : d.mentions) {
    const int i = scene.index_of(m.object);
    ASSERT_GE(i, 0) << m.object;
    EXPECT_TRUE(is_clear(scene, m.reference, i)) << m.phrase << " / " << d.task.instruction;
    if (!m.phrase.empty()) {
      EXPECT_NE(lower_case(d.task.instruction).find(lower_case(m.phrase)), std::string::npos)
          << m.phrase << " / " << d.task.instruction;
    }
  }
  EXPECT_EQ(d.task.instruction.find('{'), std::string::npos) << d.task.instruction;
}

TEST(TabletopInstructFamilies, FortyEightTemplatesWithEveryFourthHeldOut) {
  for (const std::string& f : instruct_families()) {
    EXPECT_NO_THROW(check_family(f));
    EXPECT_EQ(paraphrase_templates(f, InstructionSplit::kAll).size(), 48u) << f;
    EXPECT_EQ(paraphrase_templates(f, InstructionSplit::kTrain).size(), 36u) << f;
    EXPECT_EQ(paraphrase_templates(f, InstructionSplit::kHeldOut).size(), 12u) << f;
    EXPECT_EQ(paraphrase_templates(f, InstructionSplit::kHeldOut)[0],
              paraphrase_templates(f, InstructionSplit::kAll)[3])
        << f;
    // Not recorded by default: the world's targets stay the six recorded families.
    const auto& recorded = task_families();
    EXPECT_EQ(std::find(recorded.begin(), recorded.end(), f), recorded.end()) << f;
  }
  EXPECT_THROW(draft_instruct_task(episode_scene(1, "pick_place"), "pick_place", 1,
                                   InstructionSplit::kTrain),
               Error);
}

TEST(TabletopInstructFamilies, NegationNeverPicksTheExcludedColour) {
  int made = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const TabletopScene scene = episode_scene(seed, "negation");
    TaskDraft d;
    try {
      d = draft_task(scene, "negation", seed);
    } catch (const Error&) {
      continue;
    }
    ++made;
    expect_clear_mentions(scene, d);
    ASSERT_EQ(d.task.steps.size(), 1u);
    const Reference& r = d.mentions.front().reference;
    ASSERT_EQ(r.form(), ReferenceForm::kNegation) << d.task.instruction;
    const TabletopObject& picked = object(scene, d.task.steps[0].object);
    EXPECT_NE(picked.color, r.not_colour) << d.task.instruction;
    EXPECT_TRUE(in_category(picked, r.category));
    // Something the negation excludes is on the table.
    EXPECT_TRUE(std::any_of(scene.objects.begin(), scene.objects.end(), [&](const auto& o) {
      return o.name != picked.name && in_category(o, r.category) && o.color == r.not_colour;
    })) << d.task.instruction;
    EXPECT_NE(lower_case(d.task.instruction).find(r.not_colour), std::string::npos);
  }
  EXPECT_GE(made, 90);  // about half the scenes have a negation that does work (108 of 200)
}

TEST(TabletopInstructFamilies, ToolUseNamesTheUseNeverTheKind) {
  int made = 0;
  std::set<std::string> kinds;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const TabletopScene scene = episode_scene(seed, "tool_use");
    const TaskDraft d =
        draft_task(scene, "tool_use", seed);  // a sponge and a tape are always there
    ++made;
    expect_clear_mentions(scene, d);
    const TabletopObject& picked = object(scene, d.task.steps[0].object);
    kinds.insert(picked.kind);
    EXPECT_EQ(lower_case(d.task.instruction).find(picked.kind), std::string::npos)
        << d.task.instruction;
    const auto use = std::find_if(tool_uses().begin(), tool_uses().end(),
                                  [&](const ToolUse& u) { return u.kind == picked.kind; });
    ASSERT_NE(use, tool_uses().end());
    EXPECT_TRUE(std::any_of(use->uses.begin(), use->uses.end(), [&](const std::string& s) {
      return d.task.instruction.find(s) != std::string::npos;
    })) << d.task.instruction;
    EXPECT_EQ(std::count_if(scene.objects.begin(), scene.objects.end(),
                            [&](const auto& o) { return o.kind == picked.kind; }),
              1);
  }
  EXPECT_EQ(made, 200);
  EXPECT_EQ(kinds, (std::set<std::string>{kSponge, kTape, kCylinder}));
}

TEST(TabletopInstructFamilies, SubtaskIsTheTowersFirstMove) {
  int made = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const TabletopScene scene = episode_scene(seed, "subtask");
    TaskDraft d;
    try {
      d = draft_task(scene, "subtask", seed);
    } catch (const Error&) {
      continue;
    }
    ++made;
    expect_clear_mentions(scene, d);
    ASSERT_EQ(d.task.steps.size(), 1u);
    ASSERT_EQ(d.mentions.size(), 3u);  // top, middle, bottom
    EXPECT_EQ(d.task.steps[0].verb, "stack");
    EXPECT_EQ(d.task.steps[0].object, d.mentions[1].object);
    EXPECT_EQ(d.task.steps[0].target, d.mentions[2].object);
    EXPECT_EQ(object(scene, d.task.steps[0].target).kind, kCube);
  }
  EXPECT_GE(made, 150);
}

TEST(TabletopInstructFamilies, DeterministicAndHeldOutOnlyWhenAsked) {
  for (const std::string& f : instruct_families()) {
    std::set<std::string> texts;
    for (std::uint64_t seed = 0; seed < 40; ++seed) {
      const TabletopScene scene = episode_scene(seed, f);
      for (const InstructionSplit split : {InstructionSplit::kTrain, InstructionSplit::kHeldOut}) {
        TaskDraft a, b;
        try {
          a = draft_task(scene, f, seed, split);
        } catch (const Error&) {
          continue;
        }
        b = draft_task(episode_scene(seed, f), f, seed, split);
        EXPECT_EQ(a.task.instruction, b.task.instruction);
        EXPECT_EQ(a.task.steps[0].object, b.task.steps[0].object);
        EXPECT_EQ(a.template_index, b.template_index);
        EXPECT_EQ(is_held_out_index(a.template_index), split == InstructionSplit::kHeldOut) << f;
        texts.insert(a.task.instruction);
      }
    }
    EXPECT_GT(texts.size(), 20u) << f;
  }
}

TEST(TabletopHeldOutCombinations, NeverInTrainingScenesOnlyInNovelCombo) {
  int raw_with_pair = 0;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    const TabletopScene raw = sample_scene(seed);
    raw_with_pair += held_out_objects(raw).empty() ? 0 : 1;
    for (const std::string& f : task_families()) {
      const TabletopScene s = episode_scene(seed, f);
      EXPECT_TRUE(held_out_objects(s).empty()) << f << " seed " << seed;
      ASSERT_EQ(s.objects.size(), raw.objects.size());
      std::set<std::string> cube_colours, cylinder_colours;
      for (std::size_t i = 0; i < s.objects.size(); ++i) {
        EXPECT_EQ(s.objects[i].position, raw.objects[i].position);  // only colours change
        if (s.objects[i].kind == kCube) EXPECT_TRUE(cube_colours.insert(s.objects[i].color).second);
        if (s.objects[i].kind == kCylinder) {
          EXPECT_TRUE(cylinder_colours.insert(s.objects[i].color).second);
        }
      }
    }
    const TabletopScene novel = episode_scene(seed, kNovelComboFamily);
    ASSERT_EQ(held_out_objects(novel).size(), 1u) << seed;
    const TaskDraft d = draft_task(novel, kNovelComboFamily, seed);
    expect_clear_mentions(novel, d);
    const TabletopObject& picked = object(novel, d.task.steps[0].object);
    EXPECT_TRUE(is_held_out_combination(picked.kind, picked.color));
    EXPECT_NE(lower_case(d.task.instruction).find(picked.color), std::string::npos);
  }
  EXPECT_GT(raw_with_pair, 100);  // the exclusion has work to do

  // The env (and so every recorder, which resets it) shows no pair outside novel_combo.
  TabletopConfig config;
  config.render = false;
  TabletopEnv env(config);
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    TaskSpec task;
    task.target = "pick_place";
    task.action_interface = ActionInterface::kJointPosition;
    env.reset(seed, task);
    EXPECT_TRUE(held_out_objects(env.scene()).empty());
    task.target = kNovelComboFamily;
    env.reset(seed, task);
    EXPECT_EQ(held_out_objects(env.scene()).size(), 1u);
  }
}

TEST(TabletopInstructSuite, FortyPlusTemplatesWhoseSeedsReproduceTheirEpisodes) {
  const World& world = tabletop_world();
  ASSERT_FALSE(world.suites().empty());
  ASSERT_EQ(world.suites().front(), "instruct");  // then "bell" (tabletop_bell_suite_test.cpp)
  EXPECT_THROW(world.suite("simpler", {}), Error);
  SuiteRequest request;
  request.episodes_per_template = 1;
  const BenchmarkSuite suite = world.suite("instruct", request);
  EXPECT_GE(suite.templates.size(), 40u);
  EXPECT_EQ(suite.templates.size(), 56u);
  EXPECT_EQ(suite.categories.size(), 9u);
  ASSERT_EQ(suite.episodes.size(), suite.templates.size());
  std::set<std::string> ids, categories;
  for (const SuiteTemplate& t : suite.templates) {
    EXPECT_TRUE(ids.insert(t.id).second) << t.id;
    categories.insert(t.category);
    EXPECT_EQ(t.held_out, t.category == "held_out_paraphrase") << t.id;
    EXPECT_EQ(is_held_out_index(t.template_index), t.held_out) << t.id;
  }
  EXPECT_EQ(categories.size(), suite.categories.size());
  for (std::size_t i = 0; i < suite.episodes.size(); ++i) {
    const SuiteEpisode& e = suite.episodes[i];
    const SuiteTemplate& t = suite.templates[i];
    EXPECT_EQ(e.template_id, t.id);
    const TaskDraft d =
        make_task_draft(episode_scene(e.seed, t.family), t.family, e.seed, t.held_out);
    EXPECT_EQ(d.template_index, t.template_index) << t.id;
    EXPECT_EQ(d.task.instruction, e.instruction);
    if (t.category == "attribute" || t.category == "held_out_paraphrase") {
      for (const Mention& m : d.mentions) {
        EXPECT_NE(m.reference.form(), ReferenceForm::kNegation) << e.instruction;
      }
    }
  }
  // Same request, same suite; another seed, other episodes.
  EXPECT_EQ(world.suite("instruct", request).episodes[5].seed, suite.episodes[5].seed);
  request.seed = 1;
  EXPECT_NE(world.suite("instruct", request).episodes[5].seed, suite.episodes[5].seed);
  // The env says what the suite promised.
  TabletopConfig config;
  config.render = false;
  TabletopEnv env(config);
  for (std::size_t i = 0; i < suite.episodes.size(); i += 7) {
    sim::TaskSpec task = suite.episodes[i].task;
    task.action_interface = ActionInterface::kJointPosition;
    env.reset(suite.episodes[i].seed, task);
    EXPECT_EQ(env.task().instruction, suite.episodes[i].instruction);
  }
}

// A sparse scene ("graspables" setting): the suite keeps the templates such scenes support, and
// the env, given the same setting, shows what each episode names.
TEST(TabletopInstructSuite, SparseScenesKeepTheEpisodesTheEnvCanShow) {
  SuiteRequest request;
  request.episodes_per_template = 1;
  const std::size_t full = instruct_suite(request).episodes.size();
  request.settings = {{"graspables", 1}};
  const BenchmarkSuite sparse = instruct_suite(request);
  EXPECT_LT(sparse.episodes.size(), full);
  int atomic = 0;
  TabletopConfig config;
  config.render = false;
  config.graspables = 1;
  TabletopEnv env(config);
  for (const SuiteEpisode& e : sparse.episodes) {
    atomic += e.category == "atomic" ? 1 : 0;
    TaskSpec task = e.task;
    task.action_interface = ActionInterface::kJointPosition;
    env.reset(e.seed, task);
    EXPECT_EQ(env.task().instruction, e.instruction) << e.template_id;
    int graspable = 0;
    for (const TabletopObject& o : env.scene().objects) graspable += o.graspable() ? 1 : 0;
    EXPECT_EQ(graspable, 1) << e.template_id;
  }
  EXPECT_GE(atomic, 4);
  ASSERT_EQ(sparse.notes.size(), 1u);  // which templates were left out
  EXPECT_NE(sparse.notes[0].find("negation/"), std::string::npos) << sparse.notes[0];
}

// The scripted expert executes the new families' tasks (3 suite episodes each, 250 Hz physics).
TEST(TabletopInstructSuite, ExpertSolvesTheNewFamilies) {
  SuiteRequest request;
  request.episodes_per_template = 1;
  request.templates_per_category = 3;
  const BenchmarkSuite suite = instruct_suite(request);
  TabletopConfig config;
  config.render = false;
  config.physics_hz = 250;
  TabletopEnv env(config);
  const std::set<std::string> fresh = {"negation", "tool_use", "subtask", "novel_combination"};
  int runs = 0, successes = 0;
  std::string failed;
  for (const SuiteEpisode& e : suite.episodes) {
    if (!fresh.count(e.category)) continue;
    TaskSpec task = e.task;
    task.action_interface = ActionInterface::kJointPosition;
    env.reset(e.seed, task);
    TabletopExpert expert;
    expert.reset(env);
    StepResult r;
    int idle = 0;
    do {
      r = env.step(Action::vector(expert.act(env).joint_position()));
      if (expert.finished() && ++idle > 20) break;
    } while (!r.done);
    ++runs;
    successes += r.success ? 1 : 0;
    if (!r.success) failed += " " + e.template_id;
  }
  EXPECT_EQ(runs, 12);
  EXPECT_GE(successes, 11) << "failed:" << failed;
}

}  // namespace
}  // namespace vla::sim::tabletop
