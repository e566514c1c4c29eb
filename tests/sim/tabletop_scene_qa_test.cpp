// Tabletop scene QA (tabletop_scene_qa.h): rows are deterministic per (seed, split); the three
// kinds keep their own first two words; caption rows are the annotation caption verbatim;
// referring rows name an object of the scene that a clear reference picks out; held-out scenes
// show a held-out kind–colour pair (and refer to it) while training scenes never do; the split's
// paraphrases stay on their side; and the QaSource renders the same image and rows twice.
#include "vla/sim/worlds/tabletop/tabletop_scene_qa.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <string>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/registry.h"
#include "vla/sim/world.h"
#include "vla/sim/worlds/tabletop/tabletop_annotations.h"
#include "vla/sim/worlds/tabletop/tabletop_held_out_combinations.h"
#include "vla/sim/worlds/tabletop/tabletop_reference.h"
#include "vla/sim/worlds/tabletop/tabletop_task_source.h"

namespace vla::sim::tabletop {
namespace {

constexpr int kScenes = 40;

TabletopScene qa_scene(std::uint64_t seed, bool held_out) {
  return episode_scene(seed, scene_qa_family(held_out));
}

// The first two words, as eval::question_kind takes them (the sim suite does not link vla_eval).
std::string first_two_words(const std::string& question) {
  std::string lower;
  for (char c : question) lower.push_back(static_cast<char>(std::tolower(c)));
  std::size_t cut = lower.find(' ');
  if (cut != std::string::npos) cut = lower.find(' ', cut + 1);
  return lower.substr(0, cut);
}

TEST(TabletopSceneQa, RowsAreDeterministicPerSeedAndSplit) {
  for (bool held_out : {false, true}) {
    const TabletopScene scene = qa_scene(7, held_out);
    const auto a = scene_qa_rows(scene, 9, 42, held_out);
    const auto b = scene_qa_rows(scene, 9, 42, held_out);
    ASSERT_EQ(a.size(), 9u);
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].question, b[i].question);
      EXPECT_EQ(a[i].answer, b[i].answer);
    }
  }
  // Another seed changes something over a few scenes (the seed is used at all).
  int differs = 0;
  for (std::uint64_t s = 0; s < 5; ++s) {
    const TabletopScene scene = qa_scene(s, false);
    const auto a = scene_qa_rows(scene, 6, 1, false), b = scene_qa_rows(scene, 6, 2, false);
    for (std::size_t i = 0; i < a.size(); ++i) differs += a[i].question != b[i].question ? 1 : 0;
  }
  EXPECT_GT(differs, 0);
  EXPECT_THROW(scene_qa_rows(qa_scene(0, false), 0, 0, false), Error);
}

TEST(TabletopSceneQa, EveryKindAppearsWithItsOwnFirstWords) {
  std::map<SceneQaKind, std::set<std::string>> words;
  std::map<SceneQaKind, int> counts;
  for (bool held_out : {false, true}) {
    for (std::uint64_t s = 0; s < kScenes; ++s) {
      for (const SceneQaRow& r : scene_qa_rows(qa_scene(s, held_out), 3, s, held_out)) {
        words[r.kind].insert(first_two_words(r.question));
        ++counts[r.kind];
        EXPECT_FALSE(r.answer.empty()) << r.question;
      }
    }
  }
  // Three rows per scene: one of each kind, whatever the rotation's start.
  EXPECT_EQ(counts[SceneQaKind::kCaption], 2 * kScenes);
  EXPECT_EQ(counts[SceneQaKind::kQa], 2 * kScenes);
  EXPECT_EQ(counts[SceneQaKind::kReferring], 2 * kScenes);
  EXPECT_EQ(words[SceneQaKind::kCaption], std::set<std::string>{"describe the"});
  EXPECT_EQ(words[SceneQaKind::kReferring], std::set<std::string>{"identify the"});
  EXPECT_GE(words[SceneQaKind::kQa].size(), 3u);
  for (const std::string& w : words[SceneQaKind::kQa]) {
    EXPECT_NE(w, "describe the");
    EXPECT_NE(w, "identify the");
  }
}

TEST(TabletopSceneQa, CaptionRowsAreTheAnnotationCaption) {
  for (bool held_out : {false, true}) {
    for (std::uint64_t s = 0; s < kScenes; ++s) {
      const TabletopScene scene = qa_scene(s, held_out);
      int captions = 0;
      for (const SceneQaRow& r : scene_qa_rows(scene, 5, s, held_out)) {
        if (r.kind != SceneQaKind::kCaption) continue;
        ++captions;
        EXPECT_EQ(r.answer, caption(scene));
        // Also what the recorder writes into an episode's annotations for this scene.
        const TabletopTask task = make_task(scene, scene_qa_family(held_out), s, false);
        EXPECT_EQ(r.answer, annotation_json(scene, task, s).at("caption").get<std::string>());
      }
      EXPECT_EQ(captions, 1);
    }
  }
}

TEST(TabletopSceneQa, QaRowsAreAnnotationQuestions) {
  for (std::uint64_t s = 0; s < kScenes; ++s) {
    const TabletopScene scene = qa_scene(s, false);
    const std::vector<QaPair> all = scene_questions(scene);
    for (const SceneQaRow& r : scene_qa_rows(scene, 8, s, false)) {
      if (r.kind != SceneQaKind::kQa) continue;
      EXPECT_TRUE(std::any_of(all.begin(), all.end(), [&](const QaPair& p) {
        return p.question == r.question && p.answer == r.answer && p.type == r.type;
      })) << r.question;
    }
  }
}

TEST(TabletopSceneQa, ReferringRowsNameAPresentObjectThroughAClearReference) {
  int rows = 0, reasoning = 0;
  for (bool held_out : {false, true}) {
    for (std::uint64_t s = 0; s < kScenes; ++s) {
      const TabletopScene scene = qa_scene(s, held_out);
      for (const SceneQaRow& r : scene_qa_rows(scene, 8, s, held_out)) {
        if (r.kind != SceneQaKind::kReferring) continue;
        ++rows;
        ASSERT_GE(r.object, 0);
        ASSERT_LT(r.object, static_cast<int>(scene.objects.size()));
        const TabletopObject& o = scene.objects[static_cast<std::size_t>(r.object)];
        EXPECT_EQ(r.answer, answer_name(o));
        // The answer's own words single out that object.
        EXPECT_EQ(resolve(scene, make_reference(o.kind, o.color)), std::vector<int>{r.object})
            << r.answer;
        // The question's reference is one of the object's clear references.
        bool found = false;
        for (const Reference& ref : unique_references(scene, r.object)) {
          if (r.question.find(describe(ref, 0)) == std::string::npos) continue;
          EXPECT_TRUE(is_clear(scene, ref, r.object)) << r.question;
          found = true;
        }
        EXPECT_TRUE(found) << r.question;
        reasoning += r.type != "kind" && r.type != "colour_kind" ? 1 : 0;
      }
    }
  }
  EXPECT_GT(rows, kScenes);
  EXPECT_GT(reasoning, rows / 2);  // mostly references that need more than copying words
}

TEST(TabletopSceneQa, HeldOutScenesShowAHeldOutPairAndTrainingScenesNever) {
  for (std::uint64_t s = 0; s < 3 * kScenes; ++s) {
    EXPECT_TRUE(held_out_objects(qa_scene(s, false)).empty()) << "seed " << s;
    const TabletopScene held = qa_scene(s, true);
    const std::vector<int> pair = held_out_objects(held);
    ASSERT_EQ(pair.size(), 1u) << "seed " << s;
    // The held-out split's referring row is about the novel object.
    for (const SceneQaRow& r : scene_qa_rows(held, 3, s, true)) {
      if (r.kind == SceneQaKind::kReferring) {
        EXPECT_EQ(r.object, pair[0]) << r.question;
      }
    }
    // No training row names a held-out pair in words either.
    for (const SceneQaRow& r : scene_qa_rows(qa_scene(s, false), 6, s, false)) {
      for (const KindColour& kc : held_out_combinations()) {
        const std::string words = kc.colour + " " + (kc.kind == kTape ? "tape" : kc.kind);
        EXPECT_EQ(r.answer.find(words), std::string::npos) << r.answer;
        EXPECT_EQ(r.question.find(words), std::string::npos) << r.question;
      }
    }
  }
}

TEST(TabletopSceneQa, ParaphrasesStayInTheirSplit) {
  const auto train_caption = caption_questions(InstructionSplit::kTrain);
  const auto held_caption = caption_questions(InstructionSplit::kHeldOut);
  ASSERT_EQ(train_caption.size(), 3u);
  ASSERT_EQ(held_caption.size(), 1u);
  const auto held_ref = referring_questions(InstructionSplit::kHeldOut);
  ASSERT_EQ(held_ref.size(), 1u);
  const std::string held_ref_start = held_ref[0].substr(0, held_ref[0].find("{ref}"));
  for (bool held_out : {false, true}) {
    for (std::uint64_t s = 0; s < kScenes; ++s) {
      for (const SceneQaRow& r : scene_qa_rows(qa_scene(s, held_out), 3, s, held_out)) {
        if (r.kind == SceneQaKind::kCaption) {
          const bool in_held = r.question == held_caption[0];
          EXPECT_EQ(in_held, held_out) << r.question;
          if (!held_out) {
            EXPECT_NE(std::find(train_caption.begin(), train_caption.end(), r.question),
                      train_caption.end());
          }
        }
        if (r.kind == SceneQaKind::kReferring) {
          EXPECT_EQ(r.question.rfind(held_ref_start, 0) == 0, held_out) << r.question;
        }
      }
    }
  }
}

TEST(TabletopSceneQa, SourceRendersTheSameSceneTwice) {
  const World& world = find_world("tabletop");
  EnvOptions env;
  env.image_width = env.image_height = 24;
  ASSERT_FALSE(world.recording().qa_settings(env).is_null());
  auto source = world.recording().qa_source(env);
  ASSERT_NE(source, nullptr);
  const QaScene a = source->scene(mix_seed(3, 1), 4, true);
  const QaScene b = world.recording().qa_source(env)->scene(mix_seed(3, 1), 4, true);
  ASSERT_EQ(a.rows.size(), 4u);
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.image.width, 24);
  EXPECT_EQ(a.image.height, 24);
  EXPECT_EQ(a.image.pixels, b.image.pixels);
  // The rows are those of the scene the seed draws.
  const auto rows =
      scene_qa_rows(qa_scene(mix_seed(3, 1), true), 4, mix_seed(mix_seed(3, 1), 0x717565), true);
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(a.rows[i].first, rows[i].question);
}

}  // namespace
}  // namespace vla::sim::tabletop
