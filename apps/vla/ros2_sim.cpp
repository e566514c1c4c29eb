// `vla ros2-sim --task <world>`: a simulated world as a ROS 2 robot over Fast-DDS
// (vla::ros2::SimBridge). Its topics follow the world: cameras and /clock out always; a planar
// base (nav) odometry out, cmd_vel and seed-001 JSON commands in; a joint-space robot (tabletop,
// probe) joint_states out, JointTrajectory in; resets in. Thin: parse flags, run the bridge until
// a signal or the requested number of episodes has ended, print a one-line JSON summary.
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "signal_wait.h"
#include "vla/core/config.h"
#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/ros2/sim_bridge.h"
#include "vla/runtime/sim_robot.h"
#include "vla/sim/registry.h"

namespace vla::app {

namespace {

// The sim robot's keys, overridable with --set robot.KEY=V (a config root for config::load).
struct Ros2SimOptions {
  runtime::SimRobotConfig robot;
  template <class V>
  void visit(V& v) {
    v("robot", robot);
  }
};

struct SimCommandOptions {
  std::string task = sim::world_names().front();
  int domain = 0;
  double rate_hz = 0.0;
  double speed = 1.0;
  double camera_hz = 15.0;
  int width = 0, height = 0;
  std::uint64_t seed = 0;
  std::string target;
  std::int64_t episodes = 0;
  std::string image_topic;  // a single-camera world's topic
  std::vector<std::string> camera_topics;
  ros2::SimBridgeConfig topics;
  std::vector<std::string> overrides;
};

// A twist base is driven by streaming cmd_vel, at the runtime's control rate (50 Hz); a
// joint-space robot by timed trajectories, at the world's own rate (what they are planned at).
double default_rate(const sim::World& world) {
  if (world.joint_names().empty()) return runtime::SimRobotConfig{}.control_hz;
  sim::EnvOptions o;
  o.render = false;
  return world.make_env(o)->control_hz();
}

ros2::SimBridgeConfig bridge_config(const SimCommandOptions& o, const sim::World& world) {
  ros2::SimBridgeConfig c = o.topics;
  c.domain_id = o.domain;
  c.camera_hz = o.camera_hz;
  c.real_time_factor = o.speed;
  for (const std::string& spec : o.camera_topics) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw_invalid_argument("--camera-topic wants CAMERA=TOPIC, got '" + spec + "'");
    }
    c.camera_topics[spec.substr(0, eq)] = spec.substr(eq + 1);
  }
  if (!o.image_topic.empty()) {
    std::vector<std::string> cameras;
    for (const auto& cam : world.features().cameras) {
      if (!cam.optional) cameras.push_back(cam.name);
    }
    if (cameras.size() != 1) {
      throw_invalid_argument("--image-topic names the topic of a single-camera world; the " +
                             world.name() + " world has " + std::to_string(cameras.size()) +
                             " cameras: use --camera-topic CAMERA=TOPIC");
    }
    c.camera_topics[cameras.front()] = o.image_topic;
  }
  return c;
}

void run(const SimCommandOptions& o) {
  const sim::World& world = sim::find_world(o.task);
  if (!o.target.empty()) world.check_target(o.target);
  StopSignals stop_signals;  // before any thread starts
  Ros2SimOptions sim = config::load<Ros2SimOptions>("", o.overrides);
  sim.robot.control_hz = o.rate_hz > 0 ? o.rate_hz : default_rate(world);
  if (o.width > 0) sim.robot.image_width = o.width;
  if (o.height > 0) sim.robot.image_height = o.height;
  sim.robot.validate();
  const ros2::SimBridgeConfig config = bridge_config(o, world);
  ros2::SimBridge bridge(config, world, sim.robot, o.seed, o.target);
  bridge.start();
  std::string out = "rt/" + config.clock_topic;
  for (const auto& [camera, topic] : bridge.camera_topics()) out += ", rt/" + topic;
  out += ", rt/" + (bridge.joints() ? config.joint_state_topic : config.odom_topic);
  const std::string in = bridge.joints() ? config.joint_trajectory_topic : config.cmd_vel_topic;
  std::cout << "vla ros2-sim (" << world.name() << ", " << bridge.robot().status().target
            << ", seed " << o.seed << "): \"" << bridge.robot().task_instruction() << "\"; domain "
            << o.domain << ", publishing " << out << "; listening on rt/" << in << "; Ctrl-C stops"
            << std::endl;

  // Wait for a signal, or (with --episodes) for the episodes to end, whichever comes first.
  const int signal =
      stop_signals.wait([&] { return o.episodes > 0 && bridge.wait_episodes(o.episodes, 0.0); });
  if (signal != 0) log::info("ros2-sim: {} received, stopping", StopSignals::name(signal));
  bridge.stop();
  const ros2::SimBridgeStats s = bridge.stats();
  std::cout << nlohmann::json{{"world", world.name()},
                              {"episodes_done", s.episodes_done},
                              {"success", s.last_success},
                              {"steps", s.episodes_done > 0 ? s.last_steps : s.robot.steps},
                              {"cmd_vel", s.cmd_vel},
                              {"json_commands", s.json_commands},
                              {"trajectories", s.trajectories},
                              {"trajectories_rejected", s.trajectories_rejected},
                              {"joint_states", s.joint_states},
                              {"images", s.images},
                              {"resets", s.resets}}
                   .dump()
            << std::endl;
}

}  // namespace

void add_ros2_sim_command(CLI::App& app) {
  auto o = std::make_shared<SimCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "ros2-sim",
      "Run a simulated world as a ROS 2 robot (cameras and /clock out; a base: odometry out, "
      "cmd_vel and JSON commands in; joints: joint_states out, JointTrajectory in)");
  cmd->add_option("--task", o->task, "world")
      ->check(CLI::IsMember(sim::world_names()))
      ->capture_default_str();
  cmd->add_option("--ros-domain", o->domain, "ROS 2 domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd->add_option("--rate", o->rate_hz,
                  "control rate: sim steps per second (default: 50 for a twist base, the "
                  "world's own for a joint robot)");
  cmd->add_option("--speed", o->speed, "pace at this multiple of real time")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--camera-hz", o->camera_hz, "camera frames per second")->capture_default_str();
  cmd->add_option("--width", o->width, "camera width (default robot.image_width)")
      ->check(CLI::Range(8, 640));
  cmd->add_option("--height", o->height, "camera height (default robot.image_height)")
      ->check(CLI::Range(8, 480));
  cmd->add_option("--seed", o->seed, "layout seed of the first episode")->capture_default_str();
  cmd->add_option("--target", o->target, "target of the first episode (default: the world's)");
  cmd->add_option("--episodes", o->episodes, "exit after this many episodes ended (0 = run on)")
      ->capture_default_str();
  cmd->add_option("--command-log", o->topics.command_log, "JSONL file of every command received");
  cmd->add_option("--image-topic", o->image_topic,
                  "Image topic of a single-camera world (default camera/image_raw)");
  cmd->add_option("--camera-topic", o->camera_topics,
                  "CAMERA=TOPIC: a camera's Image topic, \"\" = not published (repeatable; "
                  "default <camera>/image_raw when the world has several)");
  cmd->add_option("--compressed", o->topics.compressed,
                  "also publish sensor_msgs/CompressedImage on <image topic>/compressed")
      ->check(CLI::IsMember({"png", "jpeg"}));
  cmd->add_flag("!--no-raw", o->topics.raw_images, "no sensor_msgs/Image topics");
  cmd->add_option("--odom-topic", o->topics.odom_topic)->capture_default_str();
  cmd->add_option("--cmd-vel-topic", o->topics.cmd_vel_topic)->capture_default_str();
  cmd->add_option("--command-topic", o->topics.command_topic, "seed-001 JSON commands")
      ->capture_default_str();
  cmd->add_option("--joint-state-topic", o->topics.joint_state_topic)->capture_default_str();
  cmd->add_option("--joint-trajectory-topic", o->topics.joint_trajectory_topic)
      ->capture_default_str();
  cmd->add_option("--clock-topic", o->topics.clock_topic)->capture_default_str();
  cmd->add_option("--set", o->overrides,
                  "override a sim robot key: --set robot.max_steps=500 (repeatable)");
  cmd->callback([o] { run(*o); });
}

}  // namespace vla::app
