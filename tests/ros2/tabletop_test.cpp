// The tabletop arm as a ROS 2 robot (SimBridge over the registry's tabletop world, what
// `vla ros2-sim --task tabletop` runs) driven over DDS in one process: the scripted expert's joint
// targets, sent as one JointTrajectory, finish the episode with the sim's success detector;
// malformed trajectories are refused and logged while the sim keeps running; joint_states carries
// the literal ROS 2 type name and the joint names; CompressedImage (png) crosses the wire with
// exact pixels and Ros2Robot decodes it.
#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>

#include "joint_test_util.h"
#include "ros2_test_util.h"
#include "sensor_msgs/msg/CompressedImagePubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "trajectory_msgs/msg/JointTrajectoryPubSubTypes.h"
#include "vla/ros2/convert.h"
#include "vla/ros2/dds.h"
#include "vla/ros2/ros2_robot.h"
#include "vla/ros2/sim_bridge.h"
#include "vla/sim/registry.h"

namespace vla::ros2 {
namespace {

using testing::eventually;
using Trajectory = trajectory_msgs::msg::JointTrajectory;

// A ROS 2 client of the arm: the newest joint state and episode status, a trajectory writer.
struct ArmClient {
  explicit ArmClient(int domain)
      : node(std::make_shared<Participant>(ParticipantOptions{domain, true, "arm_client"})),
        trajectory(node, "joint_trajectory", default_qos()),
        joints(
            node, "joint_states", sensor_data_qos(),
            [this](const sensor_msgs::msg::JointState& m) {
              std::lock_guard lock(mutex);
              joint_state = m;
              ++joint_states;
            },
            "sensor_msgs::msg::dds_::JointState_"),  // the literal ROS 2 name, not the generated
        episode(node, "vla/episode", default_qos(), [this](const std_msgs::msg::String& m) {
          std::lock_guard lock(mutex);
          status = nlohmann::json::parse(m.data());
        }) {}

  bool connected() {
    return trajectory.wait_matched(1, std::chrono::seconds(20)) &&
           eventually([&] { return count() > 0; }, 20.0);
  }
  int count() {
    std::lock_guard lock(mutex);
    return joint_states;
  }
  sensor_msgs::msg::JointState newest() {
    std::lock_guard lock(mutex);
    return joint_state;
  }
  nlohmann::json newest_status() {
    std::lock_guard lock(mutex);
    return status;
  }

  std::shared_ptr<Participant> node;
  std::mutex mutex;
  sensor_msgs::msg::JointState joint_state;
  int joint_states = 0;
  nlohmann::json status = nlohmann::json::object();
  Writer<trajectory_msgs::msg::JointTrajectoryPubSubType> trajectory;
  Reader<sensor_msgs::msg::JointStatePubSubType> joints;
  Reader<std_msgs::msg::StringPubSubType> episode;
};

using testing::trajectory_point;

const sim::World& tabletop() {
  return sim::find_world("tabletop");
}

// The arm at the world's own control rate (the expert plans at it), 128×128 cameras.
runtime::SimRobotConfig arm_robot() {
  runtime::SimRobotConfig c;
  c.control_hz = 10.0;
  return c;
}

// `cameras` false: no camera topics (the tests of joints and trajectories need none).
SimBridgeConfig bridge_config(int domain, bool cameras) {
  SimBridgeConfig c;
  c.domain_id = domain;
  c.real_time_factor = 50.0;  // the test needs no real-time pacing
  c.camera_hz = 50.0;
  c.cameras = cameras;
  return c;
}

// The gripper's fully open gap on the wire (metres): the position whose action is s = 1.
double open_gap() {
  const std::vector<std::string> joints = tabletop().joint_names();
  return 1.0 / tabletop()
                   .joint_action(std::vector<double>(joints.size(), 1.0),
                                 std::vector<double>(joints.size(), 0.0))
                   .back();
}

TEST(Ros2Tabletop, ExpertTrajectoryOverDdsFinishesTheEpisode) {
  constexpr std::uint64_t kSeed = 2;
  // The expert's joint targets, planned in a private copy of the same episode.
  const testing::ExpertPlan plan = testing::plan_expert(tabletop(), kSeed, "pick_place");
  ASSERT_TRUE(plan.success) << "the expert itself fails on seed " << kSeed;

  const int domain = testing::claim_domain();
  SimBridge bridge(bridge_config(domain, false), tabletop(), arm_robot(), kSeed, "pick_place");
  ArmClient client(domain);
  bridge.start();
  ASSERT_TRUE(client.connected());

  // One trajectory with every target, the joints listed back to front.
  const Trajectory msg = testing::expert_trajectory(plan, /*reversed=*/true);
  ASSERT_TRUE(client.trajectory.publish(msg));
  ASSERT_TRUE(bridge.wait_episodes(1, 60.0)) << "steps " << bridge.stats().robot.steps;
  EXPECT_TRUE(bridge.stats().last_success);
  EXPECT_EQ(bridge.stats().last_steps, static_cast<int>(plan.targets.size()));
  // The client sees the end over DDS, and the joints it reads have followed the targets.
  ASSERT_TRUE(eventually([&] { return client.newest_status().value("done", false); }, 10.0));
  EXPECT_TRUE(client.newest_status().value("success", false));
  ASSERT_TRUE(eventually(
      [&] {
        const auto js = client.newest();
        return std::abs(to_seconds(js.header().stamp()) - plan.end_time_s) < 1e-6;
      },
      10.0));
  const auto js = client.newest();
  ASSERT_EQ(js.position().size(), 7u);
  for (std::size_t j = 0; j + 1 < js.position().size(); ++j) {  // the arm's, not the gripper
    EXPECT_NEAR(js.position()[j], plan.end_state[j], 1e-3) << js.name()[j];
  }
}

// Captures the log lines written while it lives (declared before the bridge, so it outlives the
// threads that log).
struct LogCapture {
  LogCapture() { spdlog::default_logger()->sinks().push_back(sink); }
  ~LogCapture() { spdlog::default_logger()->sinks().pop_back(); }
  std::string text() const {
    std::string all;
    for (const auto& line : sink->last_formatted()) all += line;
    return all;
  }
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink =
      std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(64);
};

TEST(Ros2Tabletop, MalformedTrajectoriesAreRejectedAndLoggedWhileTheSimRuns) {
  LogCapture log;
  const int domain = testing::claim_domain();
  SimBridge bridge(bridge_config(domain, false), tabletop(), arm_robot(), 0, "pick_place");
  ArmClient client(domain);
  bridge.start();
  ASSERT_TRUE(client.connected());
  const std::vector<std::string> names = bridge.joint_names();
  const std::vector<double> home = client.newest().position();
  ASSERT_EQ(home.size(), names.size());

  Trajectory wrong_name;
  std::vector<std::string> bad_names = names;
  bad_names[2] = "knee";
  wrong_name.joint_names(bad_names);
  wrong_name.points().push_back(trajectory_point(home, 0.5));
  Trajectory nan;
  nan.joint_names(names);
  std::vector<double> q = home;
  q[1] = std::numeric_limits<double>::quiet_NaN();
  nan.points().push_back(trajectory_point(q, 0.5));
  Trajectory short_point;
  short_point.joint_names(names);
  short_point.points().push_back(trajectory_point({0.0, 0.1}, 0.5));
  for (const Trajectory* t : {&wrong_name, &nan, &short_point}) {
    ASSERT_TRUE(client.trajectory.publish(*t));
  }
  ASSERT_TRUE(eventually([&] { return bridge.stats().trajectories_rejected == 3; }, 10.0))
      << bridge.stats().trajectories_rejected;
  EXPECT_NE(bridge.stats().last_rejection.find("positions for 7 joints"), std::string::npos)
      << bridge.stats().last_rejection;
  EXPECT_EQ(bridge.stats().robot.steps, 0);  // nothing moved the arm
  const std::string logged = log.text();
  EXPECT_NE(logged.find("unknown joint 'knee'"), std::string::npos) << logged;
  EXPECT_NE(logged.find("position of 'shoulder_lift' is not finite"), std::string::npos);

  // Still running: a valid trajectory (pan by 0.3 rad over 1 s) moves the arm.
  Trajectory pan;
  pan.joint_names(names);
  q = home;
  q[0] += 0.3;
  pan.points().push_back(trajectory_point(q, 1.0));
  ASSERT_TRUE(client.trajectory.publish(pan));
  ASSERT_TRUE(
      eventually([&] { return std::abs(client.newest().position()[0] - q[0]) < 0.02; }, 20.0))
      << client.newest().position()[0];
  EXPECT_EQ(bridge.stats().trajectories, 1);
  EXPECT_GT(bridge.stats().robot.steps, 0);
}

TEST(Ros2Tabletop, JointStatesCarryTheRos2TypeAndJointNames) {
  const int domain = testing::claim_domain();
  SimBridge bridge(bridge_config(domain, false), tabletop(), arm_robot(), 1, "pick_place");
  ArmClient client(domain);  // its joint_states reader names the literal ROS 2 type
  bridge.start();
  ASSERT_TRUE(client.connected());
  const auto js = client.newest();
  const std::vector<std::string> expected = {"shoulder_pan", "shoulder_lift", "elbow",
                                             "forearm_roll", "wrist_pitch",   "tool_roll",
                                             "gripper"};
  EXPECT_EQ(js.name(), expected);
  ASSERT_EQ(js.position().size(), expected.size());
  ASSERT_EQ(js.velocity().size(), expected.size());
  for (double v : js.velocity()) EXPECT_EQ(v, 0.0);  // idle: the world is not stepped
  // The gripper starts open: a gap close to the fully open one, in metres.
  EXPECT_NEAR(js.position().back(), open_gap(), 0.01);
}

TEST(Ros2Tabletop, CompressedPngCrossesWithExactPixelsAndRos2RobotDecodesIt) {
  const int domain = testing::claim_domain();
  SimBridgeConfig config = bridge_config(domain, true);
  config.compressed = "png";
  SimBridge bridge(config, tabletop(), arm_robot(), 4, "pick_place");
  auto node = std::make_shared<Participant>(ParticipantOptions{domain, true, "viewer"});
  std::mutex mutex;
  std::optional<Image> raw, decoded;
  std::string format;
  Reader<sensor_msgs::msg::ImagePubSubType> raw_reader(node, "front/image_raw", sensor_data_qos(),
                                                       [&](const sensor_msgs::msg::Image& m) {
                                                         auto d = from_image_msg(m);
                                                         std::lock_guard lock(mutex);
                                                         raw = d.image;
                                                       });
  Reader<sensor_msgs::msg::CompressedImagePubSubType> compressed_reader(
      node, "front/image_raw/compressed", sensor_data_qos(),
      [&](const sensor_msgs::msg::CompressedImage& m) {
        auto d = from_compressed_msg(m);
        std::lock_guard lock(mutex);
        decoded = d.image;
        format = m.format();
      });
  // libvla's own client: an arm robot whose only camera is the compressed topic.
  Ros2RobotConfig rc;
  rc.domain_id = domain;
  rc.mode = "trajectory";
  rc.joint_names = tabletop().joint_names();
  rc.camera_name = "front";
  rc.image_topic = "unused/image_raw";
  rc.compressed_image_topic = "front/image_raw/compressed";
  rc.command_topic = "";
  Ros2Robot robot(rc);
  bridge.start();
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard lock(mutex);
        return raw && decoded;
      },
      20.0));
  ASSERT_TRUE(
      eventually([&] { return robot.stats().images > 0 && robot.stats().states > 0; }, 20.0));
  std::lock_guard lock(mutex);
  EXPECT_EQ(format, "png");
  ASSERT_EQ(raw->width, 128);
  ASSERT_EQ(raw->height, 128);
  // The arm is idle, so every frame is the same picture: the png one must equal it exactly.
  EXPECT_EQ(decoded->pixels, raw->pixels);
  const Observation obs = robot.observe();
  EXPECT_EQ(obs.images.at("front").pixels, raw->pixels);
  EXPECT_EQ(obs.state.size(), 7u);
  EXPECT_EQ(robot.stats().images_rejected, 0);
}

}  // namespace
}  // namespace vla::ros2
