// ros2_bench: the ROS 2 bridge's transport on loopback, two processes (this binary re-executed), as
// deployed.
//   latency    — camera-to-command: process A publishes a sensor_msgs/Image, process B (the
//                "brain", no policy) answers each with a geometry_msgs/Twist; A measures image
//                sent → twist received (two DDS hops), p50/p99 over 1000 frames at 128×128.
//   throughput — A publishes Images as fast as it can for 3 s (sensor-data QoS: best effort,
//                keep last 5); B counts what arrives: frames/s and MB/s at 128×128 and 640×480.
//   tabletop   — `vla ros2-sim --task tabletop` in-process (SimBridge over the registry's
//                tabletop world, unpaced): the arm sweeps its pan joint while overhead + front
//                (128×128) are rendered and published every control step; a subscriber counts
//                frames/s, raw and as CompressedImage png.
// Usage: ros2_bench [--domain N] [--tabletop] (domains N .. N+4, default 150; --tabletop runs
// only the tabletop part). Figures go to docs/ros2.md.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "geometry_msgs/msg/TwistPubSubTypes.h"
#include "sensor_msgs/msg/CompressedImagePubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "trajectory_msgs/msg/JointTrajectoryPubSubTypes.h"
#include "vla/ros2/convert.h"
#include "vla/ros2/dds.h"
#include "vla/ros2/sim_bridge.h"
#include "vla/sim/registry.h"

using namespace vla;
using namespace vla::ros2;
using Clock = std::chrono::steady_clock;

namespace {

// Children are fresh processes (fork + exec of this binary): a forked copy of a process that
// already runs Fast-DDS inherits its singletons without their threads.
pid_t spawn_self(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>("ros2_bench"), const_cast<char*>("--role")};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  return pid;
}

double now_s() {
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

// B: answers each image with a twist carrying the image's sequence number (angular.x).
void brain(int domain, double seconds) {
  auto p = std::make_shared<Participant>(ParticipantOptions{domain, true, "brain"});
  Writer<geometry_msgs::msg::TwistPubSubType> cmd(p, "cmd_vel", default_qos());
  Reader<sensor_msgs::msg::ImagePubSubType> cam(p, "camera/image_raw", sensor_data_qos(),
                                                [&](const sensor_msgs::msg::Image& m) {
                                                  geometry_msgs::msg::Twist t = to_twist(0.1, 0.0);
                                                  t.angular().x(std::stod(m.header().frame_id()));
                                                  cmd.publish(t);
                                                });
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

void latency(int domain) {
  const pid_t child = spawn_self({"brain", std::to_string(domain)});
  auto p = std::make_shared<Participant>(ParticipantOptions{domain, true, "camera"});
  Writer<sensor_msgs::msg::ImagePubSubType> cam(p, "camera/image_raw", sensor_data_qos());
  std::atomic<long> got{-1};
  std::atomic<double> got_at{0};
  Reader<geometry_msgs::msg::TwistPubSubType> cmd(p, "cmd_vel", default_qos(),
                                                  [&](const geometry_msgs::msg::Twist& t) {
                                                    got_at = now_s();
                                                    got = static_cast<long>(t.angular().x());
                                                  });
  cam.wait_matched(1, std::chrono::seconds(20));
  cmd.wait_matched(1, std::chrono::seconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  Image frame(128, 128, 3);
  std::vector<double> ms;
  int lost = 0;
  for (long i = 0; i < 1100; ++i) {
    auto m = to_image_msg(frame, 0.0, std::to_string(i));
    const double t0 = now_s();
    cam.publish(m);
    while (got.load() != i && now_s() - t0 < 0.2) std::this_thread::yield();
    if (got.load() == i) {
      if (i >= 100) ms.push_back((got_at.load() - t0) * 1e3);  // first 100: warm-up
    } else {
      ++lost;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(child, SIGTERM);
  waitpid(child, nullptr, 0);
  std::sort(ms.begin(), ms.end());
  auto pct = [&](double q) { return ms[static_cast<std::size_t>(q * (ms.size() - 1))]; };
  std::printf(
      "latency 128x128 image -> twist (2 hops): p50 %.3f ms  p99 %.3f ms  max %.3f ms"
      "  (%zu frames, %d lost)\n",
      pct(0.5), pct(0.99), ms.back(), ms.size(), lost);
}

// The sink process: counts frames for 6 s (the sender matches, waits 0.5 s and sends for 3 s),
// then writes the count to `fd`.
void sink(int domain, int fd) {
  auto p = std::make_shared<Participant>(ParticipantOptions{domain, true, "sink"});
  std::atomic<long> n{0};
  Reader<sensor_msgs::msg::ImagePubSubType> cam(p, "camera/image_raw", sensor_data_qos(),
                                                [&](const auto&) { ++n; });
  std::this_thread::sleep_for(std::chrono::seconds(6));
  const long total = n.load();
  if (write(fd, &total, sizeof total) != sizeof total) _exit(1);
}

void throughput(int domain, int w, int h) {
  int fds[2];
  if (pipe(fds) != 0) return;
  const pid_t child = spawn_self({"sink", std::to_string(domain), std::to_string(fds[1])});
  close(fds[1]);
  auto p = std::make_shared<Participant>(ParticipantOptions{domain, true, "source"});
  Writer<sensor_msgs::msg::ImagePubSubType> cam(p, "camera/image_raw", sensor_data_qos());
  cam.wait_matched(1, std::chrono::seconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto m = to_image_msg(Image(w, h, 3), 0.0, "camera");
  long sent = 0;
  const double t0 = now_s();
  while (now_s() - t0 < 3.0) {
    cam.publish(m);
    ++sent;
  }
  long received = 0;
  if (read(fds[0], &received, sizeof received) != sizeof received) received = -1;
  waitpid(child, nullptr, 0);
  const double mb = static_cast<double>(m.data().size()) / 1e6;
  std::printf("throughput %dx%d: sent %.0f frames/s, received %.0f frames/s (%.0f MB/s)\n", w, h,
              sent / 3.0, received / 3.0, received / 3.0 * mb);
}

// Frames/s the tabletop bridge publishes with two 128×128 cameras while the arm moves.
void tabletop(int domain, const std::string& compressed) {
  SimBridgeConfig config;
  config.domain_id = domain;
  config.real_time_factor = 1000.0;  // as fast as the world steps
  config.camera_hz = 1000.0;         // every period's frames
  config.raw_images = compressed.empty();
  config.compressed = compressed;
  runtime::SimRobotConfig robot;
  robot.control_hz = 10.0;  // the world's own rate
  SimBridge bridge(config, sim::find_world("tabletop"), robot, 0, "pick_place");
  // The arm at rest after the reset: home joints and the open gripper, in the wire's units.
  const std::vector<double> rest = bridge.robot().status().state;
  auto p = std::make_shared<Participant>(ParticipantOptions{domain, true, "viewer"});
  std::atomic<long> frames{0};
  std::vector<std::unique_ptr<Reader<sensor_msgs::msg::ImagePubSubType>>> raw;
  std::vector<std::unique_ptr<Reader<sensor_msgs::msg::CompressedImagePubSubType>>> packed;
  for (const std::string topic : {"overhead/image_raw", "front/image_raw"}) {
    if (compressed.empty()) {
      raw.push_back(std::make_unique<Reader<sensor_msgs::msg::ImagePubSubType>>(
          p, topic, sensor_data_qos(), [&](const auto&) { ++frames; }));
    } else {
      packed.push_back(std::make_unique<Reader<sensor_msgs::msg::CompressedImagePubSubType>>(
          p, topic + "/compressed", sensor_data_qos(), [&](const auto&) { ++frames; }));
    }
  }
  Writer<trajectory_msgs::msg::JointTrajectoryPubSubType> arm(p, "joint_trajectory", default_qos());
  bridge.start();
  arm.wait_matched(1, std::chrono::seconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  trajectory_msgs::msg::JointTrajectory sweep;
  sweep.joint_names(bridge.joint_names());
  for (int k = 1; k <= 3000; ++k) {  // 300 s of sim time: longer than any run here
    trajectory_msgs::msg::JointTrajectoryPoint pt;
    std::vector<double> q(rest.begin(), rest.begin() + bridge.joint_names().size());
    q[0] = 0.5 * std::sin(0.05 * k);
    pt.positions(q);
    builtin_interfaces::msg::Duration d;
    d.sec(k / 10);
    d.nanosec(static_cast<std::uint32_t>((k % 10) * 100000000));
    pt.time_from_start(d);
    sweep.points().push_back(pt);
  }
  arm.publish(sweep);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const long f0 = frames.load();
  const auto s0 = bridge.stats().robot.steps;
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const long f1 = frames.load();
  const auto s1 = bridge.stats().robot.steps;
  bridge.stop();
  std::printf("tabletop 2 cameras 128x128 %s: %.1f control steps/s, received %.1f frames/s\n",
              compressed.empty() ? "raw rgb8" : ("compressed " + compressed).c_str(),
              (s1 - s0) / 3.0, (f1 - f0) / 3.0);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 4 && std::strcmp(argv[1], "--role") == 0) {
    if (std::strcmp(argv[2], "brain") == 0) brain(std::atoi(argv[3]), 20.0);
    if (std::strcmp(argv[2], "sink") == 0 && argc == 5)
      sink(std::atoi(argv[3]), std::atoi(argv[4]));
    return 0;
  }
  int domain = 150;
  bool only_tabletop = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--domain") == 0 && i + 1 < argc) domain = std::atoi(argv[++i]);
    if (std::strcmp(argv[i], "--tabletop") == 0) only_tabletop = true;
  }
  if (!only_tabletop) {
    latency(domain);
    throughput(domain + 1, 128, 128);
    throughput(domain + 2, 640, 480);
  }
  tabletop(domain + 3, "");
  tabletop(domain + 4, "png");
  return 0;
}
