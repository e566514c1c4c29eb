// The World descriptors through the registry: every world lists targets and features that its
// env honours, its experts succeed under its own success rule, its scene data is what the web
// UI draws, and the typed StepResult fields agree with the world's state.
#include "vla/sim/world.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "vla/core/error.h"
#include "vla/sim/registry.h"

namespace vla::sim {
namespace {

TEST(World, RegistryFindsEveryListedWorldAndNamesTheKnownOnesOnError) {
  const std::vector<std::string> names = world_names();
  ASSERT_GE(names.size(), 2u);
  EXPECT_EQ(names[0], "nav");
  EXPECT_NE(std::find(names.begin(), names.end(), "tabletop"), names.end());
  for (const auto& n : names) {
    const World& w = find_world(n);
    EXPECT_EQ(w.name(), n);
    EXPECT_FALSE(w.targets().empty()) << n;
    EXPECT_FALSE(w.features().actions.empty()) << n;
    EXPECT_FALSE(w.features().cameras.empty()) << n;
    for (const auto& t : w.targets()) {
      EXPECT_FALSE(w.instructions(t, InstructionSplit::kHeldOut).empty()) << n << " " << t;
      EXPECT_FALSE(w.instructions(t, InstructionSplit::kTrain).empty()) << n << " " << t;
    }
  }
  try {
    find_world("moon");
    FAIL() << "expected vla::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nav, tabletop"), std::string::npos) << e.what();
  }
  EXPECT_THROW(find_world("nav").check_target("piano"), Error);
  EXPECT_NO_THROW(find_world("nav").check_target("medkit"));
}

// An env renders every camera that is not optional and the optional ones it is asked for, in the
// world's order; what the recorder, the robot and the session each list comes from here.
TEST(World, RenderedCamerasAreTheFixedOnesAndTheOptionalOnesAskedFor) {
  auto names_of = [](const std::vector<CameraFeature>& cameras) {
    std::vector<std::string> out;
    for (const auto& c : cameras) out.push_back(c.name);
    return out;
  };
  for (const auto& n : world_names()) {
    const World& w = find_world(n);
    std::vector<std::string> fixed, optional, all;
    for (const auto& c : w.features().cameras) {
      (c.optional ? optional : fixed).push_back(c.name);
      all.push_back(c.name);
    }
    EXPECT_EQ(names_of(w.rendered_cameras({})), fixed) << n;
    EXPECT_EQ(names_of(w.rendered_cameras(optional)), all) << n;
    // Asked for in another order, with a fixed camera's name among them: still the world's order.
    std::vector<std::string> asked(optional.rbegin(), optional.rend());
    if (!fixed.empty()) asked.push_back(fixed.front());
    EXPECT_EQ(names_of(w.rendered_cameras(asked)), all) << n;
  }
  const World& tabletop = find_world("tabletop");
  const std::vector<std::string> wrist = names_of(tabletop.rendered_cameras({"wrist"}));
  EXPECT_NE(std::find(wrist.begin(), wrist.end(), "wrist"), wrist.end());
  const std::vector<std::string> plain = names_of(tabletop.rendered_cameras({}));
  EXPECT_EQ(std::find(plain.begin(), plain.end(), "wrist"), plain.end());
  EXPECT_EQ(wrist.size(), plain.size() + 1);
}

TEST(World, NavExpertArrivesUnderTheWorldsRuleWithTypedStepResults) {
  const World& w = find_world("nav");
  EnvOptions o;
  o.render = false;
  auto env = w.make_env(o);
  TaskSpec task;
  task.target = "ball";
  task.action_interface = ActionInterface::kJsonCommand;
  env->reset(7, task);
  auto expert = w.make_expert(ActionInterface::kJsonCommand);
  StepResult r;
  for (int i = 0; i < 40 && !r.done; ++i) r = env->step(expert->next(*env));
  ASSERT_TRUE(r.success) << "the JSON expert should reach the ball from seed 7";
  EXPECT_EQ(r.success, env->success());
  EXPECT_GT(r.time_s, 0.0);  // simulated time moved on
  EXPECT_FALSE(r.rejected);
  EXPECT_GE(r.control_steps, 1);
  const Judgement j = w.judge(*env, ArrivalTolerance{});
  EXPECT_TRUE(j.success);
  EXPECT_LE(j.goal_distance_m, 0.6);
  EXPECT_TRUE(j.other_target.empty());
  ArrivalTolerance tight;
  tight.radius_m = j.goal_distance_m * 0.5;
  EXPECT_FALSE(w.judge(*env, tight).success);

  // The scene the web UI draws: the room, walls, the goal object marked, the robot's pose.
  const nlohmann::json s = w.scene(*env);
  EXPECT_EQ(s["world"], "nav");
  EXPECT_TRUE(s["room"].contains("bounds"));
  EXPECT_FALSE(s["walls"].empty());
  bool goal_marked = false;
  for (const auto& obj : s["objects"]) goal_marked = goal_marked || (obj["goal"] == true);
  EXPECT_TRUE(goal_marked);
  EXPECT_FALSE(s["path"].empty());
  EXPECT_FALSE(w.map_image(*env, 10.0).empty());
  EXPECT_FALSE(w.scene_name(*env).empty());

  // An over-long step is rejected with a reason, typed and in info alike.
  const StepResult bad = env->step(Action::command("{\"action\": \"fly\"}"));
  EXPECT_TRUE(bad.rejected);
  EXPECT_FALSE(bad.reason.empty());
  EXPECT_TRUE(bad.rejected);
}

// place() puts the robot at a recorded state, after which the state and the expert read it;
// a state the world cannot take (outside the ward) changes nothing.
TEST(World, NavPlacesTheRobotAtARecordedStateAndRefusesOneOutsideTheWard) {
  const World& w = find_world("nav");
  EnvOptions o;
  o.render = false;
  auto env = w.make_env(o);
  TaskSpec task;
  task.target = "ball";
  task.action_interface = ActionInterface::kTwist;
  const Observation start = env->reset(7, task);
  auto expert = w.make_expert(ActionInterface::kTwist);
  StepResult r;
  for (int i = 0; i < 15; ++i) r = env->step(expert->next(*env));
  const std::vector<double> later = r.observation.state;
  ASSERT_NE(later[0], start.state[0]);
  const Action at_later = w.make_expert(ActionInterface::kTwist)->next(*env);

  ASSERT_TRUE(w.place(*env, start.state));
  EXPECT_NEAR(env->observe().state[0], start.state[0], 1e-9);
  EXPECT_NEAR(env->observe().state[1], start.state[1], 1e-9);
  ASSERT_TRUE(w.place(*env, later));
  const Action again = w.make_expert(ActionInterface::kTwist)->next(*env);
  EXPECT_NEAR(again.values[0], at_later.values[0], 1e-9);
  EXPECT_NEAR(again.values[1], at_later.values[1], 1e-9);

  EXPECT_FALSE(w.place(*env, {100.0, 100.0, 0.0}));
  EXPECT_NEAR(env->observe().state[0], later[0], 1e-9) << "a refused place changes nothing";
  EXPECT_FALSE(w.place(*env, {1.0}));  // too short a state
}

// EnvOptions::settings reach the test-only world too: a known name changes its env, an unknown
// one is refused naming it and the known ones.
TEST(World, ProbeTakesItsOwnSettingAndRefusesUnknownOnes) {
  const auto names = world_names();
  if (std::find(names.begin(), names.end(), "probe") == names.end()) {
    GTEST_SKIP() << "built without VLA_TEST_WORLDS";
  }
  const World& w = find_world("probe");
  EnvOptions o;
  o.render = false;
  o.settings = {{"reach_m", 5.0}};  // the whole plane is within reach
  auto env = w.make_env(o);
  TaskSpec task;
  task.target = "right";
  task.action_interface = ActionInterface::kJointDelta;
  env->reset(3, task);
  EXPECT_TRUE(env->step(Action::vector({0.0, 0.0})).success);
  EXPECT_DOUBLE_EQ(w.scene(*env)["objects"][0]["half_x"].get<double>(), 5.0);

  o.settings = {{"reach", 1.0}};
  try {
    w.make_env(o);
    FAIL() << "expected vla::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("reach_m"), std::string::npos) << e.what();
  }
}

TEST(World, NavTwistFeaturesMatchTheEnvAndTheMirrorSwapsTurns) {
  const World& w = find_world("nav");
  const ActionSpace& twist = w.features().action(ActionInterface::kTwist);
  EXPECT_EQ(twist.dim(), 2);
  EXPECT_EQ(w.features().actions.front().interface, ActionInterface::kTwist);
  EXPECT_THROW(w.features().action(ActionInterface::kJointPosition), Error);
  EXPECT_THROW(w.make_expert(ActionInterface::kJointPosition), Error);
  EnvOptions o;
  o.image_width = 32;
  o.image_height = 24;
  auto env = w.make_env(o);
  TaskSpec task;
  task.target = "medkit";
  task.action_interface = ActionInterface::kTwist;
  const Observation obs = env->reset(3, task);
  ASSERT_TRUE(obs.images.count("front"));
  EXPECT_EQ(obs.images.at("front").width, 32);
  EXPECT_EQ(obs.state.size(), w.features().state.size());
  EXPECT_EQ(w.hold_action(*env).size(), 2u);
  const Workspace ws = w.workspace(*env);
  ASSERT_EQ(ws.min.size(), 2u);
  const Motion m = w.motion(*env);
  EXPECT_TRUE(m.at_rest);
  EXPECT_GE(m.position[0], ws.min[0]);
  EXPECT_LE(m.position[0], ws.max[0]);

  ASSERT_NE(w.mirror(), nullptr);
  const auto left = w.mirror()->mirror_command(
      R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": false}})");
  ASSERT_TRUE(left.has_value());
  EXPECT_NE(left->find("true"), std::string::npos) << *left;
  EXPECT_FALSE(w.mirror()->mirror_command("not a command").has_value());
}

TEST(World, TabletopExpertSucceedsAndTheSceneShowsTheArm) {
  const World& w = find_world("tabletop");
  EXPECT_EQ(w.features().actions.front().interface, ActionInterface::kJointPosition);
  EXPECT_EQ(w.features().actions.front().dim(), 7);
  EnvOptions o;
  o.render = false;
  auto env = w.make_env(o);
  TaskSpec task;
  task.target = "pick_place";
  task.action_interface = ActionInterface::kJointPosition;
  env->reset(1, task);
  auto expert = w.make_expert(ActionInterface::kJointPosition);
  StepResult r;
  while (!r.done) r = env->step(expert->next(*env));
  EXPECT_TRUE(r.success) << "steps " << env->steps();
  EXPECT_EQ(r.success, w.judge(*env, ArrivalTolerance{}).success);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(w.hold_action(*env).size(), 7u);
  const nlohmann::json s = w.scene(*env);
  EXPECT_EQ(s["world"], "tabletop");
  EXPECT_GE(s["links"].size(), 3u);
  EXPECT_FALSE(s["objects"].empty());
  EXPECT_EQ(s["target"], "pick_place");

  const StepResult bad = env->step(Action::vector({1.0}));
  EXPECT_TRUE(bad.rejected);
  EXPECT_FALSE(bad.reason.empty());
}

}  // namespace
}  // namespace vla::sim
