#include "vla/sim/worlds/nav/nav_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "vla/core/error.h"
#include "vla/core/image.h"
#include "vla/sim/worlds/nav/instructions.h"
#include "vla/sim/worlds/nav/nav_expert.h"

namespace vla::sim::nav {
namespace {

TaskSpec task_for(const std::string& target,
                  ActionInterface interface = ActionInterface::kJsonCommand) {
  TaskSpec t;
  t.target = target;
  t.action_interface = interface;
  return t;
}

TEST(NavEnv, SameSeedGivesIdenticalPngBytesAndStates) {
  NavEnv a, b;
  const Observation oa = a.reset(7, task_for("medkit"));
  const Observation ob = b.reset(7, task_for("medkit"));
  EXPECT_EQ(encode_png(oa.images.at("front")), encode_png(ob.images.at("front")));
  EXPECT_EQ(oa.state, ob.state);
  EXPECT_EQ(oa.instruction, ob.instruction);
  for (const char* cmd : {R"({"action": "rotate", "params": {"angle": 30, "is_clockwise": false}})",
                          R"({"action": "move", "params": {"distance": 0.5}})"}) {
    const StepResult ra = a.step(Action::command(cmd));
    const StepResult rb = b.step(Action::command(cmd));
    EXPECT_EQ(encode_png(ra.observation.images.at("front")),
              encode_png(rb.observation.images.at("front")));
    EXPECT_EQ(encode_png(ra.observation.images.at("front_depth")),
              encode_png(rb.observation.images.at("front_depth")));
    EXPECT_EQ(ra.observation.state, rb.observation.state);  // bit-identical doubles
  }
  // A different seed gives a different episode.
  const Observation oc = b.reset(8, task_for("medkit"));
  EXPECT_NE(oc.state, oa.state);
}

TEST(NavEnv, ObservationHasCameraDepthStateAndInstruction) {
  NavEnv env;
  const Observation obs = env.reset(3, task_for("ball"));
  const Image& front = obs.images.at("front");
  EXPECT_EQ(front.width, 128);
  EXPECT_EQ(front.height, 128);
  EXPECT_EQ(front.channels, 3);
  EXPECT_EQ(obs.images.at("front_depth").channels, 1);
  EXPECT_EQ(obs.state.size(), 5u);
  EXPECT_FALSE(obs.instruction.empty());
  const auto& train = instructions("ball", InstructionSplit::kTrain);
  EXPECT_NE(std::find(train.begin(), train.end(), obs.instruction), train.end());
  // Depth is metric: the floor just ahead of the robot is closer than 2 m, nothing is negative.
  for (float d : env.last_depth().metres) ASSERT_GT(d, 0.0f);
  EXPECT_LT(env.last_depth().at(64, 127), 2.0f);
}

TEST(NavEnv, RejectsBadCommandsWithoutMoving) {
  NavEnv env;
  env.reset(1, task_for("ball"));
  const Pose2 before = env.robot_pose();
  for (const char* bad : {R"({"action": "move", "params": {"distance": NaN}})",
                          R"({"action": "move", "params": {"distance": -3}})",
                          R"({"action": "fly", "params": {}})", R"({"action": "rotate"})"}) {
    const StepResult r = env.step(Action::command(bad));
    EXPECT_TRUE(r.rejected) << bad;
    EXPECT_FALSE(r.reason.empty());
  }
  const Pose2 after = env.robot_pose();
  EXPECT_EQ(before.x, after.x);
  EXPECT_EQ(before.yaw, after.yaw);
  EXPECT_EQ(env.steps(), 4);  // rejected actions still use the step budget
}

TEST(NavEnv, RejectedActionsStillEndTheEpisodeAtTheBudget) {
  NavConfig config;
  config.render = false;
  NavEnv env(config);
  TaskSpec task = task_for("medkit");
  task.max_steps = 2;
  env.reset(1, task);
  EXPECT_FALSE(env.step(Action::command("garbage")).done);
  const StepResult last = env.step(Action::command("garbage"));
  EXPECT_TRUE(last.done);
  EXPECT_TRUE(last.truncated);
}

TEST(NavEnv, CommandsMoveAndTurnByTheRequestedAmount) {
  NavConfig config;
  config.render = false;
  NavEnv env(config);
  env.reset(2, task_for("trash_bin"));
  // Face the room's long axis from its centre so a 1 m move is free.
  const Room& room = env.room();
  ASSERT_TRUE(env.place_robot(Pose2{room.bounds.cx - 1.0, room.bounds.cy, 0.0}) ||
              env.place_robot(Pose2{room.bounds.cx + 1.0, room.bounds.cy, std::numbers::pi}));
  const Pose2 start = env.robot_pose();
  StepResult r = env.step(
      Action::command(R"({"action": "rotate", "params": {"angle": 90, "is_clockwise": true}})"));
  if (!r.collision) {
    EXPECT_NEAR(wrap_angle(env.robot_pose().yaw - start.yaw), -std::numbers::pi / 2, 0.02);
  }
  r = env.step(
      Action::command(R"({"action": "rotate", "params": {"angle": 90, "is_clockwise": false}})"));
  const Pose2 turned = env.robot_pose();
  r = env.step(Action::command(R"({"action": "move", "params": {"distance": 0.8}})"));
  if (!r.collision) {
    const Pose2 end = env.robot_pose();
    EXPECT_NEAR(std::hypot(end.x - turned.x, end.y - turned.y), 0.8, 0.02);
  }
}

TEST(NavEnv, DrivingIntoAWallStopsWithACollision) {
  NavConfig config;
  config.render = false;
  NavEnv env(config);
  env.reset(4, task_for("ball"));
  const Room& room = env.room();
  // Stand 1 m from the west wall facing it; ask for 3 m.
  ASSERT_TRUE(
      env.place_robot(Pose2{room.bounds.x0() + 1.0, room.bounds.cy, std::numbers::pi}) ||
      env.place_robot(Pose2{room.bounds.x0() + 1.0, room.bounds.cy + 0.5, std::numbers::pi}));
  const StepResult r =
      env.step(Action::command(R"({"action": "move", "params": {"distance": 3.0}})"));
  EXPECT_TRUE(r.collision);
  EXPECT_GT(env.robot_pose().x, room.bounds.x0());  // still inside the room
  EXPECT_LT(env.robot_pose().x, room.bounds.x0() + 0.5);
}

// Label correctness against geometry: place the robot so the goal lies at a chosen bearing and
// distance, then check that the category, and the seed label, follow from the geometry.
TEST(NavEnv, LabelsMatchGeometryForAllCategories) {
  NavConfig config;
  config.render = false;
  NavEnv env(config);
  int checked[5] = {0, 0, 0, 0, 0};
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    for (const char* target : {"ball", "medkit", "trash_bin"}) {
      env.reset(seed, task_for(target));
      const PlacedObject* goal = nullptr;
      for (const auto& o : env.objects()) {
        if (o.name == target) goal = &o;
      }
      ASSERT_TRUE(goal && goal->present);
      struct Case {
        double bearing_deg, distance;
        NavCategory expected;
      };
      for (const Case c :
           {Case{0, 2.0, NavCategory::kMoveForward}, Case{0, 0.3, NavCategory::kStop},
            Case{20, 1.5, NavCategory::kRotateLeft}, Case{-20, 1.5, NavCategory::kRotateRight},
            Case{180, 1.5, NavCategory::kNoTarget}}) {
        // Camera sits 0.195 m ahead of the robot centre; put the camera at the distance.
        const double reach = (goal->circle ? goal->half_x : goal->half_y) + c.distance + 0.195;
        for (int k = 0; k < 8; ++k) {
          const double around = k * std::numbers::pi / 4;
          const double rx = goal->x + reach * std::cos(around),
                       ry = goal->y + reach * std::sin(around);
          const double facing =
              std::atan2(goal->y - ry, goal->x - rx) - c.bearing_deg * std::numbers::pi / 180;
          if (!env.place_robot(Pose2{rx, ry, facing})) continue;
          const TargetView v = env.goal_view();
          if (v.occluded) continue;  // another target in the way; not this case
          const NavCategory got = env.category(v);
          EXPECT_EQ(got, c.expected) << target << " seed " << seed << " bearing " << c.bearing_deg
                                     << " u " << v.u << " d " << v.distance_m;
          // The geometric facts behind the label.
          if (c.expected == NavCategory::kRotateLeft) {
            EXPECT_GT(v.bearing_rad, 0);
          }
          if (c.expected == NavCategory::kRotateRight) {
            EXPECT_LT(v.bearing_rad, 0);
          }
          const JsonCommand label = label_command(got, v, 0.41);
          if (got == NavCategory::kMoveForward) {
            EXPECT_NEAR(label.distance_m, v.distance_m - 0.41, 0.011);
            if (goal->circle) {
              EXPECT_NEAR(v.distance_m, c.distance, 0.01);
            } else {  // a box: the nearest face is between the half depth and the half diagonal
              EXPECT_LE(v.distance_m, c.distance + 0.01);
              EXPECT_GE(
                  v.distance_m,
                  c.distance - (std::hypot(goal->half_x, goal->half_y) - goal->half_y) - 0.01);
            }
          }
          if (got == NavCategory::kStop) {
            EXPECT_EQ(label, JsonCommand::move(0.0));
          }
          if (got == NavCategory::kNoTarget) {
            EXPECT_EQ(label, JsonCommand::rotate(30, false));
          }
          if (got == NavCategory::kRotateLeft) {
            EXPECT_EQ(label, JsonCommand::rotate(10, false));
          }
          if (got == NavCategory::kRotateRight) {
            EXPECT_EQ(label, JsonCommand::rotate(10, true));
          }
          ++checked[static_cast<int>(c.expected)];
          break;
        }
      }
    }
  }
  for (int i = 0; i < 5; ++i) EXPECT_GT(checked[i], 10) << to_string(static_cast<NavCategory>(i));
}

TEST(NavEnv, OcclusionHidesATargetBehindAnother) {
  NavConfig config;
  config.render = false;
  NavEnv env(config);
  // Find an episode where the trash bin (big) stands between the robot and the ball (small).
  int occluded_seen = 0;
  for (std::uint64_t seed = 0; seed < 40 && occluded_seen == 0; ++seed) {
    env.reset(seed, task_for("ball"));
    const PlacedObject *ball = nullptr, *bin = nullptr;
    for (const auto& o : env.objects()) {
      if (o.name == "ball") ball = &o;
      if (o.name == "trash_bin" && o.present) bin = &o;
    }
    if (!bin) continue;
    const double dx = bin->x - ball->x, dy = bin->y - ball->y, len = std::hypot(dx, dy);
    const double rx = bin->x + dx / len * 1.0, ry = bin->y + dy / len * 1.0;
    if (!env.place_robot(Pose2{rx, ry, std::atan2(-dy, -dx)})) continue;
    const TargetView v = env.goal_view();
    EXPECT_TRUE(v.in_image);
    EXPECT_TRUE(v.occluded);
    EXPECT_EQ(env.category(v), NavCategory::kNoTarget);
    ++occluded_seen;
  }
  EXPECT_EQ(occluded_seen, 1);
}

TEST(NavEnv, JsonExpertSucceedsOnAtLeast95PercentOf30Seeds) {
  NavConfig config;
  config.render = false;  // the expert reads geometry, not pixels
  NavEnv env(config);
  int successes = 0;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const char* target = seed % 3 == 0 ? "ball" : seed % 3 == 1 ? "medkit" : "trash_bin";
    env.reset(1000 + seed, task_for(target));
    StepResult r;
    do {
      r = env.step(Action::command(json_expert(env).to_json_text()));
      ASSERT_FALSE(r.rejected);
    } while (!r.done);
    successes += r.success ? 1 : 0;
  }
  EXPECT_GE(successes, 29);
}

TEST(NavEnv, TwistExpertSucceedsOnAtLeast95PercentOf30Seeds) {
  NavConfig config;
  config.render = false;
  NavEnv env(config);
  int successes = 0;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const char* target = seed % 3 == 0 ? "ball" : seed % 3 == 1 ? "medkit" : "trash_bin";
    env.reset(2000 + seed, task_for(target, ActionInterface::kTwist));
    StepResult r;
    do {
      const Twist t = twist_expert(env);
      r = env.step(Action::twist(t.v, t.omega));
    } while (!r.done);
    successes += r.success ? 1 : 0;
  }
  EXPECT_GE(successes, 29);
}

TEST(NavEnv, TwistRejectsNonFiniteAndWrongSize) {
  NavConfig config;
  config.render = false;
  NavEnv env(config);
  env.reset(5, task_for("ball", ActionInterface::kTwist));
  EXPECT_TRUE(env.step(Action::twist(std::nan(""), 0)).rejected);
  EXPECT_TRUE(env.step(Action{{}, {1.0}}).rejected);
  EXPECT_FALSE(env.step(Action::twist(0.1, 0)).rejected);
}

TEST(NavEnv, RejectsUnknownTargetAndBadConfig) {
  NavConfig config;
  config.render = false;
  NavEnv env(config);
  EXPECT_THROW(env.reset(0, task_for("piano")), vla::Error);
  NavConfig bad;
  bad.physics_hz = 205;  // not a whole multiple of 10 Hz
  EXPECT_THROW(NavEnv{bad}, vla::Error);
}

TEST(Instructions, AtLeast40PerTargetWithAFixedQuarterHeldOut) {
  for (const char* target : {"ball", "medkit", "trash_bin"}) {
    const auto& all = instructions(target);
    const auto& train = instructions(target, InstructionSplit::kTrain);
    const auto& held = instructions(target, InstructionSplit::kHeldOut);
    EXPECT_GE(all.size(), 40u);
    EXPECT_EQ(train.size() + held.size(), all.size());
    EXPECT_GE(held.size() * 4, all.size());
    std::set<std::string> distinct(all.begin(), all.end());
    EXPECT_EQ(distinct.size(), all.size()) << target << " has duplicate paraphrases";
    for (const auto& h : held) {
      EXPECT_EQ(std::find(train.begin(), train.end(), h), train.end());
    }
  }
  EXPECT_EQ(instructions("ball", InstructionSplit::kHeldOut)[0],
            "Head over to that ball for me when it's safe.");
}

}  // namespace
}  // namespace vla::sim::nav
