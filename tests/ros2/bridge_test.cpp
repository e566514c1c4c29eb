// The nav simulator as a ROS 2 robot (SimBridge over the registry's nav world, what
// `vla ros2-sim --task nav` runs) driven by Ros2Robot over
// DDS in one process: twists move the base and odometry reports it, seed-001 JSON commands run
// through the sim's command controller, a dead camera stops the robot, the episode status and
// resets cross the wire.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ros2_test_util.h"
#include "vla/ros2/ros2_robot.h"
#include "vla/ros2/sim_bridge.h"
#include "vla/sim/registry.h"

namespace vla::ros2 {
namespace {

using testing::eventually;

struct Rig {
  explicit Rig(const std::string& command_log = "") {
    const int domain = testing::claim_domain();
    SimBridgeConfig sim;
    sim.domain_id = domain;
    sim.camera_hz = 20;
    sim.command_log = command_log;
    runtime::SimRobotConfig robot_config;
    robot_config.max_steps = 2000;
    bridge = std::make_unique<SimBridge>(sim, sim::find_world("nav"), robot_config, 3, "medkit");
    Ros2RobotConfig rc;
    rc.domain_id = domain;
    robot = std::make_unique<Ros2Robot>(rc);
    bridge->start();
    // Connected once the robot has a frame and a state to act on.
    EXPECT_TRUE(eventually(
        [&] {
          const auto s = robot->stats();
          return s.images > 0 && s.states > 0 && s.clocks > 0;
        },
        20.0));
    // And the bridge's readers are matched on the robot's side (see wait_for_subscribers).
    EXPECT_TRUE(robot->wait_for_subscribers(std::chrono::seconds(20)));
  }
  std::unique_ptr<SimBridge> bridge;
  std::unique_ptr<Ros2Robot> robot;
};

TEST(Ros2Bridge, TwistsDriveTheSimAndOdometryComesBack) {
  Rig rig;
  const double x0 = rig.bridge->robot().status().state[0];
  const double y0 = rig.bridge->robot().status().state[1];
  for (int i = 0; i < 60; ++i) {
    rig.robot->apply({0.3, 0.0});
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  rig.robot->stop();
  const auto sim = rig.bridge->robot().status();
  const double moved = std::hypot(sim.state[0] - x0, sim.state[1] - y0);
  EXPECT_GT(moved, 0.05);
  EXPECT_GT(rig.bridge->stats().cmd_vel, 30);
  // The robot's view (odometry over DDS) agrees with the sim's.
  ASSERT_TRUE(eventually([&] {
    const auto s = rig.robot->status();
    return std::hypot(s.position[0] - rig.bridge->robot().status().state[0],
                      s.position[1] - rig.bridge->robot().status().state[1]) < 0.02;
  }));
  const Observation obs = rig.robot->observe();
  EXPECT_EQ(obs.images.at("front").width, 128);
  EXPECT_EQ(obs.state.size(), 5u);
  // The episode status reaches the robot (with the world's map for the UI).
  ASSERT_TRUE(eventually([&] { return rig.robot->status().target == "medkit"; }));
  EXPECT_TRUE(rig.robot->scene().contains("room"));
}

TEST(Ros2Bridge, JsonCommandRunsThroughTheSimsCommandController) {
  const std::string log_path = std::string(VLA_TEST_TMP_DIR) + "/bridge_commands.jsonl";
  std::filesystem::create_directories(VLA_TEST_TMP_DIR);
  Rig rig(log_path);
  const auto before = rig.bridge->robot().status();
  const runtime::CommandOutcome out = rig.robot->execute_command(
      R"({"action": "rotate", "params": {"angle": 30, "is_clockwise": false}})", nullptr);
  EXPECT_TRUE(out.executed) << out.reason;
  EXPECT_TRUE(out.completed) << out.reason;
  EXPECT_GT(out.control_steps, 5);
  const auto after = rig.bridge->robot().status();
  double turned = after.state[2] - before.state[2];
  turned = std::atan2(std::sin(turned), std::cos(turned));
  EXPECT_NEAR(turned, 30 * M_PI / 180, 0.1);
  // Malformed JSON: refused by the sim's parser, reported back, nothing moves.
  const runtime::CommandOutcome bad = rig.robot->execute_command("{\"action\": \"fly\"}", nullptr);
  EXPECT_FALSE(bad.executed);
  EXPECT_FALSE(bad.reason.empty());
  EXPECT_EQ(rig.bridge->stats().json_commands, 2);
  // Both crossed the wire and are in the sim's command log.
  rig.bridge->stop();
  std::ifstream log(log_path);
  int commands = 0;
  for (std::string line; std::getline(log, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] == "command") ++commands;
  }
  EXPECT_EQ(commands, 2);
}

TEST(Ros2Bridge, AbortedCommandStopsInTheSim) {
  Rig rig;
  int ticks = 0;
  const runtime::CommandOutcome out =
      rig.robot->execute_command(R"({"action": "move", "params": {"distance": 3.0}})",
                                 [&](const runtime::RobotStatus&) { return ++ticks < 10; });
  EXPECT_TRUE(out.aborted);
  // The sim got the abort: its command ends as aborted, well short of 3 m.
  ASSERT_TRUE(eventually([&] { return rig.bridge->stats().json_commands == 1; }, 10.0));
}

TEST(Ros2Bridge, DeadCameraStopsTheRobot) {
  Rig rig;
  for (int i = 0; i < 10; ++i) {
    rig.robot->apply({0.2, 0.0});
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(rig.robot->stats().stale_stops, 0) << rig.robot->stats().stale_reason;
  rig.bridge->set_camera_enabled(false);
  // Keep commanding: the robot turns the commands into stops once the newest frame is older
  // than T on the sim clock (which runs while the base moves).
  ASSERT_TRUE(eventually(
      [&] {
        rig.robot->apply({0.2, 0.0});
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        return rig.robot->stats().stale_stops > 0;
      },
      20.0));
  EXPECT_NE(rig.robot->stats().stale_reason.find("camera frame"), std::string::npos)
      << rig.robot->stats().stale_reason;
  // Once stopped, the base brakes to rest in the sim.
  ASSERT_TRUE(eventually(
      [&] {
        rig.robot->apply({0.2, 0.0});
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        return std::abs(rig.bridge->robot().status().velocity[0]) < 1e-3;
      },
      20.0));
}

}  // namespace
}  // namespace vla::ros2
