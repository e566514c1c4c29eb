// SimBridge: a simulated world (sim/world.h, stepped by runtime::SimRobot) as a ROS 2 robot —
// what `vla ros2-sim --task <world>` runs. Its topics follow the world's features:
//
// Cameras (sensor-data QoS, at camera_hz): each of the world's cameras SimRobot renders (the
// non-optional ones) as sensor_msgs/Image (rgb8; raw_images) and/or sensor_msgs/CompressedImage
// ("png" | "jpeg") on `<topic>/compressed`. A world with one camera publishes it on
// "camera/image_raw" (what a single-camera ROS 2 robot, and Ros2Robot, use); a world with
// several publishes each on "<camera>/image_raw"; camera_topics overrides either ("" = off).
// Always: /clock (rosgraph_msgs/Clock, the sim's time, every period) and (default QoS) the
// episode status as JSON on episode_topic ({"episode", "done", "success", "collision", "steps",
// "time_s", "target", "seed", "instruction", "scene"}: the world's scene data for a UI), every
// 0.5 s and when an episode ends; reset_topic takes {"seed", "target"} (missing keys keep the
// current ones; an unknown target is refused and logged).
//
// A planar base (the world's first interface is kTwist; its state names x, y, yaw, v, omega):
// publishes nav_msgs/Odometry (frame "odom", child "base_link") every period; takes cmd_vel
// (geometry_msgs/Twist, [linear.x, angular.z]) and, when the world takes text commands,
// command_topic (std_msgs/String, the seed-001 JSON command, run by the world's CommandRunner;
// "" aborts the running one) with each outcome on command_result_topic. Each period applies the
// newest cmd_vel, or — when none came for cmd_timeout_s of sim time (a base's own watchdog) —
// brakes; at rest the world is not stepped (runtime::SimRobot::stop), so an idle robot's sim
// time stands still and spends no episode budget.
//
// A joint-space robot (World::joint_names() is not empty: kJointPosition / kJointDelta worlds):
// publishes sensor_msgs/JointState (names, positions as the state reports them, velocities)
// every period; takes joint_trajectory_topic (trajectory_msgs/JointTrajectory, checked and
// sampled as ros2/joint_trajectory.h says; a refused one is logged and counted, the running one
// goes on). A valid trajectory replaces the running one and starts at the next period
// (header.stamp is ignored); at control step k after its start the joint target is the
// trajectory at time_from_start = (k + 1) / control_hz, turned into the world's action by
// World::joint_action. The world is stepped only once the episode's first trajectory has come,
// and no more after the episode ended — an idle arm's sim clock stands still, as a base's.
//
// Periods are paced at control_hz × real_time_factor in wall time. start()/stop() are
// idempotent; the destructor stops. Thread-safe.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "vla/runtime/sim_robot.h"

namespace vla::sim {
class World;
}

namespace vla::ros2 {

struct SimBridgeConfig {
  int domain_id = 0;
  bool loopback_only = true;
  double camera_hz = 15.0;
  double real_time_factor = 1.0;                     // > 0: 2 = twice as fast as real time
  bool cameras = true;                               // false: no camera topics at all
  std::map<std::string, std::string> camera_topics;  // camera → topic; overrides the defaults
  bool raw_images = true;                            // sensor_msgs/Image on the camera topics
  std::string compressed;  // "" | "png" | "jpeg": also CompressedImage on <topic>/compressed
  int jpeg_quality = 90;
  std::string clock_topic = "clock";
  std::string episode_topic = "vla/episode";
  std::string reset_topic = "vla/reset";
  // Planar base.
  double cmd_timeout_s = 0.5;
  std::string odom_topic = "odom";
  std::string cmd_vel_topic = "cmd_vel";
  std::string command_topic = "vla/command";
  std::string command_result_topic = "vla/command_result";
  // Joint-space robot.
  std::string joint_state_topic = "joint_states";
  std::string joint_trajectory_topic = "joint_trajectory";
  std::string command_log;  // JSONL file of every command received ("" = none)
  void validate() const;    // throws kBadConfig naming the field
};

struct SimBridgeStats {
  std::int64_t periods = 0, images = 0, resets = 0;
  std::int64_t cmd_vel = 0, json_commands = 0;                                 // planar base
  std::int64_t joint_states = 0, trajectories = 0, trajectories_rejected = 0;  // joints
  std::int64_t episodes_done = 0;  // episodes that ended (success, budget or the policy's stop)
  bool last_success = false;
  int last_steps = 0;
  std::string last_rejection;  // why the newest refused trajectory was refused
  runtime::RobotStatus robot;  // as of the newest period
};

class SimBridge {
 public:
  // Resets `world` to episode (seed, target); target "" = the world's default. Throws
  // vla::Error (bad config) when the world is neither a planar base nor a joint-space robot.
  SimBridge(SimBridgeConfig config, const sim::World& world, runtime::SimRobotConfig robot,
            std::uint64_t seed, const std::string& target = "");
  ~SimBridge();
  SimBridge(const SimBridge&) = delete;
  SimBridge& operator=(const SimBridge&) = delete;

  void start();
  void stop();
  // Blocks until `episodes` episodes have ended or `timeout_s` passed; true when they ended.
  bool wait_episodes(std::int64_t episodes, double timeout_s) const;
  SimBridgeStats stats() const;
  runtime::SimRobot& robot();
  // True for a joint-space robot (JointState / JointTrajectory), false for a planar base.
  bool joints() const;
  // The joint names on the wire, in the order joint_states lists them (empty for a base).
  const std::vector<std::string>& joint_names() const;
  // The published cameras and their Image topics, in the world's order.
  std::vector<std::pair<std::string, std::string>> camera_topics() const;
  // Camera publishing can be paused (tests of a dead camera; the rest keeps running).
  void set_camera_enabled(bool enabled);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vla::ros2
