// SimBridge: the nav simulator (runtime::SimRobot) as a ROS 2 robot (`vla ros2-sim --task nav`).
//
// Publishes (sensor-data QoS): camera frames (sensor_msgs/Image, rgb8) at camera_hz, odometry
// (nav_msgs/Odometry, frame "odom", child "base_link") and /clock (rosgraph_msgs/Clock, the sim's
// time) every period; (default QoS) the episode status as JSON on episode_topic
// ({"episode", "done", "success", "collision", "steps", "target", "scene"}), and each JSON
// command's outcome on command_result_topic.
// Subscribes: cmd_vel (geometry_msgs/Twist, [linear.x, angular.z]); command_topic (std_msgs/String,
// the seed-001 JSON command, run by the sim's drive controller; "" aborts the running one);
// reset_topic ({"seed", "target"}).
// Steps at rate_hz in real time: each period applies the newest cmd_vel, or — when none came for
// cmd_timeout_s of sim time (a base's own watchdog) — brakes; at rest the world is not stepped
// (runtime::SimRobot::stop), so an idle robot's sim time stands still and spends no episode budget.
// start()/stop() are idempotent; the destructor stops. Thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vla/runtime/sim_robot.h"

namespace vla::ros2 {

struct SimBridgeConfig {
  int domain_id = 0;
  bool loopback_only = true;
  double camera_hz = 15.0;
  double cmd_timeout_s = 0.5;
  std::string image_topic = "camera/image_raw";
  std::string odom_topic = "odom";
  std::string clock_topic = "clock";
  std::string cmd_vel_topic = "cmd_vel";
  std::string command_topic = "vla/command";
  std::string command_result_topic = "vla/command_result";
  std::string episode_topic = "vla/episode";
  std::string reset_topic = "vla/reset";
  std::string command_log;  // JSONL file of every command received ("" = none)
  void validate() const;    // throws kBadConfig
};

struct SimBridgeStats {
  std::int64_t periods = 0, images = 0, cmd_vel = 0, json_commands = 0, resets = 0;
  std::int64_t episodes_done = 0;  // episodes that ended (success, budget or the policy's stop)
  bool last_success = false;
  int last_steps = 0;
  runtime::RobotStatus robot;
};

class SimBridge {
 public:
  SimBridge(SimBridgeConfig config, runtime::SimRobotConfig robot, std::uint64_t seed,
            const std::string& target);
  ~SimBridge();
  SimBridge(const SimBridge&) = delete;
  SimBridge& operator=(const SimBridge&) = delete;

  void start();
  void stop();
  // Blocks until `episodes` episodes have ended or `timeout_s` passed; true when they ended.
  bool wait_episodes(std::int64_t episodes, double timeout_s) const;
  SimBridgeStats stats() const;
  runtime::SimRobot& robot();
  // Camera publishing can be paused (tests of a dead camera; the rest keeps running).
  void set_camera_enabled(bool enabled);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vla::ros2
