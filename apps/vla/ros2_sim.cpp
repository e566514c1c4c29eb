// `vla ros2-sim`: a simulator as a ROS 2 robot over Fast-DDS. --task nav (vla::ros2::SimBridge):
// camera images, odometry and /clock out; cmd_vel, seed-001 JSON commands and resets in.
// --task tabletop (vla::ros2::TabletopBridge): camera images (raw and/or compressed),
// joint_states and /clock out; JointTrajectory and resets in. Thin: parse flags, run the bridge
// until a signal or the requested number of episodes has ended, print a one-line JSON summary.
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "signal_wait.h"
#include "vla/core/config.h"
#include "vla/core/log.h"
#include "vla/ros2/sim_bridge.h"
#include "vla/ros2/tabletop_bridge.h"
#include "vla/runtime/sim_robot.h"
#include "vla/sim/worlds/tabletop/tabletop_instructions.h"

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

struct TabletopOptions {
  std::string family = "pick_place";
  int width = 128, height = 128;
  bool wrist = false;
  ros2::TabletopBridgeConfig topics;
};

// --task tabletop: runs until a signal or `episodes` episodes ended; prints the summary.
void run_tabletop(const TabletopOptions& t, int domain, double rate_hz, double camera_hz,
                  double speed, std::uint64_t seed, std::int64_t episodes) {
  StopSignals stop_signals;  // before any thread starts
  sim::tabletop::TabletopConfig env;
  env.image_width = t.width;
  env.image_height = t.height;
  env.wrist_camera = t.wrist;
  env.control_hz = rate_hz;
  ros2::TabletopBridgeConfig config = t.topics;
  config.domain_id = domain;
  config.camera_hz = camera_hz;
  config.real_time_factor = speed;
  ros2::TabletopBridge bridge(config, env, seed, t.family);
  bridge.start();
  std::cout << "vla ros2-sim (tabletop, " << t.family << ", seed " << seed << "): \""
            << bridge.instruction() << "\"; domain " << domain << ", publishing rt/"
            << config.joint_state_topic << ", rt/" << config.clock_topic << " and the cameras; "
            << "listening on rt/" << config.joint_trajectory_topic << "; Ctrl-C stops" << std::endl;
  const int signal =
      stop_signals.wait([&] { return episodes > 0 && bridge.wait_episodes(episodes, 0.0); });
  if (signal != 0) log::info("ros2-sim: {} received, stopping", StopSignals::name(signal));
  bridge.stop();
  const ros2::TabletopBridgeStats s = bridge.stats();
  std::cout << nlohmann::json{{"episodes_done", s.episodes_done},
                              {"success", s.last_success},
                              {"steps", s.episodes_done > 0 ? s.last_steps : s.steps},
                              {"trajectories", s.trajectories},
                              {"trajectories_rejected", s.trajectories_rejected},
                              {"images", s.images},
                              {"joint_states", s.joint_states},
                              {"resets", s.resets}}
                   .dump()
            << std::endl;
}

}  // namespace

void add_ros2_sim_command(CLI::App& app) {
  struct Options {
    std::string task = "nav";
    int domain = 0;
    double rate_hz = 50.0;
    double speed = 1.0;
    double camera_hz = 15.0;
    std::uint64_t seed = 0;
    std::string target = "medkit";
    std::int64_t episodes = 0;
    std::string command_log;
    ros2::SimBridgeConfig topics;
    std::vector<std::string> overrides;
    TabletopOptions tabletop;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "ros2-sim",
      "Run the simulator as a ROS 2 robot (nav: camera, odometry, /clock out, cmd_vel in; "
      "tabletop: cameras, joint_states, /clock out, JointTrajectory in)");
  cmd->add_option("--task", o->task, "world")
      ->check(CLI::IsMember({"nav", "tabletop"}))
      ->capture_default_str();
  cmd->add_option("--ros-domain", o->domain, "ROS 2 domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd->add_option("--rate", o->rate_hz,
                  "control rate: sim steps per second (default: nav 50, tabletop 10; 10..50)");
  cmd->add_option("--speed", o->speed, "tabletop: pace at this multiple of real time")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--camera-hz", o->camera_hz, "camera frames per second")->capture_default_str();
  cmd->add_option("--seed", o->seed, "layout seed of the first episode")->capture_default_str();
  cmd->add_option("--target", o->target, "target of the first episode")
      ->check(CLI::IsMember({"ball", "medkit", "trash_bin"}))
      ->capture_default_str();
  cmd->add_option("--episodes", o->episodes, "exit after this many episodes ended (0 = run on)")
      ->capture_default_str();
  cmd->add_option("--command-log", o->command_log, "JSONL file of every command received");
  cmd->add_option("--image-topic", o->topics.image_topic)->capture_default_str();
  cmd->add_option("--odom-topic", o->topics.odom_topic)->capture_default_str();
  cmd->add_option("--cmd-vel-topic", o->topics.cmd_vel_topic)->capture_default_str();
  cmd->add_option("--command-topic", o->topics.command_topic, "seed-001 JSON commands")
      ->capture_default_str();
  cmd->add_option("--clock-topic", o->topics.clock_topic)->capture_default_str();
  auto& t = o->tabletop;
  cmd->add_option("--family", t.family, "tabletop task family")
      ->check(CLI::IsMember(sim::tabletop::task_families()))
      ->capture_default_str();
  cmd->add_option("--width", t.width, "tabletop camera width")->check(CLI::Range(8, 640));
  cmd->add_option("--height", t.height, "tabletop camera height")->check(CLI::Range(8, 480));
  cmd->add_flag("--wrist", t.wrist, "tabletop: also publish the wrist camera");
  cmd->add_option("--compressed", t.topics.compressed,
                  "tabletop: also publish sensor_msgs/CompressedImage on <image topic>/compressed")
      ->check(CLI::IsMember({"png", "jpeg"}));
  cmd->add_flag("!--no-raw", t.topics.raw_images, "tabletop: no sensor_msgs/Image topics");
  cmd->add_option("--overhead-topic", t.topics.overhead_topic)->capture_default_str();
  cmd->add_option("--front-topic", t.topics.front_topic)->capture_default_str();
  cmd->add_option("--wrist-topic", t.topics.wrist_topic)->capture_default_str();
  cmd->add_option("--joint-state-topic", t.topics.joint_state_topic)->capture_default_str();
  cmd->add_option("--joint-trajectory-topic", t.topics.joint_trajectory_topic)
      ->capture_default_str();
  cmd->add_option("--set", o->overrides,
                  "override a sim robot key: --set robot.max_steps=500 (repeatable)");
  cmd->callback([o, cmd] {
    if (o->task == "tabletop") {
      o->tabletop.topics.clock_topic = o->topics.clock_topic;
      const double rate = cmd->count("--rate") > 0 ? o->rate_hz : 10.0;
      run_tabletop(o->tabletop, o->domain, rate, o->camera_hz, o->speed, o->seed, o->episodes);
      return;
    }
    StopSignals stop_signals;  // before any thread starts

    Ros2SimOptions sim = config::load<Ros2SimOptions>("", o->overrides);
    sim.robot.control_hz = o->rate_hz;
    sim.robot.validate();
    ros2::SimBridgeConfig bridge_config = o->topics;
    bridge_config.domain_id = o->domain;
    bridge_config.camera_hz = o->camera_hz;
    bridge_config.command_log = o->command_log;
    ros2::SimBridge bridge(bridge_config, sim.robot, o->seed, o->target);
    bridge.start();
    std::cout << "vla ros2-sim: domain " << o->domain << ", publishing rt/"
              << bridge_config.image_topic << ", rt/" << bridge_config.odom_topic << ", rt/"
              << bridge_config.clock_topic << "; listening on rt/" << bridge_config.cmd_vel_topic
              << "; Ctrl-C stops" << std::endl;

    // Wait for a signal, or (with --episodes) for the episodes to end, whichever comes first.
    const int signal = stop_signals.wait(
        [&] { return o->episodes > 0 && bridge.wait_episodes(o->episodes, 0.0); });
    if (signal != 0) log::info("ros2-sim: {} received, stopping", StopSignals::name(signal));
    bridge.stop();
    const ros2::SimBridgeStats s = bridge.stats();
    std::cout << nlohmann::json{{"episodes_done", s.episodes_done},
                                {"success", s.last_success},
                                {"steps", s.episodes_done > 0 ? s.last_steps : s.robot.steps},
                                {"cmd_vel", s.cmd_vel},
                                {"json_commands", s.json_commands},
                                {"images", s.images},
                                {"resets", s.resets}}
                     .dump()
              << std::endl;
  });
}

}  // namespace vla::app
