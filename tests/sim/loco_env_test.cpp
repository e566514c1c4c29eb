// The loco world's env: its scenes and camera, its two interfaces, the low-level controller
// file, and the per-subgoal scoring of each task (driven here by moving the props directly, so
// every rule is checked without a trained policy).
#include "vla/sim/worlds/loco/loco_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "tests/support/temp_dir.h"
#include "tests/support/test_actor.h"
#include "vla/core/error.h"
#include "vla/sim/registry.h"

namespace vla::sim::loco {
namespace {

namespace fs = std::filesystem;

TaskSpec joints_task(const std::string& target) {
  TaskSpec t;
  t.target = target;
  t.action_interface = ActionInterface::kJointPosition;
  return t;
}

std::unique_ptr<LocoEnv> make_env(bool render = false) {
  EnvOptions o;
  o.render = render;
  return std::make_unique<LocoEnv>(o);
}

void put(LocoEnv& env, const std::string& body, double x, double y, double z) {
  env.move_prop(body, x, y, z);
}

bool done(const LocoEnv& env, const std::string& subgoal) {
  for (const auto& g : env.progress().subgoals()) {
    if (g.name == subgoal) return g.done;
  }
  ADD_FAILURE() << "no subgoal " << subgoal;
  return false;
}

TEST(LocoEnv, EveryTaskBuildsItsRoomAndTheHeadCameraSeesIt) {
  auto env = make_env(true);
  for (const auto& target : find_world("loco").targets()) {
    const Observation obs = env->reset(3, joints_task(target));
    ASSERT_EQ(obs.images.count("head"), 1u) << target;
    const Image& img = obs.images.at("head");
    EXPECT_EQ(img.width, kDefaultImage);
    EXPECT_EQ(img.height, kDefaultImage);
    std::set<int> shades;
    for (std::size_t k = 0; k < img.pixels.size(); k += 3) shades.insert(img.pixels[k] / 16);
    EXPECT_GE(shades.size(), 4u) << target << ": the head camera sees a flat image";
    EXPECT_EQ(obs.state.size(), find_world("loco").features().state.size());
    EXPECT_FALSE(obs.instruction.empty());
    EXPECT_NO_THROW(env->render_camera("overview", 64, 48));
  }
  EXPECT_THROW(env->render_camera("wrist", 32, 32), Error);
}

TEST(LocoEnv, HoldingTheJointsStandsAndBadActionsAreRejectedNamingTheLayout) {
  auto env = make_env();
  env->reset(1, joints_task("box_loading"));
  const World& w = find_world("loco");
  for (int t = 0; t < 100; ++t) {
    const StepResult r = env->step(Action::vector(w.hold_action(*env)));
    ASSERT_FALSE(r.rejected) << r.reason;
    ASSERT_FALSE(r.failed) << "fell at step " << t;
  }
  EXPECT_NEAR(env->body().base(env->data()).z, kStandHeightM, 0.04);
  const StepResult bad = env->step(Action::vector({0.0, 1.0}));
  EXPECT_TRUE(bad.rejected);
  EXPECT_NE(bad.reason.find("22 values"), std::string::npos) << bad.reason;
  const StepResult nan = env->step(Action::vector(std::vector<double>(22, std::nan(""))));
  EXPECT_TRUE(nan.rejected);
}

TEST(LocoEnv, CommandsNeedATrainedControllerAndSaySo) {
  auto env = make_env();
  TaskSpec t = joints_task("cart_pushing");
  t.action_interface = ActionInterface::kLocoCommand;
  try {
    env->reset(1, t);
    FAIL() << "expected vla::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kUnsupported);
    EXPECT_NE(std::string(e.what()).find("--recipe lmo"), std::string::npos) << e.what();
  }
  t.action_interface = ActionInterface::kTwist;
  EXPECT_THROW(env->reset(1, t), Error);
}

// An actor.safetensors in the layout train/rl exports: the env loads it, walks loco_command
// actions through it, and refuses a file whose sizes are not the loco legs'.
TEST(LocoEnv, RunsCommandsThroughAControllerFileAndRefusesAWrongOne) {
  const fs::path dir = vla::testing::fresh_dir("loco_controller");
  vla::testing::write_test_actor(dir / "actor.safetensors", kGaitObservationDim, kGaitActionDim);
  vla::testing::write_test_actor(dir / "wrong.safetensors", kGaitObservationDim, 7);
  EnvOptions o;
  o.render = false;
  o.controller = (dir / "actor.safetensors").string();
  LocoEnv env(o);
  TaskSpec t = joints_task("bag_packing");
  t.action_interface = ActionInterface::kLocoCommand;
  env.reset(2, t);
  EXPECT_DOUBLE_EQ(env.control_hz(), 10.0);
  const auto hold = find_world("loco").hold_action(env);
  ASSERT_EQ(hold.size(), static_cast<std::size_t>(kCommandValues));
  for (int s = 0; s < 10; ++s) {
    const StepResult r = env.step(Action::vector(hold));
    ASSERT_FALSE(r.rejected) << r.reason;
    EXPECT_FALSE(r.failed);  // a zero-output controller holds the nominal pose
  }
  std::vector<double> half_flag = hold;
  half_flag[0] = 0.5;
  EXPECT_TRUE(env.step(Action::vector(half_flag)).clamped);
  o.controller = (dir / "wrong.safetensors").string();
  try {
    LocoEnv bad(o);
    FAIL() << "expected vla::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadFile);
    EXPECT_NE(std::string(e.what()).find("wrong.safetensors"), std::string::npos) << e.what();
  }
}

TEST(LocoEnv, BagPackingScoresGraspSquatAndPlaceFromTheBagsPosition) {
  auto env = make_env();
  env->reset(4, joints_task("bag_packing"));
  const World& w = find_world("loco");
  EXPECT_EQ(w.judge(*env, {}).subgoals.size(), 4u);
  EXPECT_FALSE(done(*env, "grasp"));
  const Prop& bag = env->scene().prop("bag");
  put(*env, "bag", bag.x, bag.y, kShelfTopM + bag.half[2] + 0.08);
  env->step(Action::vector(w.hold_action(*env)));
  EXPECT_TRUE(done(*env, "grasp"));
  EXPECT_FALSE(done(*env, "sidestep"));  // the robot has not moved
  const Prop& c = env->scene().prop("container");
  put(*env, "bag", c.x, c.y, 0.02 + bag.half[2]);
  for (int t = 0; t < 25; ++t) env->step(Action::vector(w.hold_action(*env)));
  EXPECT_TRUE(done(*env, "place"));
  EXPECT_TRUE(done(*env, "grasp"));  // latched
  EXPECT_FALSE(env->success());      // no sidestep, no squat
}

TEST(LocoEnv, BoxLoadingPlacesOnlyOnTheCartsDeck) {
  auto env = make_env();
  env->reset(5, joints_task("box_loading"));
  const World& w = find_world("loco");
  const Prop& box = env->scene().prop("box");
  const Prop& cart = env->scene().prop("cart");
  put(*env, "box", box.x, box.y, 0.2);
  env->step(Action::vector(w.hold_action(*env)));
  EXPECT_TRUE(done(*env, "grasp"));
  put(*env, "box", cart.x, cart.y, kCartDeckTopM + box.half[2] + 0.005);
  for (int t = 0; t < 25; ++t) env->step(Action::vector(w.hold_action(*env)));
  EXPECT_TRUE(done(*env, "place"));
  put(*env, "box", cart.x + 1.0, cart.y, box.half[2]);  // back on the floor, beside it
  for (int t = 0; t < 25; ++t) env->step(Action::vector(w.hold_action(*env)));
  EXPECT_FALSE(done(*env, "place")) << env->progress().subgoals()[4].value;  // judged now
}

TEST(LocoEnv, CartPushingScoresThePushTheHeadingAndTheStopOnTheMark) {
  auto env = make_env();
  env->reset(6, joints_task("cart_pushing"));
  const World& w = find_world("loco");
  const LocoScene& s = env->scene();
  put(*env, "cart", s.mark_x, s.mark_y, 0.0);
  for (int t = 0; t < 25; ++t) env->step(Action::vector(w.hold_action(*env)));
  EXPECT_TRUE(done(*env, "push"));
  EXPECT_TRUE(done(*env, "stop"));
  EXPECT_FALSE(done(*env, "grab"));
  EXPECT_FALSE(env->success());
  const nlohmann::json scene = w.scene(*env);
  EXPECT_EQ(scene["world"], "loco");
  EXPECT_EQ(scene["subgoals"].size(), 4u);
}

}  // namespace
}  // namespace vla::sim::loco
