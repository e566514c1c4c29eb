// TabletopBridge: the tabletop arm world (sim::tabletop::TabletopEnv) as a ROS 2 robot — what
// `vla ros2-sim --task tabletop` runs.
//
// Joints: the six arm joints by their MJCF names (shoulder_pan, shoulder_lift, elbow,
// forearm_roll, wrist_pitch, tool_roll; radians) and "gripper", the finger gap in metres
// (0 = closed, sim::tabletop::arm_spec().max_opening = fully open), in both directions.
// Publishes (sensor-data QoS): every camera ("overhead", "front", "wrist" when enabled) as
// sensor_msgs/Image (rgb8) and/or sensor_msgs/CompressedImage ("png" | "jpeg") on
// `<image topic>/compressed` at camera_hz; joint_states (sensor_msgs/JointState: names,
// positions, velocities) and /clock (the sim's time) every control period; (default QoS) the
// episode status as JSON on episode_topic ({"episode", "done", "success", "failed",
// "truncated", "steps", "time_s", "family", "instruction", "seed"}).
// Subscribes: joint_trajectory_topic (trajectory_msgs/JointTrajectory) and reset_topic
// (std_msgs/String JSON {"seed", "family"}; missing keys keep the current ones).
//
// A trajectory names the 7 joints (any order, each once) and holds at most kMaxTrajectoryPoints
// points whose positions are finite, one per joint, with time_from_start non-decreasing;
// anything else is rejected with the reason (logged, counted) and the running trajectory goes
// on. A valid one replaces the running one and starts at the next control period (header.stamp
// is ignored); at control step k after its start the joint-position target (env action
// interface kJointPosition: [q*, s = gap / max_opening]) is the trajectory at
// time_from_start = (k + 1) / control_hz, linearly interpolated between points (from the
// current target before the first point), the last point held after the end. An empty
// trajectory holds the current target.
// Time: the world is stepped only once the episode's first trajectory has come, and no more
// after the episode ended (success, failure or the time budget) — an idle arm's sim clock
// stands still, as the nav bridge's. Periods are paced at control_hz × real_time_factor in
// wall time. start()/stop() are idempotent; the destructor stops. Thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vla/sim/worlds/tabletop/tabletop_env.h"

namespace vla::ros2 {

inline constexpr std::size_t kMaxTrajectoryPoints = 100000;

struct TabletopBridgeConfig {
  int domain_id = 0;
  bool loopback_only = true;
  double camera_hz = 10.0;
  double real_time_factor = 1.0;                      // > 0: 2 = twice as fast as real time
  std::string overhead_topic = "overhead/image_raw";  // "" = the camera is not published
  std::string front_topic = "front/image_raw";
  std::string wrist_topic = "wrist/image_raw";  // used when the env renders the wrist camera
  bool raw_images = true;                       // sensor_msgs/Image on the topics above
  std::string compressed;  // "" | "png" | "jpeg": also CompressedImage on <topic>/compressed
  int jpeg_quality = 90;
  std::string joint_state_topic = "joint_states";
  std::string clock_topic = "clock";
  std::string joint_trajectory_topic = "joint_trajectory";
  std::string episode_topic = "vla/episode";
  std::string reset_topic = "vla/reset";
  void validate() const;  // throws kBadConfig naming the field
};

struct TabletopBridgeStats {
  std::int64_t periods = 0, steps = 0, images = 0, joint_states = 0;
  std::int64_t trajectories = 0, trajectories_rejected = 0, resets = 0;
  std::int64_t episodes_done = 0;
  bool last_success = false;
  int last_steps = 0;
  std::string last_rejection;  // why the newest rejected trajectory was refused
};

class TabletopBridge {
 public:
  // `env.render` decides whether cameras are published; `family` "" = pick_place.
  TabletopBridge(TabletopBridgeConfig config, sim::tabletop::TabletopConfig env, std::uint64_t seed,
                 const std::string& family);
  ~TabletopBridge();
  TabletopBridge(const TabletopBridge&) = delete;
  TabletopBridge& operator=(const TabletopBridge&) = delete;

  void start();
  void stop();
  // Blocks until `episodes` episodes have ended or `timeout_s` passed; true when they ended.
  bool wait_episodes(std::int64_t episodes, double timeout_s) const;
  TabletopBridgeStats stats() const;
  // The joint names on the wire, in the order joint_states lists them.
  static std::vector<std::string> joint_names();
  // The current episode's instruction (for the CLI's banner).
  std::string instruction() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vla::ros2
