// Ros2Robot against a robot played by the test over DDS, on an injected clock: the test
// publishes /clock, odometry and camera frames with the stamps it chooses, so staleness is
// checked exactly (no wall-clock timing). Also: malformed images are dropped and counted, a
// 10,000-message burst leaves memory bounded, instructions reach the handler.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <mutex>

#include "geometry_msgs/msg/TwistPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "ros2_test_util.h"
#include "rosgraph_msgs/msg/ClockPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "vla/core/error.h"
#include "vla/ros2/convert.h"
#include "vla/ros2/dds.h"
#include "vla/ros2/ros2_robot.h"

namespace vla::ros2 {
namespace {

using testing::eventually;

// The robot side of the wire, driven step by step by the test.
struct FakeBase {
  explicit FakeBase(int domain)
      : node(std::make_shared<Participant>(ParticipantOptions{domain, true, "fake_base"})),
        image(node, "camera/image_raw", sensor_data_qos()),
        odom(node, "odom", sensor_data_qos()),
        clock(node, "clock", QosProfile{false, 1, false, "clock"}),
        instruction(node, "vla/instruction", default_qos()),
        cmd_vel(node, "cmd_vel", default_qos(), [this](const geometry_msgs::msg::Twist& t) {
          std::lock_guard lock(mutex);
          last_v = t.linear().x();
          last_omega = t.angular().z();
          ++twists;
          twist_arrived.notify_all();
        }) {}

  void publish_clock(double t) {
    rosgraph_msgs::msg::Clock c;
    c.clock(to_time_msg(t));
    clock.publish(c);
  }
  void publish_odom(double t, double x = 0.0) {
    odom.publish(to_odometry(PlanarState{x, 0, 0, 0, 0}, t, "odom", "base_link"));
  }
  void publish_image(double t, int size = 16) {
    image.publish(to_image_msg(Image(size, size, 3), t, "camera"));
  }
  int twist_count() {
    std::lock_guard lock(mutex);
    return twists;
  }
  // Waits for the n-th twist to arrive (woken by the reader callback, not by polling); the
  // timeout only bounds a failing test.
  bool wait_twists(int n, std::chrono::seconds timeout = std::chrono::seconds(30)) {
    std::unique_lock lock(mutex);
    return twist_arrived.wait_for(lock, timeout, [&] { return twists >= n; });
  }
  double v() {
    std::lock_guard lock(mutex);
    return last_v;
  }

  std::shared_ptr<Participant> node;
  Writer<sensor_msgs::msg::ImagePubSubType> image;
  Writer<nav_msgs::msg::OdometryPubSubType> odom;
  Writer<rosgraph_msgs::msg::ClockPubSubType> clock;
  Writer<std_msgs::msg::StringPubSubType> instruction;
  std::mutex mutex;
  double last_v = -1, last_omega = -1;
  int twists = 0;
  std::condition_variable twist_arrived;
  Reader<geometry_msgs::msg::TwistPubSubType> cmd_vel;
};

Ros2RobotConfig test_config(int domain) {
  Ros2RobotConfig c;
  c.domain_id = domain;
  c.stale_timeout_s = 0.5;
  c.control_hz = 50;
  c.episode_topic = "";
  c.command_topic = "";
  c.reset_topic = "";
  return c;
}

// Every writer on either side has matched its reader: matching is per side, so the base's
// cmd_vel reader seeing the robot is not enough (the robot's writer may not see the reader yet,
// and a twist it writes then is lost: the cause of a flaky NothingReceivedYet... under load).
void wait_connected(Ros2Robot& robot, FakeBase& base) {
  ASSERT_TRUE(base.image.wait_matched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(base.odom.wait_matched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(base.clock.wait_matched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(base.cmd_vel.wait_matched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(robot.wait_for_subscribers(std::chrono::seconds(10)));
}

TEST(Ros2Robot, ConfigIsValidated) {
  Ros2RobotConfig c;
  c.image_topic = "bad topic";
  EXPECT_THROW(c.validate(), Error);
  c = Ros2RobotConfig{};
  c.mode = "legs";
  EXPECT_THROW(c.validate(), Error);
  c = Ros2RobotConfig{};
  c.mode = "trajectory";
  EXPECT_THROW(c.validate(), Error);  // no joints named
  c.joint_names = {"a", "b"};
  c.validate();
  c.stale_timeout_s = 0;
  EXPECT_THROW(c.validate(), Error);
}

TEST(Ros2Robot, StaleCameraStopsTheRobotWithinTPlusOnePeriod) {
  const int domain = testing::claim_domain();
  Ros2Robot robot(test_config(domain));
  FakeBase base(domain);
  wait_connected(robot, base);
  const double period = robot.control_period_s();
  const double camera_dies_at = 1.0;
  double stopped_at = -1;
  for (int k = 0; k < 150 && stopped_at < 0; ++k) {
    const double t = k * period;
    // Publish until the robot has seen this step's messages (best effort may drop one).
    ASSERT_TRUE(eventually(
        [&] {
          base.publish_clock(t);
          base.publish_odom(t);
          if (t <= camera_dies_at + 1e-9) base.publish_image(t);
          return std::abs(robot.robot_time_s() - t) < 1e-6 &&
                 std::abs(robot.status().time_s - t) < 1e-6 &&
                 (t > camera_dies_at + 1e-9 || std::abs(robot.observe().time_s - t) < 1e-6);
        },
        5.0))
        << "step " << k;
    const int before = base.twist_count();
    robot.apply({0.3, 0.0});
    ASSERT_TRUE(base.wait_twists(before + 1));
    EXPECT_EQ(base.twist_count(), before + 1);
    if (base.v() == 0.0) {
      stopped_at = t;
    } else {
      EXPECT_DOUBLE_EQ(base.v(), 0.3);
    }
  }
  ASSERT_GT(stopped_at, 0) << "the robot never stopped";
  EXPECT_GT(stopped_at, camera_dies_at + 0.5 - period - 1e-9);
  EXPECT_LE(stopped_at, camera_dies_at + 0.5 + period + 1e-9);
  EXPECT_GT(robot.stats().stale_stops, 0);
  EXPECT_NE(robot.stats().stale_reason.find("camera frame"), std::string::npos)
      << robot.stats().stale_reason;
}

TEST(Ros2Robot, NothingReceivedYetMeansStopAndObserveThrows) {
  const int domain = testing::claim_domain();
  Ros2Robot robot(test_config(domain));
  FakeBase base(domain);
  wait_connected(robot, base);
  EXPECT_THROW(robot.observe(), Error);
  robot.apply({0.3, 0.1});
  ASSERT_TRUE(base.wait_twists(1));
  EXPECT_EQ(base.twist_count(), 1);
  EXPECT_EQ(base.v(), 0.0);
  EXPECT_THROW(robot.apply({0.3}), Error);
  EXPECT_THROW(robot.apply({NAN, 0.0}), Error);
}

TEST(Ros2Robot, MalformedImageIsRejectedAndCounted) {
  const int domain = testing::claim_domain();
  Ros2Robot robot(test_config(domain));
  FakeBase base(domain);
  wait_connected(robot, base);
  auto bad = to_image_msg(Image(8, 8, 3), 0.0, "camera");
  bad.data().resize(10);  // height × step = 192
  ASSERT_TRUE(eventually([&] {
    base.image.publish(bad);
    return robot.stats().images_rejected > 0;
  }));
  EXPECT_NE(robot.stats().last_rejection.find("height × step"), std::string::npos)
      << robot.stats().last_rejection;
  EXPECT_EQ(robot.stats().images, 0);
  EXPECT_THROW(robot.observe(), Error);  // nothing accepted
  // A good frame afterwards is taken as usual.
  ASSERT_TRUE(eventually([&] {
    base.publish_image(0.0, 8);
    base.publish_odom(0.0);
    return robot.stats().images > 0 && robot.stats().states > 0;
  }));
  EXPECT_EQ(robot.observe().images.at("front").width, 8);
}

TEST(Ros2Robot, BurstOfTenThousandImagesKeepsMemoryBounded) {
  const int domain = testing::claim_domain();
  Ros2Robot robot(test_config(domain));
  FakeBase base(domain);
  wait_connected(robot, base);
  // Warm up: buffers and pools reach their working size first.
  for (int i = 0; i < 200; ++i) base.publish_image(0.0, 64);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const long before = testing::resident_bytes();
  // 10,000 × 12 KiB = 120 MiB if anything kept them all.
  for (int i = 0; i < 10000; ++i) base.publish_image(i * 1e-3, 64);
  ASSERT_TRUE(eventually([&] {
    base.publish_odom(20.0);
    base.publish_image(20.0, 64);
    return robot.stats().states > 0 && std::abs(robot.observe().time_s - 20.0) < 1e-9;
  }));
  const long growth = testing::resident_bytes() - before;
  EXPECT_LT(growth, 40L << 20) << "resident memory grew by " << growth << " bytes";
  EXPECT_GT(robot.stats().images, 100);
  EXPECT_LE(robot.stats().images, 10202);
}

TEST(Ros2Robot, InstructionsReachTheHandler) {
  const int domain = testing::claim_domain();
  Ros2Robot robot(test_config(domain));
  std::mutex mutex;
  std::string got;
  robot.set_instruction_handler([&](const std::string& s) {
    std::lock_guard lock(mutex);
    got = s;
  });
  FakeBase base(domain);
  ASSERT_TRUE(base.instruction.wait_matched(1, std::chrono::seconds(10)));
  std_msgs::msg::String m;
  m.data("find the medical kit");
  base.instruction.publish(m);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(mutex);
    return !got.empty();
  }));
  EXPECT_EQ(got, "find the medical kit");
}

}  // namespace
}  // namespace vla::ros2
