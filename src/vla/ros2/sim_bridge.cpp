#include "vla/ros2/sim_bridge.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "geometry_msgs/msg/TwistPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "rosgraph_msgs/msg/ClockPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/ros2/convert.h"
#include "vla/ros2/dds.h"

namespace vla::ros2 {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kStatusInterval_s = 0.5;

std_msgs::msg::String string_msg(const std::string& text) {
  std_msgs::msg::String m;
  m.data(text);
  return m;
}

nlohmann::json to_json(const runtime::CommandOutcome& o) {
  return {{"executed", o.executed},           {"completed", o.completed},  {"aborted", o.aborted},
          {"collision", o.collision},         {"timed_out", o.timed_out},  {"reason", o.reason},
          {"control_steps", o.control_steps}, {"duration_s", o.duration_s}};
}

}  // namespace

void SimBridgeConfig::validate() const {
  if (domain_id < 0 || domain_id > 232) throw_bad_config("ros2-sim domain id must be in [0, 232]");
  if (!(camera_hz > 0)) throw_bad_config("ros2-sim camera rate must be > 0");
  if (!(cmd_timeout_s > 0)) throw_bad_config("ros2-sim cmd_vel timeout must be > 0");
  for (const auto* t : {&image_topic, &odom_topic, &clock_topic, &cmd_vel_topic, &command_topic,
                        &command_result_topic, &episode_topic, &reset_topic}) {
    try {
      dds_topic_name(*t);
    } catch (const Error& e) {
      throw_bad_config(std::string("ros2-sim topic: ") + e.what());
    }
  }
}

struct SimBridge::Impl {
  Impl(SimBridgeConfig c, runtime::SimRobotConfig robot_config, std::uint64_t seed,
       const std::string& target)
      : cfg(std::move(c)), robot(std::move(robot_config), seed, target) {}

  SimBridgeConfig cfg;
  runtime::SimRobot robot;
  std::shared_ptr<Participant> participant;
  std::unique_ptr<Writer<sensor_msgs::msg::ImagePubSubType>> image_writer;
  std::unique_ptr<Writer<nav_msgs::msg::OdometryPubSubType>> odom_writer;
  std::unique_ptr<Writer<rosgraph_msgs::msg::ClockPubSubType>> clock_writer;
  std::unique_ptr<Writer<std_msgs::msg::StringPubSubType>> episode_writer, result_writer;
  std::unique_ptr<Reader<geometry_msgs::msg::TwistPubSubType>> cmd_vel_reader;
  std::unique_ptr<Reader<std_msgs::msg::StringPubSubType>> command_reader, reset_reader;

  mutable std::mutex mutex;  // inputs and stats
  mutable std::condition_variable cv;
  bool have_twist = false;
  double twist_v = 0, twist_omega = 0, twist_time = 0;
  std::optional<std::string> pending_command;
  std::optional<std::pair<std::uint64_t, std::string>> pending_reset;
  std::atomic<bool> abort_command{false};
  std::atomic<bool> camera_enabled{true};
  std::atomic<bool> stop_requested{false};
  SimBridgeStats stats;
  std::ofstream log;  // loop thread (and DDS callbacks) under log_mutex
  std::mutex log_mutex;
  std::thread thread;

  // Loop thread only.
  std::int64_t episode = 1;
  bool reported_done = false;
  Clock::time_point next_tick, next_frame, next_status;

  void write_log(const nlohmann::json& line) {
    if (cfg.command_log.empty()) return;
    std::lock_guard lock(log_mutex);
    log << line.dump() << '\n';
    log.flush();
  }

  void on_cmd_vel(const geometry_msgs::msg::Twist& t) {
    const double v = t.linear().x();
    const double w = t.angular().z();
    if (!std::isfinite(v) || !std::isfinite(w)) {
      log::warn("ros2-sim: dropped a non-finite cmd_vel");
      return;
    }
    const double now = robot.status().time_s;
    {
      std::lock_guard lock(mutex);
      have_twist = true;
      twist_v = v;
      twist_omega = w;
      twist_time = now;
      ++stats.cmd_vel;
    }
    write_log({{"t", now}, {"type", "cmd_vel"}, {"v", v}, {"omega", w}});
  }

  void on_command(const std_msgs::msg::String& m) {
    if (m.data().empty()) {
      abort_command = true;
      return;
    }
    std::lock_guard lock(mutex);
    if (pending_command) log::warn("ros2-sim: JSON command replaced before it ran");
    pending_command = m.data();
  }

  void on_reset(const std_msgs::msg::String& m) {
    auto j = nlohmann::json::parse(m.data(), nullptr, false);
    if (!j.is_object()) {
      log::warn("ros2-sim: reset request is not JSON: {}", m.data());
      return;
    }
    std::lock_guard lock(mutex);
    pending_reset.emplace(j.value("seed", std::uint64_t{0}), j.value("target", std::string()));
  }

  void publish_status(const runtime::RobotStatus& st) {
    nlohmann::json j = {{"episode", episode},    {"done", st.episode_done},
                        {"success", st.success}, {"collision", st.collision},
                        {"steps", st.steps},     {"target", st.target},
                        {"time_s", st.time_s},   {"scene", robot.scene()}};
    episode_writer->publish(string_msg(j.dump()));
  }

  // Everything a period publishes: odometry and clock always, the camera when due, the episode
  // status every kStatusInterval_s and when the episode ends.
  void publish_period() {
    const runtime::RobotStatus st = robot.status();
    const auto now = Clock::now();
    rosgraph_msgs::msg::Clock clock;
    clock.clock(to_time_msg(st.time_s));
    clock_writer->publish(clock);
    PlanarState s{st.state[0], st.state[1], st.state[2], st.state[3], st.state[4]};
    odom_writer->publish(to_odometry(s, st.time_s, "odom", "base_link"));
    if (camera_enabled && now >= next_frame) {
      next_frame = now + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(1.0 / cfg.camera_hz));
      const Observation obs = robot.observe();
      image_writer->publish(to_image_msg(obs.images.at("front"), obs.time_s, "camera"));
      std::lock_guard lock(mutex);
      ++stats.images;
    }
    bool ended = false;
    if (st.episode_done && !reported_done) {
      reported_done = true;
      ended = true;
    }
    if (ended || now >= next_status) {
      next_status = now + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(kStatusInterval_s));
      publish_status(st);
    }
    {
      std::lock_guard lock(mutex);
      ++stats.periods;
      stats.robot = st;
      if (ended) {
        ++stats.episodes_done;
        stats.last_success = st.success;
        stats.last_steps = st.steps;
        log::info("ros2-sim: episode {} ended after {} steps ({})", episode, st.steps,
                  st.success ? "success" : "no success");
      }
    }
    if (ended) cv.notify_all();
  }

  // Sleeps to the next period in real time; a late period skips ahead instead of bursting.
  void pace() {
    next_tick += std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(robot.control_period_s()));
    const auto now = Clock::now();
    if (next_tick < now) next_tick = now;
    std::this_thread::sleep_until(next_tick);
  }

  void run_command(const std::string& json) {
    abort_command = false;
    const runtime::CommandOutcome out = robot.execute_command(json, [this](const auto&) {
      publish_period();
      pace();
      return !abort_command.load() && !stop_requested.load();
    });
    {
      std::lock_guard lock(mutex);
      ++stats.json_commands;
    }
    const nlohmann::json result = to_json(out);
    result_writer->publish(string_msg(result.dump()));
    write_log(
        {{"t", robot.status().time_s}, {"type", "command"}, {"json", json}, {"result", result}});
    log::info("ros2-sim: command {} → {}", json, result.dump());
  }

  void loop() {
    next_tick = next_frame = next_status = Clock::now();
    while (!stop_requested) {
      std::optional<std::string> command;
      std::optional<std::pair<std::uint64_t, std::string>> reset;
      bool twist = false;
      double v = 0, w = 0, twist_at = 0;
      {
        std::lock_guard lock(mutex);
        command.swap(pending_command);
        reset.swap(pending_reset);
        twist = have_twist;
        v = twist_v;
        w = twist_omega;
        twist_at = twist_time;
      }
      try {
        if (reset) {
          robot.reset(reset->first, reset->second.empty() ? robot.status().target : reset->second);
          ++episode;
          reported_done = false;
          std::lock_guard lock(mutex);
          have_twist = false;
          ++stats.resets;
        } else if (command) {
          run_command(*command);
        } else if (twist && robot.status().time_s - twist_at <= cfg.cmd_timeout_s) {
          robot.apply({v, w});
        } else {
          robot.stop();
        }
      } catch (const std::exception& e) {
        log::error("ros2-sim: {}", e.what());
      }
      publish_period();
      pace();
    }
  }
};

SimBridge::SimBridge(SimBridgeConfig config, runtime::SimRobotConfig robot, std::uint64_t seed,
                     const std::string& target) {
  config.validate();
  impl_ = std::make_unique<Impl>(std::move(config), std::move(robot), seed, target);
  Impl& m = *impl_;
  if (!m.cfg.command_log.empty()) {
    m.log.open(m.cfg.command_log, std::ios::out | std::ios::trunc);
    if (!m.log) throw_io("ros2-sim: cannot write the command log '" + m.cfg.command_log + "'");
  }
  m.participant = std::make_shared<Participant>(
      ParticipantOptions{m.cfg.domain_id, m.cfg.loopback_only, "vla_ros2_sim"});
  auto& p = m.participant;
  const QosProfile sensor = sensor_data_qos();
  const QosProfile reliable = default_qos();
  m.image_writer =
      std::make_unique<Writer<sensor_msgs::msg::ImagePubSubType>>(p, m.cfg.image_topic, sensor);
  m.odom_writer =
      std::make_unique<Writer<nav_msgs::msg::OdometryPubSubType>>(p, m.cfg.odom_topic, sensor);
  // ROS 2 publishes /clock best effort, keep last 1 (rclcpp's ClockQoS).
  m.clock_writer = std::make_unique<Writer<rosgraph_msgs::msg::ClockPubSubType>>(
      p, m.cfg.clock_topic, QosProfile{false, 1, false, "clock"});
  m.episode_writer =
      std::make_unique<Writer<std_msgs::msg::StringPubSubType>>(p, m.cfg.episode_topic, reliable);
  m.result_writer = std::make_unique<Writer<std_msgs::msg::StringPubSubType>>(
      p, m.cfg.command_result_topic, reliable);
  Impl* self = impl_.get();
  m.cmd_vel_reader = std::make_unique<Reader<geometry_msgs::msg::TwistPubSubType>>(
      p, m.cfg.cmd_vel_topic, reliable, [self](const auto& t) { self->on_cmd_vel(t); });
  m.command_reader = std::make_unique<Reader<std_msgs::msg::StringPubSubType>>(
      p, m.cfg.command_topic, reliable, [self](const auto& s) { self->on_command(s); });
  m.reset_reader = std::make_unique<Reader<std_msgs::msg::StringPubSubType>>(
      p, m.cfg.reset_topic, reliable, [self](const auto& s) { self->on_reset(s); });
}

SimBridge::~SimBridge() {
  stop();
  impl_->cmd_vel_reader.reset();
  impl_->command_reader.reset();
  impl_->reset_reader.reset();
}

void SimBridge::start() {
  if (impl_->thread.joinable()) return;
  impl_->stop_requested = false;
  impl_->thread = std::thread([this] { impl_->loop(); });
}

void SimBridge::stop() {
  impl_->stop_requested = true;
  if (impl_->thread.joinable()) impl_->thread.join();
}

bool SimBridge::wait_episodes(std::int64_t episodes, double timeout_s) const {
  std::unique_lock lock(impl_->mutex);
  return impl_->cv.wait_for(lock, std::chrono::duration<double>(timeout_s),
                            [&] { return impl_->stats.episodes_done >= episodes; });
}

SimBridgeStats SimBridge::stats() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

runtime::SimRobot& SimBridge::robot() {
  return impl_->robot;
}

void SimBridge::set_camera_enabled(bool enabled) {
  impl_->camera_enabled = enabled;
}

}  // namespace vla::ros2
