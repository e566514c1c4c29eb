#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "vla/core/error.h"
#include "vla/sim/worlds/nav/scene_qa.h"

namespace vla::sim::nav {
namespace {

NavConfig geometry_only() {
  NavConfig c;
  c.render = false;  // facts need projection and ray casts, not pixels
  return c;
}

TaskSpec qa_task_for(const std::string& target) {
  TaskSpec t;
  t.target = target;
  return t;
}

const PlacedObject& object(const NavEnv& env, const std::string& name) {
  for (const auto& o : env.objects()) {
    if (o.name == name) return o;
  }
  throw std::runtime_error("no object " + name);
}

// Puts the camera `distance` metres from the target's surface with the target at `bearing`
// (CCW, i.e. left, positive), trying directions around it until the pose is free.
bool aim_at(NavEnv& env, const std::string& name, double distance, double bearing) {
  const PlacedObject& o = object(env, name);
  const double r = o.circle ? o.half_x : o.half_y;
  for (int k = 0; k < 36; ++k) {
    const double around = k * std::numbers::pi / 18;
    const double reach = r + distance + 0.195;
    const double x = o.x + reach * std::cos(around), y = o.y + reach * std::sin(around);
    if (env.place_robot(Pose2{x, y, wrap_angle(std::atan2(o.y - y, o.x - x) - bearing)})) {
      const TargetView v = env.view(name);
      if (v.visible || std::abs(bearing) > 1.0) return true;  // skip poses blocked by furniture
    }
  }
  return false;
}

// A target placed left is "left", right is "right", straight ahead is "ahead"/"centre", and
// the rounded distance is the geometric one to within 0.25 m.
TEST(SceneFacts, SideAndDistanceAgreeWithGeometry) {
  NavEnv env(geometry_only());
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    env.reset(seed, qa_task_for("medkit"));
    const struct {
      double bearing_deg;
      ImageSide side;
      const char* where;
    } cases[] = {{20, ImageSide::kLeft, "on the left"},
                 {-20, ImageSide::kRight, "on the right"},
                 {0, ImageSide::kCentre, "ahead"}};
    for (const auto& c : cases) {
      if (!aim_at(env, "medkit", 1.6, c.bearing_deg * std::numbers::pi / 180)) continue;
      const SceneFacts facts = scene_facts(env);
      const TargetFacts& t = facts.target("medkit");
      if (!t.visible) continue;  // occluded by other furniture from every free direction
      ++checked;
      EXPECT_EQ(t.side, c.side) << "seed " << seed << " bearing " << c.bearing_deg;
      EXPECT_EQ(env.category(env.view("medkit")),
                c.side == ImageSide::kLeft    ? NavCategory::kRotateLeft
                : c.side == ImageSide::kRight ? NavCategory::kRotateRight
                                              : NavCategory::kMoveForward);
      EXPECT_NEAR(t.rounded_distance_m, t.distance_m, 0.25);
      EXPECT_NEAR(t.distance_m, 1.55, 0.2);
      EXPECT_EQ(answer(facts, QaTemplate::kWhichSide, "medkit"), to_string(c.side));
      EXPECT_EQ(answer(facts, QaTemplate::kWhereIs, "medkit"),
                std::string(c.where) + ", about 1.5 metres away");
      EXPECT_EQ(answer(facts, QaTemplate::kIsThere, "medkit"), "yes");
      EXPECT_EQ(answer(facts, QaTemplate::kColour, "medkit"), "white and red");
    }
  }
  EXPECT_GE(checked, 12);  // most of the 18 poses must be usable or the test checks nothing
}

TEST(SceneFacts, AbsentOrBehindTargetsAnswerNo) {
  NavEnv env(geometry_only());
  int absent = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    env.reset(seed, qa_task_for("ball"));
    // Turned away from the goal: it is present but not in view.
    ASSERT_TRUE(aim_at(env, "ball", 1.5, std::numbers::pi));
    SceneFacts facts = scene_facts(env);
    EXPECT_TRUE(facts.target("ball").present);
    EXPECT_FALSE(facts.target("ball").visible);
    EXPECT_EQ(answer(facts, QaTemplate::kIsThere, "ball"), "no");
    EXPECT_EQ(answer(facts, QaTemplate::kWhereIs, "ball"), "not visible");
    EXPECT_EQ(answer(facts, QaTemplate::kHowFar, "ball"), "not visible");
    for (const auto& t : facts.targets) {
      if (t.present) continue;
      ++absent;
      EXPECT_FALSE(t.visible);
      EXPECT_EQ(answer(facts, QaTemplate::kIsThere, t.name), "no");
      EXPECT_EQ(answer(facts, QaTemplate::kWhichSide, t.name), "not visible");
    }
  }
  EXPECT_GT(absent, 5);  // the world leaves a non-goal target out 40% of the time
}

SceneFacts hand_made() {
  SceneFacts f;
  f.room = "ward_a";
  auto target = [](std::string name, std::string display, bool visible, ImageSide side, double u,
                   double d) {
    TargetFacts t;
    t.name = std::move(name);
    t.display = std::move(display);
    t.colour = "c";
    t.present = true;
    t.visible = visible;
    t.side = side;
    t.u = u;
    t.distance_m = d;
    t.rounded_distance_m = round_distance(d);
    return t;
  };
  f.targets = {target("ball", "soccer ball", true, ImageSide::kRight, 0.9, 2.9),
               target("medkit", "medical kit", false, ImageSide::kLeft, 0.1, 1.0),
               target("trash_bin", "trash bin", true, ImageSide::kLeft, 0.2, 0.9)};
  return f;
}

TEST(SceneQa, AnswersAreCanonical) {
  const SceneFacts f = hand_made();
  EXPECT_EQ(answer(f, QaTemplate::kCaption, ""),
            "a trash bin on the left about 1 metre away and a soccer ball on the right about 3 "
            "metres away");
  EXPECT_EQ(answer(f, QaTemplate::kCount, ""), "2");
  EXPECT_EQ(answer(f, QaTemplate::kWhatIsThere, "left"), "a trash bin");
  EXPECT_EQ(answer(f, QaTemplate::kWhatIsThere, "centre"), "nothing");
  EXPECT_EQ(answer(f, QaTemplate::kHowFar, "ball"), "about 3 metres");
  EXPECT_EQ(answer(f, QaTemplate::kIsThere, "medkit"), "no");
  EXPECT_EQ(round_distance(0.1), 0.5);
  EXPECT_EQ(round_distance(1.74), 1.5);
  EXPECT_EQ(round_distance(1.76), 2.0);
  SceneFacts none = f;
  for (auto& t : none.targets) t.visible = false;
  EXPECT_EQ(answer(none, QaTemplate::kCaption, ""), "no target objects in view");
  const QaPair q = make_question(f, QaTemplate::kWhatIsThere, "centre", 0);
  EXPECT_EQ(q.question, "What is in the centre?");
  EXPECT_EQ(make_question(f, QaTemplate::kWhereIs, "ball", 0).question,
            "Where is the soccer ball?");
  EXPECT_THROW(make_question(f, QaTemplate::kWhereIs, "chair", 0), vla::Error);
  EXPECT_THROW(make_question(f, QaTemplate::kWhatIsThere, "up", 0), vla::Error);
  EXPECT_THROW(make_question(f, QaTemplate::kCount, "", 4), vla::Error);
}

TEST(SceneQa, SamplingIsDeterministicAndRespectsTheSplit) {
  const SceneFacts f = hand_made();
  const auto a = sample_questions(f, 8, 42), b = sample_questions(f, 8, 42);
  ASSERT_EQ(a.size(), 8u);
  std::set<QaTemplate> kinds;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].question, b[i].question);
    EXPECT_EQ(a[i].answer, b[i].answer);
    EXPECT_FALSE(a[i].held_out);
    kinds.insert(a[i].kind);
  }
  EXPECT_EQ(kinds.size(), 8u);  // eight questions rotate through all eight templates
  // With nothing in view colour is replaced, and no question repeats about one image.
  SceneFacts none = f;
  for (auto& t : none.targets) t.visible = false;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    std::set<std::string> texts;
    for (const auto& q : sample_questions(none, 3, seed)) {
      EXPECT_NE(q.kind, QaTemplate::kColour);
      EXPECT_TRUE(texts.insert(q.question).second) << "seed " << seed << ": " << q.question;
    }
  }
  bool differs = false;
  const auto c = sample_questions(f, 8, 43);
  for (std::size_t i = 0; i < a.size(); ++i) differs = differs || a[i].question != c[i].question;
  EXPECT_TRUE(differs);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    for (const auto& q : sample_questions(f, 4, seed, InstructionSplit::kHeldOut)) {
      EXPECT_TRUE(q.held_out);
      EXPECT_EQ(q.paraphrase, 3u);
    }
    for (const auto& q : sample_questions(f, 4, seed, InstructionSplit::kTrain)) {
      EXPECT_NE(q.paraphrase, 3u);
    }
  }
  for (int k = 0; k < kNumQaTemplates; ++k) {
    const auto kind = static_cast<QaTemplate>(k);
    EXPECT_EQ(question_paraphrases(kind).size(), 4u);
    EXPECT_EQ(question_paraphrases(kind, InstructionSplit::kHeldOut).size(), 1u);
  }
}

// The scene sampler is deterministic, gives every pose kind, and its scenes with the question
// sampler keep yes/no answers within 40–60% and the count of visible targets spread out.
TEST(SceneQa, SampledScenesAreDeterministicAndBalanced) {
  NavEnv a(geometry_only()), b(geometry_only());
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    EXPECT_EQ(sample_qa_scene(a, seed), sample_qa_scene(b, seed));
    EXPECT_EQ(a.robot_pose().x, b.robot_pose().x);
    EXPECT_EQ(a.robot_pose().yaw, b.robot_pose().yaw);
  }
  std::map<QaPose, int> poses;
  std::map<std::string, int> is_there;
  std::map<int, int> visible_counts;
  int edge_cut = 0, not_visible = 0, per_target = 0;
  const int scenes = 150;
  for (std::uint64_t seed = 0; seed < scenes; ++seed) {
    const QaPose pose = sample_qa_scene(a, seed);
    ++poses[pose];
    const SceneFacts facts = scene_facts(a);
    ++visible_counts[facts.visible_count()];
    if (pose == QaPose::kEdge) {
      bool near_border = false;
      for (const auto& t : facts.targets) near_border |= t.visible && (t.u < 0.15 || t.u > 0.85);
      edge_cut += near_border ? 1 : 0;
    }
    for (const auto& q : sample_questions(facts, 8, seed)) {
      if (q.kind == QaTemplate::kIsThere) ++is_there[q.answer];
      if (q.kind == QaTemplate::kWhereIs || q.kind == QaTemplate::kHowFar ||
          q.kind == QaTemplate::kWhichSide) {
        ++per_target;
        not_visible += q.answer == "not visible" ? 1 : 0;
      }
    }
  }
  for (QaPose p : {QaPose::kStart, QaPose::kCentred, QaPose::kSide, QaPose::kEdge, QaPose::kAway}) {
    EXPECT_GE(poses[p], scenes / 10) << to_string(p);
  }
  EXPECT_EQ(edge_cut, poses[QaPose::kEdge]);
  const double yes = is_there["yes"], no = is_there["no"];
  ASSERT_EQ(yes + no, scenes);
  EXPECT_GE(yes / (yes + no), 0.4) << yes << " yes, " << no << " no";
  EXPECT_LE(yes / (yes + no), 0.6) << yes << " yes, " << no << " no";
  EXPECT_GE(not_visible, per_target / 10);
  EXPECT_LE(not_visible, per_target / 2);
  EXPECT_GE(visible_counts[0], scenes / 20);
  EXPECT_GE(visible_counts[1], scenes / 5);
  EXPECT_GE(visible_counts[2], scenes / 20);
}

}  // namespace
}  // namespace vla::sim::nav
