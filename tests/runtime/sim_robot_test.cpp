// SimRobot: a world as a Robot — the nav base: twists move it, collisions stop it (and latch the
// safety layer), JSON commands run period by period and can be aborted; the tabletop arm: joint
// targets move it, both cameras render, the scene shows the arm, text commands are refused.
#include "vla/runtime/sim_robot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "tests/support/temp_dir.h"
#include "tests/support/test_actor.h"
#include "vla/core/error.h"
#include "vla/runtime/safety.h"
#include "vla/sim/registry.h"

namespace vla::runtime {
namespace {

SimRobotConfig small_config() {
  SimRobotConfig c;
  c.image_width = 32;
  c.image_height = 32;
  return c;
}

TEST(SimRobot, ATwistMovesItAlongItsHeading) {
  SimRobot robot(small_config(), 3, "ball");
  const RobotStatus before = robot.status();
  ASSERT_EQ(before.state.size(), 5u);
  for (int i = 0; i < 25; ++i) robot.apply({0.2, 0.0});  // 0.5 s at 50 Hz
  const RobotStatus after = robot.status();
  EXPECT_NEAR(after.time_s - before.time_s, 0.5, 1e-6);
  EXPECT_EQ(after.steps, 25);
  const double yaw = before.state[2];
  const double dx = after.position[0] - before.position[0];
  const double dy = after.position[1] - before.position[1];
  const double forward = dx * std::cos(yaw) + dy * std::sin(yaw);
  if (!after.collision) {
    EXPECT_GT(forward, 0.05);  // accelerating at 1 m/s² toward 0.2 m/s
    EXPECT_LT(forward, 0.11);
    EXPECT_NEAR(after.velocity[0], 0.2, 1e-6);
  }
  // Turning in place changes only the heading.
  for (int i = 0; i < 50; ++i) robot.apply({0.0, 1.0});
  EXPECT_GT(std::abs(robot.status().state[2] - after.state[2]), 0.3);
  EXPECT_THROW(robot.apply({0.1}), Error);
  EXPECT_THROW(robot.apply({0.1, std::nan("")}), Error);
}

TEST(SimRobot, ObserveRendersTheFrontCamera) {
  SimRobot robot(small_config(), 1, "medkit");
  const Observation obs = robot.observe();
  ASSERT_TRUE(obs.images.count("front"));
  EXPECT_EQ(obs.images.at("front").width, 32);
  EXPECT_EQ(obs.images.at("front").channels, 3);
  EXPECT_EQ(obs.state.size(), 5u);
  EXPECT_FALSE(obs.instruction.empty());
}

TEST(SimRobot, ACollisionHaltsTheBaseAndLatchesTheSafetyLayer) {
  // Full speed ahead until something is hit; some seed's heading meets a wall or furniture.
  bool collided = false;
  for (std::uint64_t seed = 0; seed < 6 && !collided; ++seed) {
    SimRobot robot(small_config(), seed, "trash_bin");
    SafetyLayer safety(robot.limits(), robot.control_period_s());
    safety.restart(robot.hold_action(), 0.0);
    for (int i = 0; i < 800; ++i) {
      const double t = i * robot.control_period_s();
      safety.mark_fresh(t);
      const SafetyDecision d = safety.filter(std::vector<double>{0.5, 0.0}, robot.status(), t);
      if (d.stop) {
        robot.stop();
      } else {
        robot.apply(d.action);
      }
      const RobotStatus st = robot.status();
      if (st.episode_done) break;
      if (st.collision) {
        collided = true;
        EXPECT_NEAR(st.velocity[0], 0.0, 1e-9);  // the drive halted at once
        const SafetyDecision next = safety.filter(std::vector<double>{0.5, 0.0}, st, t + 0.02);
        EXPECT_TRUE(next.stop);
        EXPECT_TRUE(safety.latched());
        EXPECT_EQ(safety.snapshot().counters.collision, 1);
        break;
      }
    }
  }
  EXPECT_TRUE(collided);
}

TEST(SimRobot, JsonCommandsRunToCompletionPeriodByPeriod) {
  SimRobot robot(small_config(), 2, "ball");
  const double yaw0 = robot.status().state[2];
  int ticks = 0;
  CommandOutcome out = robot.execute_command(
      R"({"action": "rotate", "params": {"angle": 90, "is_clockwise": false}})",
      [&](const RobotStatus&) {
        ++ticks;
        return true;
      });
  ASSERT_TRUE(out.executed) << out.reason;
  EXPECT_TRUE(out.completed) << out.reason;
  EXPECT_GT(ticks, 10);
  EXPECT_GT(out.duration_s, 0.5);
  const double turned = std::remainder(robot.status().state[2] - yaw0, 2 * std::numbers::pi);
  EXPECT_NEAR(turned, std::numbers::pi / 2, 0.03);
  EXPECT_NEAR(robot.status().velocity[1], 0.0, 1e-6);

  // Aborted by the tick callback: the robot ends at rest.
  int n = 0;
  out = robot.execute_command(
      R"({"action": "rotate", "params": {"angle": 180, "is_clockwise": true}})",
      [&](const RobotStatus&) { return ++n < 5; });
  EXPECT_TRUE(out.aborted);
  EXPECT_FALSE(out.completed);
  EXPECT_NEAR(robot.status().velocity[1], 0.0, 1e-6);

  out = robot.execute_command("{\"action\": \"fly\"}", {});
  EXPECT_FALSE(out.executed);
  EXPECT_FALSE(out.reason.empty());

  // "move 0": the policy says it has arrived; the episode is over.
  out = robot.execute_command(R"({"action": "move", "params": {"distance": 0}})", {});
  EXPECT_TRUE(out.executed);
  EXPECT_TRUE(robot.status().episode_done);
}

TEST(SimRobot, WithoutAWorldOrTargetItIsNavAtMedkitAsBefore) {
  SimRobot robot(small_config());
  EXPECT_EQ(robot.world().name(), "nav");
  EXPECT_EQ(robot.status().target, "medkit");
  EXPECT_EQ(robot.scene()["target"], "medkit");
}

TEST(SimRobot, LimitsAndSceneDescribeTheEpisode) {
  SimRobot robot(small_config(), 4, "medkit");
  const ActionLimits l = robot.limits();
  ASSERT_EQ(l.dim(), 2);
  EXPECT_DOUBLE_EQ(l.max[0], 0.5);
  EXPECT_DOUBLE_EQ(l.max_velocity[0], 1.0);
  const RobotStatus st = robot.status();
  EXPECT_GE(st.position[0], l.workspace_min[0]);
  EXPECT_LE(st.position[0], l.workspace_max[0]);
  const nlohmann::json scene = robot.scene();
  EXPECT_EQ(scene["world"], "nav");
  EXPECT_EQ(scene["target"], "medkit");
  bool goal = false;
  for (const auto& o : scene["objects"]) goal = goal || o["goal"].get<bool>();
  EXPECT_TRUE(goal);
  EXPECT_NEAR(scene["pose"]["x"].get<double>(), st.position[0], 1e-9);
  EXPECT_FALSE(robot.map_image(10.0).empty());
  robot.reset(5, "ball");
  EXPECT_EQ(robot.status().steps, 0);
  EXPECT_THROW(robot.reset(5, "unicorn"), Error);
}

// Steers the base at the named object with twists until it is about half a metre from the
// object's surface or something stops it; false on a collision or after 40 s.
bool drive_to(SimRobot& robot, const std::string& name) {
  nlohmann::json object;
  const nlohmann::json scene = robot.scene();
  for (const auto& o : scene["objects"]) {
    if (o["name"] == name) object = o;
  }
  if (object.is_null()) return false;  // not in this layout
  const double size = std::max(object["half_x"].get<double>(), object["half_y"].get<double>());
  for (int step = 0; step < 2000; ++step) {
    const RobotStatus s = robot.status();
    if (s.collision) return false;
    const double dx = object["x"].get<double>() - s.position[0];
    const double dy = object["y"].get<double>() - s.position[1];
    const double bearing = std::remainder(std::atan2(dy, dx) - s.state[2], 2 * std::numbers::pi);
    const bool near = std::hypot(dx, dy) < size + 0.45;
    if (near && std::abs(bearing) < 0.1) return true;
    const double v = near || std::abs(bearing) > 0.3 ? 0.0 : 0.3;
    robot.apply({v, std::clamp(2.0 * bearing, -1.0, 1.0)});
  }
  return false;
}

// `reached` names the object the robot is at by the world's rule: nothing at the start, the
// other object (not the target) after driving up to it, so a free-text instruction that named
// another object is visible instead of a silent failure.
TEST(SimRobot, ReachedNamesTheObjectItStandsAtEvenWhenItIsNotTheTarget) {
  int arrivals = 0;
  for (std::uint64_t seed = 0; seed < 8 && arrivals < 2; ++seed) {
    SimRobot robot(small_config(), seed, "medkit");
    const RobotStatus start = robot.status();
    if (start.reached == "ball") continue;   // spawned at it: nothing to drive to
    if (!drive_to(robot, "ball")) continue;  // an obstacle in the way on this layout
    ++arrivals;
    const RobotStatus at = robot.status();
    EXPECT_EQ(at.reached, "ball") << "seed " << seed;
    EXPECT_EQ(at.target, "medkit");
    EXPECT_FALSE(at.success);
    // Backing away leaves nothing reached.
    for (int i = 0; i < 100 && !robot.status().collision; ++i) robot.apply({-0.3, 0.0});
    if (!robot.status().collision) EXPECT_EQ(robot.status().reached, "") << "seed " << seed;
  }
  EXPECT_EQ(arrivals, 2) << "the base reached the ball on fewer than two of eight layouts";
}

// The predicted path of a chunk, from the world's kinematics: nav a straight line along the
// heading for a forward twist (and where the base then really goes); the arm's tool where its
// joint targets put it — the hold action's row is the tool's position now.
TEST(SimRobot, PredictedPathFollowsTheWorldsKinematics) {
  SimRobot nav(small_config(), 3, "ball");
  const RobotStatus s0 = nav.status();
  const std::vector<std::vector<double>> forward(10, {0.2, 0.0});
  const auto path = nav.predicted_path(forward, 0.02);
  ASSERT_EQ(path.size(), 10u);
  const double yaw = s0.state[2];
  EXPECT_NEAR(path.back()[0], s0.position[0] + 10 * 0.2 * 0.02 * std::cos(yaw), 1e-9);
  EXPECT_NEAR(path.back()[1], s0.position[1] + 10 * 0.2 * 0.02 * std::sin(yaw), 1e-9);
  const auto turning = nav.predicted_path({{0.2, 1.0}, {0.2, 1.0}, {0.2, 1.0}}, 0.1);
  ASSERT_EQ(turning.size(), 3u);
  const double bend = std::atan2(turning[2][1] - turning[1][1], turning[2][0] - turning[1][0]);
  EXPECT_NEAR(std::remainder(bend - yaw, 2 * std::numbers::pi), 0.2, 1e-9);  // two turns in

  SimRobot arm(sim::find_world("tabletop"), small_config(), 4, "");
  const auto here = arm.predicted_path({arm.hold_action()}, 0.02);
  ASSERT_EQ(here.size(), 1u);
  const RobotStatus a = arm.status();  // position: the tool's
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(here[0][k], a.position[k], 1e-6) << k;
  std::vector<double> bent = arm.hold_action();
  bent[0] += 0.3;  // the shoulder pans: the tool swings round the base
  const auto there = arm.predicted_path({bent}, 0.02);
  EXPECT_GT(std::hypot(there[0][0] - here[0][0], there[0][1] - here[0][1]), 0.05);
  EXPECT_NEAR(there[0][2], here[0][2], 1e-6);
}

TEST(SimRobot, TabletopArmMovesToJointTargetsAndShowsBothCameras) {
  SimRobotConfig c = small_config();
  c.control_hz = 10.0;
  SimRobot robot(sim::find_world("tabletop"), c, 1, "");
  EXPECT_EQ(robot.world().name(), "tabletop");
  const RobotStatus before = robot.status();
  EXPECT_EQ(before.target, "pick_place");  // the world's default target
  ASSERT_EQ(before.state.size(), 7u);
  const ActionLimits l = robot.limits();
  ASSERT_EQ(l.dim(), 7);
  EXPECT_NO_THROW(l.validate());
  std::vector<double> hold = robot.hold_action();
  ASSERT_EQ(hold.size(), 7u);
  std::vector<double> target = hold;
  target[0] += 0.3;  // shoulder pan, within one period's step limit
  for (int i = 0; i < 20; ++i) robot.apply(target);
  const RobotStatus after = robot.status();
  EXPECT_EQ(after.steps, 20);
  EXPECT_NEAR(after.state[0], target[0], 0.05);
  EXPECT_THROW(robot.apply({0.0, 0.0}), Error);  // a twist is not an arm action

  const Observation obs = robot.observe();
  ASSERT_TRUE(obs.images.count("overhead"));
  ASSERT_TRUE(obs.images.count("front"));
  EXPECT_EQ(obs.images.at("front").width, 32);
  const nlohmann::json scene = robot.scene();
  EXPECT_EQ(scene["world"], "tabletop");
  EXPECT_GE(scene["links"].size(), 3u);
  EXPECT_FALSE(scene["objects"].empty());

  const CommandOutcome out =
      robot.execute_command(R"({"action": "move", "params": {"distance": 1}})", {});
  EXPECT_FALSE(out.executed);
  EXPECT_NE(out.reason.find("tabletop"), std::string::npos) << out.reason;
  EXPECT_THROW(robot.reset(2, "unicorn"), Error);
  robot.reset(2, "attribute");
  EXPECT_EQ(robot.status().target, "attribute");
}

// Optional cameras are off unless robot.extra_cameras names them; a name the world does not
// have as an optional camera is a config error naming it and the ones there are.
TEST(SimRobot, ExtraCamerasRenderTheWorldsOptionalOnesByName) {
  SimRobotConfig c = small_config();
  c.control_hz = 10.0;
  EXPECT_FALSE(SimRobot(sim::find_world("tabletop"), c, 1, "").observe().images.count("wrist"));
  c.extra_cameras = {"wrist"};
  const Observation obs = SimRobot(sim::find_world("tabletop"), c, 1, "").observe();
  ASSERT_TRUE(obs.images.count("wrist"));
  EXPECT_EQ(obs.images.at("wrist").width, 32);
  EXPECT_TRUE(obs.images.count("front"));
  c.extra_cameras = {"front"};  // a camera it always renders is not an optional one
  try {
    SimRobot(sim::find_world("tabletop"), c, 1, "");
    FAIL() << "expected vla::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("robot.extra_cameras"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("wrist"), std::string::npos) << e.what();
  }
}

// The loco robot's first interface (seed 004's discrete commands) walks through a controller
// file given as robot.controller; without one the robot cannot start and says how to get one.
TEST(SimRobot, LocoTakesCommandsThroughItsControllerFile) {
  SimRobotConfig c = small_config();
  try {
    SimRobot(sim::find_world("loco"), c, 1, "");
    FAIL() << "expected vla::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--recipe lmo"), std::string::npos) << e.what();
  }
  const auto dir = vla::testing::fresh_dir("sim_robot_loco");
  vla::testing::write_test_actor(dir / "actor.safetensors", 56, 12);
  c.controller = (dir / "actor.safetensors").string();
  SimRobot robot(sim::find_world("loco"), c, 1, "box_loading");
  const std::vector<double> hold = robot.hold_action();
  ASSERT_EQ(hold.size(), 14u);  // 3 flags, stance, 8 upper-body joints, 2 grippers
  for (int i = 0; i < 10; ++i) robot.apply(hold);
  EXPECT_EQ(robot.status().steps, 10);
  EXPECT_TRUE(robot.observe().images.count("head"));
  EXPECT_EQ(robot.scene()["world"], "loco");
}

TEST(SimRobot, TestOnlyProbeWorldIsARobotByNameAlone) {
  SimRobot robot(sim::find_world("probe"), small_config(), 5, "right");
  const ActionLimits l = robot.limits();
  ASSERT_EQ(l.dim(), 2);
  EXPECT_NO_THROW(l.validate());
  const Observation obs = robot.observe();
  ASSERT_TRUE(obs.images.count("front"));
  EXPECT_EQ(obs.images.at("front").width, 32);
  // Straight at the right mark (0.6, 0) in steps of at most 0.1 m per axis.
  for (int i = 0; i < 40 && !robot.status().episode_done; ++i) {
    const RobotStatus st = robot.status();
    robot.apply(
        {std::clamp(0.6 - st.position[0], -0.1, 0.1), std::clamp(0.0 - st.position[1], -0.1, 0.1)});
  }
  const RobotStatus done = robot.status();
  EXPECT_TRUE(done.episode_done);
  EXPECT_TRUE(done.success);
  const nlohmann::json scene = robot.scene();
  EXPECT_EQ(scene["world"], "probe");
  EXPECT_TRUE(scene["success"].get<bool>());
  EXPECT_EQ(scene["objects"].size(), 2u);
}

}  // namespace
}  // namespace vla::runtime
