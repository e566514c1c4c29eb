// Two processes over DDS, as deployed: `vla ros2-sim --task nav` (the robot) and
// `vla serve --robot ros2` with the trained policy models/nav_demo (the brain). The test sends
// the instruction over the ROS 2 instruction topic, waits for the episode to end (success or
// the step budget), and checks that the commands serve logged are the ones the simulator
// received over the wire. And `vla ros2-sim --task tabletop` driven from this process by the
// scripted expert's JointTrajectory: a malformed one is refused and logged, the valid one
// finishes the episode, the process exits with its summary. And the test-only probe world
// through the same `vla ros2-sim --task probe`: a JointTrajectory to the goal mark its episode
// status reports ends the episode with success.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "joint_test_util.h"
#include "ros2_test_util.h"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "tests/support/temp_dir.h"
#include "trajectory_msgs/msg/JointTrajectoryPubSubTypes.h"
#include "vla/data/episode_dataset.h"
#include "vla/ros2/dds.h"
#include "vla/sim/registry.h"

namespace vla::ros2 {
namespace {

namespace fs = std::filesystem;

// `command` through /bin/sh, output to `log`; returns the pid.
pid_t spawn(const std::string& command, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string line = "exec " + command + " >" + log.string() + " 2>&1";
    execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Exit status, or -1 if it is still running after `timeout_s` (then it is killed).
int wait_exit(pid_t pid, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > end) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Ros2TwoProcess, SimAndServeCompleteANavEpisodeOverDds) {
  const fs::path dir = vla::testing::fresh_dir("two_process");
  const int domain = testing::claim_domain();
  const std::string vla = VLA_BINARY;
  const std::string common =
      " --ros-domain " + std::to_string(domain) + " --seed 3 --target medkit";
  const pid_t sim = spawn(vla + " ros2-sim --task nav --episodes 1 --set robot.max_steps=300" +
                              " --command-log " + (dir / "sim_commands.jsonl").string() + common,
                          dir / "sim.out");
  const pid_t serve = spawn(vla + " serve --robot ros2 --port 0 --checkpoint " + VLA_NAV_DEMO +
                                " --episode-log " + (dir / "episodes").string() + common,
                            dir / "serve.out");

  // The instruction goes over ROS 2, once serve's robot has subscribed (torch and the policy
  // load first).
  auto node = std::make_shared<Participant>(ParticipantOptions{domain, true, "operator"});
  Writer<std_msgs::msg::StringPubSubType> instruction(node, "vla/instruction", default_qos());
  const bool matched = instruction.wait_matched(1, std::chrono::seconds(60));
  if (matched) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // its session is up
    std_msgs::msg::String text;
    text.data("find the medical kit");
    instruction.publish(text);
  }
  const int sim_exit = matched ? wait_exit(sim, 60.0) : wait_exit(sim, 0.0);
  kill(serve, SIGTERM);
  const int serve_exit = wait_exit(serve, 30.0);
  ASSERT_TRUE(matched) << "serve never subscribed to rt/vla/instruction\n"
                       << read_text(dir / "serve.out");
  ASSERT_EQ(sim_exit, 0) << read_text(dir / "sim.out");
  EXPECT_EQ(serve_exit, 0) << read_text(dir / "serve.out");

  // The sim's summary: the episode ended, driven by cmd_vel from the other process.
  const std::string sim_out = read_text(dir / "sim.out");
  const auto summary = nlohmann::json::parse(sim_out.substr(sim_out.rfind('{')));
  EXPECT_EQ(summary["episodes_done"], 1) << sim_out;
  EXPECT_GT(summary["cmd_vel"].get<int>(), 50) << sim_out;

  // Every twist the sim received, exactly as it came off the wire.
  std::set<std::pair<double, double>> received;
  std::ifstream log(dir / "sim_commands.jsonl");
  for (std::string line; std::getline(log, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] == "cmd_vel") received.emplace(j["v"].get<double>(), j["omega"].get<double>());
  }
  ASSERT_GT(received.size(), 10u);

  // serve's episode log: the actions it sent, which the sim must have received.
  data::EpisodeReader reader(dir / "episodes");
  ASSERT_GE(reader.size(), 1);
  const data::Episode episode = reader.read(0);
  EXPECT_EQ(episode.instruction, "find the medical kit");
  int moving = 0, found = 0;
  for (const auto& a : episode.actions) {
    if (a.size() != 2 || (a[0] == 0.0 && a[1] == 0.0)) continue;
    ++moving;
    if (received.count({a[0], a[1]}) > 0) ++found;
  }
  ASSERT_GT(moving, 5) << "the policy never moved the robot";
  // A logged action reaches the sim unless the robot's stale check replaced it by a stop.
  EXPECT_GE(found, moving * 9 / 10) << found << " of " << moving;
}

TEST(Ros2TwoProcess, TabletopSimRunsTheExpertTrajectoryFromAnotherProcess) {
  const fs::path dir = vla::testing::fresh_dir("two_process_tabletop");
  const testing::ExpertPlan plan =
      testing::plan_expert(sim::find_world("tabletop"), 2, "pick_place");
  ASSERT_TRUE(plan.success);
  const int domain = testing::claim_domain();
  const pid_t sim = spawn(std::string(VLA_BINARY) +
                              " ros2-sim --task tabletop --target pick_place --seed 2 --episodes 1"
                              " --speed 50 --width 32 --height 32 --compressed png --ros-domain " +
                              std::to_string(domain),
                          dir / "sim.out");
  auto node = std::make_shared<Participant>(ParticipantOptions{domain, true, "arm_client"});
  Writer<trajectory_msgs::msg::JointTrajectoryPubSubType> arm(node, "joint_trajectory",
                                                              default_qos());
  const bool matched = arm.wait_matched(1, std::chrono::seconds(60));
  if (matched) {
    trajectory_msgs::msg::JointTrajectory bad = testing::expert_trajectory(plan, false);
    bad.joint_names()[0] = "hip";
    arm.publish(bad);
    arm.publish(testing::expert_trajectory(plan, false));
  }
  const int sim_exit = wait_exit(sim, matched ? 60.0 : 0.0);
  const std::string out = read_text(dir / "sim.out");
  ASSERT_TRUE(matched) << out;
  ASSERT_EQ(sim_exit, 0) << out;
  const auto summary = nlohmann::json::parse(out.substr(out.rfind('{')));
  EXPECT_EQ(summary["episodes_done"], 1) << out;
  EXPECT_TRUE(summary["success"].get<bool>()) << out;
  EXPECT_EQ(summary["trajectories"], 1) << out;
  EXPECT_EQ(summary["trajectories_rejected"], 1) << out;
  EXPECT_NE(out.find("unknown joint 'hip'"), std::string::npos) << out;
}

TEST(Ros2TwoProcess, ProbeWorldRunsThroughTheSameBridge) {
  const auto names = sim::world_names();
  if (std::find(names.begin(), names.end(), "probe") == names.end()) {
    GTEST_SKIP() << "built without the test worlds (VLA_TEST_WORLDS)";
  }
  const fs::path dir = vla::testing::fresh_dir("two_process_probe");
  const int domain = testing::claim_domain();
  const pid_t sim = spawn(std::string(VLA_BINARY) +
                              " ros2-sim --task probe --target right --seed 5 --episodes 1"
                              " --speed 20 --width 16 --height 16 --ros-domain " +
                              std::to_string(domain),
                          dir / "sim.out");
  auto node = std::make_shared<Participant>(ParticipantOptions{domain, true, "probe_client"});
  std::mutex mutex;
  sensor_msgs::msg::JointState joints;
  nlohmann::json status;
  Reader<sensor_msgs::msg::JointStatePubSubType> joint_reader(
      node, "joint_states", sensor_data_qos(), [&](const sensor_msgs::msg::JointState& m) {
        std::lock_guard lock(mutex);
        joints = m;
      });
  Reader<std_msgs::msg::StringPubSubType> episode_reader(node, "vla/episode", default_qos(),
                                                         [&](const std_msgs::msg::String& m) {
                                                           std::lock_guard lock(mutex);
                                                           status = nlohmann::json::parse(m.data());
                                                         });
  Writer<trajectory_msgs::msg::JointTrajectoryPubSubType> trajectory(node, "joint_trajectory",
                                                                     default_qos());
  const bool matched = trajectory.wait_matched(1, std::chrono::seconds(60)) &&
                       testing::eventually(
                           [&] {
                             std::lock_guard lock(mutex);
                             return !joints.name().empty() && status.contains("scene");
                           },
                           30.0);
  std::vector<std::string> joint_names;
  std::vector<double> goal;
  if (matched) {
    std::lock_guard lock(mutex);
    joint_names = joints.name();
    // The goal mark, from the scene data the world's episode status carries.
    for (const auto& o : status["scene"]["objects"]) {
      if (o.value("goal", false)) goal = {o["x"].get<double>(), o["y"].get<double>()};
    }
  }
  if (goal.size() == 2 && joint_names.size() == 2) {
    trajectory_msgs::msg::JointTrajectory msg;
    msg.joint_names(joint_names);
    msg.points().push_back(testing::trajectory_point(goal, 3.0));
    trajectory.publish(msg);
  }
  const int sim_exit = wait_exit(sim, matched ? 60.0 : 0.0);
  const std::string out = read_text(dir / "sim.out");
  ASSERT_TRUE(matched) << out;
  EXPECT_EQ(joint_names, (std::vector<std::string>{"x", "y"}));
  ASSERT_EQ(goal.size(), 2u) << status.dump();
  ASSERT_EQ(sim_exit, 0) << out;
  const auto summary = nlohmann::json::parse(out.substr(out.rfind('{')));
  EXPECT_EQ(summary["world"], "probe") << out;
  EXPECT_EQ(summary["episodes_done"], 1) << out;
  EXPECT_TRUE(summary["success"].get<bool>()) << out;
  EXPECT_EQ(summary["trajectories"], 1) << out;
  EXPECT_GT(summary["images"].get<int>(), 0) << out;  // its one camera on camera/image_raw
}

}  // namespace
}  // namespace vla::ros2
