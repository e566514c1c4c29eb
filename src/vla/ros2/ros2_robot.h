// Ros2Robot: a ROS 2 robot as a runtime::Robot, over Fast-DDS (no ROS installation needed).
//
// Subscribes (ROS 2 topic names; sensor-data QoS for streams, default QoS for the rest):
//   image_topic (sensor_msgs/Image) and compressed_image_topic (sensor_msgs/CompressedImage,
//   optional) → the camera `camera_name`; odom_topic (nav_msgs/Odometry, twist mode) or
//   joint_state_topic (sensor_msgs/JointState, trajectory mode) → the state; clock_topic
//   (rosgraph_msgs/Clock) → the robot clock; instruction_topic (std_msgs/String) → the
//   instruction callback; episode_topic / command_result_topic (std_msgs/String JSON, libvla's
//   own, published by `vla ros2-sim`).
// Publishes: cmd_vel_topic (geometry_msgs/Twist, twist mode: actions are [v, omega]) or
//   joint_trajectory_topic (trajectory_msgs/JointTrajectory, trajectory mode: actions are joint
//   positions, one point at time_from_start = one control period); command_topic (std_msgs/String
//   carrying the seed-001 JSON command; an empty string aborts the running one); reset_topic.
//
// Staleness is judged by header stamps against the robot clock, not by arrival time: when the
// newest camera frame or state is older than stale_timeout_s on the robot clock (or none has come
// yet), apply() publishes a stop (zero Twist / hold the joints) instead of the action and counts
// it. The robot clock is the newest /clock message when one has come (and then /clock itself
// must keep arriving within stale_timeout_s of wall time, or everything counts as stale: a
// simulator that died stops its robot), else the system clock (ROS time). The runtime's safety
// layer sits in front of apply() unchanged; this check is the robot's own, behind it.
// A malformed message (an Image whose data length is not height × step, …) is dropped, counted
// and logged (rate limited); it never reaches the policy. Every queue is bounded: each topic keeps
// its QoS depth, and the robot keeps only the newest sample of each stream. Thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/runtime/robot.h"

namespace vla::ros2 {

struct Ros2RobotConfig {
  int domain_id = 0;
  bool loopback_only = true;   // shared memory + 127.0.0.1 only; false = every interface
  std::string mode = "twist";  // "twist" (mobile base, cmd_vel) | "trajectory" (arm)
  std::string camera_name = "front";
  std::string image_topic = "camera/image_raw";
  std::string compressed_image_topic;  // e.g. "camera/image_raw/compressed"; "" = off
  std::string odom_topic = "odom";
  std::string joint_state_topic = "joint_states";
  std::string clock_topic = "clock";  // "" = always the system clock
  std::string instruction_topic = "vla/instruction";
  std::string cmd_vel_topic = "cmd_vel";
  std::string joint_trajectory_topic = "joint_trajectory";
  std::string command_topic = "vla/command";  // JSON commands; "" = this robot takes none
  std::string command_result_topic = "vla/command_result";
  std::string episode_topic = "vla/episode";  // "" = the robot reports no episode status
  std::string reset_topic = "vla/reset";      // "" = reset() publishes nothing
  double stale_timeout_s = 0.5;     // T: camera / state older than this (robot clock) → stop
  double control_hz = 50.0;         // the rate apply() is called at
  double command_timeout_s = 60.0;  // robot time a JSON command may take before it counts as lost
  // Twist mode limits (the nav base's by default).
  double max_linear_mps = 0.5, max_angular_rps = 1.5;
  double max_linear_accel = 1.0, max_angular_accel = 4.0, jerk_limit = 20.0;
  // Trajectory mode: the joints (their order is the action's) and per-joint limits
  // (empty = unlimited values, 1 rad/s, 4 rad/s²).
  std::vector<std::string> joint_names;
  std::vector<double> joint_min, joint_max, joint_max_velocity, joint_max_acceleration;

  template <class V>
  void visit(V& v) {
    v("domain_id", domain_id);
    v("loopback_only", loopback_only);
    v("mode", mode);
    v("camera_name", camera_name);
    v("image_topic", image_topic);
    v("compressed_image_topic", compressed_image_topic);
    v("odom_topic", odom_topic);
    v("joint_state_topic", joint_state_topic);
    v("clock_topic", clock_topic);
    v("instruction_topic", instruction_topic);
    v("cmd_vel_topic", cmd_vel_topic);
    v("joint_trajectory_topic", joint_trajectory_topic);
    v("command_topic", command_topic);
    v("command_result_topic", command_result_topic);
    v("episode_topic", episode_topic);
    v("reset_topic", reset_topic);
    v("stale_timeout_s", stale_timeout_s);
    v("control_hz", control_hz);
    v("command_timeout_s", command_timeout_s);
    v("max_linear_mps", max_linear_mps);
    v("max_angular_rps", max_angular_rps);
    v("max_linear_accel", max_linear_accel);
    v("max_angular_accel", max_angular_accel);
    v("jerk_limit", jerk_limit);
    v("joint_names", joint_names);
    v("joint_min", joint_min);
    v("joint_max", joint_max);
    v("joint_max_velocity", joint_max_velocity);
    v("joint_max_acceleration", joint_max_acceleration);
  }
  void validate() const;  // throws kBadConfig naming the field (topic names included)
};

struct Ros2RobotStats {
  std::int64_t images = 0, images_rejected = 0, states = 0, clocks = 0, instructions = 0;
  std::int64_t published = 0;    // cmd_vel / trajectory messages
  std::int64_t stale_stops = 0;  // apply() calls turned into stops by stale streams
  std::string last_rejection;    // why the last malformed message was dropped
  std::string stale_reason;      // "" when fresh
};

class Ros2Robot : public runtime::Robot {
 public:
  explicit Ros2Robot(Ros2RobotConfig config);  // joins the domain; throws vla::Error
  ~Ros2Robot() override;

  Observation observe() override;  // throws vla::Error while no camera frame / state has come
  void apply(const std::vector<double>& action) override;
  runtime::CommandOutcome execute_command(const std::string& json,
                                          const runtime::CommandTick& tick) override;
  void stop() override;
  runtime::RobotStatus status() const override;
  void reset(std::uint64_t seed, const std::string& target) override;
  nlohmann::json scene() const override;
  runtime::ActionLimits limits() const override;
  std::vector<double> hold_action() const override;
  double control_period_s() const override { return 1.0 / config_.control_hz; }

  // Called (on a DDS thread) with every instruction that arrives on instruction_topic.
  void set_instruction_handler(std::function<void(const std::string&)> handler);
  Ros2RobotStats stats() const;
  // The robot clock now (see above), seconds.
  double robot_time_s() const;
  // Waits until every topic this robot writes (the action topic, and command_topic / reset_topic
  // when set) has a subscriber matched on this robot's side; false after `timeout`. DDS matching
  // is per side: a reader can see this writer before this writer sees it, and a sample written in
  // between reaches nobody (volatile durability). A robot that never subscribes to libvla's own
  // command/reset topics never matches them: set those topics to "" for it.
  bool wait_for_subscribers(std::chrono::milliseconds timeout) const;
  const Ros2RobotConfig& config() const { return config_; }

 private:
  struct Impl;
  Ros2RobotConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vla::ros2
