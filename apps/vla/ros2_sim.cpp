// `vla ros2-sim`: the nav simulator as a ROS 2 robot over Fast-DDS (vla::ros2::SimBridge):
// camera images, odometry and /clock out; cmd_vel, seed-001 JSON commands and resets in. Thin:
// parse flags, run the bridge until a signal or the requested number of episodes has ended, print
// a one-line JSON summary.
#include <pthread.h>

#include <csignal>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "vla/core/config.h"
#include "vla/core/log.h"
#include "vla/ros2/sim_bridge.h"
#include "vla/runtime/sim_robot.h"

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

}  // namespace

void add_ros2_sim_command(CLI::App& app) {
  struct Options {
    std::string task = "nav";
    int domain = 0;
    double rate_hz = 50.0;
    double camera_hz = 15.0;
    std::uint64_t seed = 0;
    std::string target = "medkit";
    std::int64_t episodes = 0;
    std::string command_log;
    ros2::SimBridgeConfig topics;
    std::vector<std::string> overrides;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "ros2-sim", "Run the simulator as a ROS 2 robot (camera, odometry, /clock; cmd_vel in)");
  cmd->add_option("--task", o->task, "world")->check(CLI::IsMember({"nav"}))->capture_default_str();
  cmd->add_option("--ros-domain", o->domain, "ROS 2 domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd->add_option("--rate", o->rate_hz, "control rate: sim steps per second (real time)")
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
  cmd->add_option("--set", o->overrides,
                  "override a sim robot key: --set robot.max_steps=500 (repeatable)");
  cmd->callback([o] {
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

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
    for (;;) {
      if (o->episodes > 0 && bridge.wait_episodes(o->episodes, 0.1)) break;
      timespec poll{0, o->episodes > 0 ? 0 : 100000000};
      if (sigtimedwait(&stop_signals, nullptr, &poll) > 0) {
        log::info("ros2-sim: signal received, stopping");
        break;
      }
    }
    bridge.stop();
    const ros2::SimBridgeStats s = bridge.stats();
    pthread_sigmask(SIG_UNBLOCK, &stop_signals, nullptr);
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
