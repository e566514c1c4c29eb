#include "vla/ros2/tabletop_bridge.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>
#include <utility>

#include "rosgraph_msgs/msg/ClockPubSubTypes.h"
#include "sensor_msgs/msg/CompressedImagePubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "trajectory_msgs/msg/JointTrajectoryPubSubTypes.h"
#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/ros2/convert.h"
#include "vla/ros2/dds.h"
#include "vla/sim/worlds/tabletop/tabletop_instructions.h"
#include "vla/sim/worlds/tabletop/tabletop_layout.h"
#include "vla/sim/worlds/tabletop/tabletop_model.h"

namespace vla::ros2 {
namespace {

namespace tt = sim::tabletop;
using Clock = std::chrono::steady_clock;
constexpr int kJoints = tt::kArmJoints + 1;  // the arm, then the gripper gap
constexpr double kStatusInterval_s = 0.5;
constexpr double kTimeEps_s = 1e-9;
using JointTarget = std::array<double, kJoints>;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// A validated trajectory in the env's joint order.
struct Trajectory {
  std::vector<double> times;  // time_from_start, s, non-decreasing
  std::vector<JointTarget> points;
  JointTarget start{};  // the target when it started (interpolation before the first point)
  int step = 0;         // control steps executed since it started
};

// The trajectory at `t` seconds after its start (see the header).
JointTarget sample(const Trajectory& tr, double t) {
  if (tr.points.empty()) return tr.start;
  if (t >= tr.times.back() - kTimeEps_s) return tr.points.back();
  std::size_t i = 0;
  while (tr.times[i] < t - kTimeEps_s) ++i;
  if (std::abs(tr.times[i] - t) <= kTimeEps_s) return tr.points[i];
  const double t0 = i == 0 ? 0.0 : tr.times[i - 1];
  const JointTarget& a = i == 0 ? tr.start : tr.points[i - 1];
  const double span = tr.times[i] - t0;
  if (!(span > kTimeEps_s)) return tr.points[i];
  const double w = (t - t0) / span;
  JointTarget out{};
  for (int j = 0; j < kJoints; ++j) out[j] = a[j] + w * (tr.points[i][j] - a[j]);
  return out;
}

// The reason `m` is refused ("" when valid), else the trajectory in `out`.
std::string parse_trajectory(const trajectory_msgs::msg::JointTrajectory& m,
                             const std::vector<std::string>& names, Trajectory& out) {
  const auto& wire = m.joint_names();
  if (wire.size() != names.size()) {
    return "names " + std::to_string(wire.size()) + " joints, the arm has " +
           std::to_string(names.size());
  }
  std::vector<int> to_env(wire.size(), -1);
  std::vector<bool> seen(names.size(), false);
  for (std::size_t w = 0; w < wire.size(); ++w) {
    const auto it = std::find(names.begin(), names.end(), wire[w]);
    if (it == names.end()) return "unknown joint '" + wire[w] + "'";
    const auto e = static_cast<std::size_t>(it - names.begin());
    if (seen[e]) return "joint '" + wire[w] + "' named twice";
    seen[e] = true;
    to_env[w] = static_cast<int>(e);
  }
  if (m.points().size() > kMaxTrajectoryPoints) {
    return std::to_string(m.points().size()) + " points, at most " +
           std::to_string(kMaxTrajectoryPoints) + " are taken";
  }
  double previous = 0.0;
  for (std::size_t i = 0; i < m.points().size(); ++i) {
    const auto& p = m.points()[i];
    const std::string at = "point " + std::to_string(i) + ": ";
    if (p.positions().size() != wire.size()) {
      return at + std::to_string(p.positions().size()) + " positions for " +
             std::to_string(wire.size()) + " joints";
    }
    JointTarget q{};
    for (std::size_t w = 0; w < wire.size(); ++w) {
      if (!std::isfinite(p.positions()[w]))
        return at + "position of '" + wire[w] + "' is not finite";
      q[to_env[w]] = p.positions()[w];
    }
    const double t = static_cast<double>(p.time_from_start().sec()) +
                     static_cast<double>(p.time_from_start().nanosec()) * 1e-9;
    if (t < 0) return at + "negative time_from_start";
    if (t < previous) return at + "time_from_start goes back";
    previous = t;
    out.times.push_back(t);
    out.points.push_back(q);
  }
  return "";
}

std_msgs::msg::String string_msg(const std::string& text) {
  std_msgs::msg::String m;
  m.data(text);
  return m;
}

}  // namespace

void TabletopBridgeConfig::validate() const {
  if (domain_id < 0 || domain_id > 232) throw_bad_config("ros2-sim domain id must be in [0, 232]");
  if (!(camera_hz > 0)) throw_bad_config("ros2-sim camera rate must be > 0");
  if (!(real_time_factor > 0)) throw_bad_config("ros2-sim real_time_factor must be > 0");
  if (!compressed.empty() && compressed != "png" && compressed != "jpeg") {
    throw_bad_config("ros2-sim compressed must be '', 'png' or 'jpeg', got '" + compressed + "'");
  }
  if (jpeg_quality < 1 || jpeg_quality > 100) {
    throw_bad_config("ros2-sim jpeg_quality must be in [1, 100]");
  }
  for (const auto* t : {&overhead_topic, &front_topic, &wrist_topic}) {
    if (t->empty()) continue;
    try {
      dds_topic_name(*t);
    } catch (const Error& e) {
      throw_bad_config(std::string("ros2-sim camera topic: ") + e.what());
    }
  }
  for (const auto* t :
       {&joint_state_topic, &clock_topic, &joint_trajectory_topic, &episode_topic, &reset_topic}) {
    try {
      dds_topic_name(*t);
    } catch (const Error& e) {
      throw_bad_config(std::string("ros2-sim topic: ") + e.what());
    }
  }
}

struct TabletopBridge::Impl {
  Impl(TabletopBridgeConfig c, const tt::TabletopConfig& env_config, std::uint64_t s, std::string f)
      : cfg(std::move(c)), env(env_config), seed(s), family(f.empty() ? "pick_place" : f) {}

  struct Camera {
    std::string name, topic;
    std::unique_ptr<Writer<sensor_msgs::msg::ImagePubSubType>> raw;
    std::unique_ptr<Writer<sensor_msgs::msg::CompressedImagePubSubType>> compressed;
  };

  TabletopBridgeConfig cfg;
  tt::TabletopEnv env;  // loop thread only (and the constructor, before it starts)
  const std::vector<std::string> names = joint_names();
  std::shared_ptr<Participant> participant;
  std::vector<Camera> cameras;
  std::unique_ptr<Writer<sensor_msgs::msg::JointStatePubSubType>> joint_writer;
  std::unique_ptr<Writer<rosgraph_msgs::msg::ClockPubSubType>> clock_writer;
  std::unique_ptr<Writer<std_msgs::msg::StringPubSubType>> episode_writer;
  std::unique_ptr<Reader<trajectory_msgs::msg::JointTrajectoryPubSubType>> trajectory_reader;
  std::unique_ptr<Reader<std_msgs::msg::StringPubSubType>> reset_reader;

  mutable std::mutex mutex;  // pending inputs, stats, instruction
  mutable std::condition_variable cv;
  std::optional<Trajectory> pending_trajectory;
  std::optional<std::pair<std::uint64_t, std::string>> pending_reset;
  TabletopBridgeStats stats;
  std::string instruction;
  std::atomic<bool> stop_requested{false};
  std::thread thread;

  // Loop thread only.
  std::uint64_t seed;
  std::string family;
  std::int64_t episode = 1;
  Observation obs;  // the newest observation (images, state); stands still while idle
  std::optional<Trajectory> active;
  bool moving = false;  // the episode's first trajectory has come
  bool done = false;
  nlohmann::json last_info = nlohmann::json::object();
  JointTarget target{};
  std::vector<double> velocity = std::vector<double>(kJoints, 0.0);
  Clock::time_point next_tick, next_frame, next_status;

  void reset_episode() {
    sim::TaskSpec task;
    task.target = family;
    task.action_interface = sim::ActionInterface::kJointPosition;
    obs = env.reset(seed, task);
    const tt::JointVector home = env.home();
    std::copy(home.begin(), home.end(), target.begin());
    target[tt::kArmJoints] = env.gripper_opening();
    std::fill(velocity.begin(), velocity.end(), 0.0);
    active.reset();
    moving = false;
    done = false;
    last_info = nlohmann::json::object();
    std::lock_guard lock(mutex);
    instruction = env.task().instruction;
  }

  void on_trajectory(const trajectory_msgs::msg::JointTrajectory& m) {
    Trajectory tr;
    const std::string why = parse_trajectory(m, names, tr);
    std::lock_guard lock(mutex);
    if (!why.empty()) {
      ++stats.trajectories_rejected;
      stats.last_rejection = why;
      log::warn("ros2-sim: JointTrajectory on {} rejected: {}", cfg.joint_trajectory_topic, why);
      return;
    }
    ++stats.trajectories;
    pending_trajectory = std::move(tr);
  }

  void on_reset(const std_msgs::msg::String& m) {
    auto j = nlohmann::json::parse(m.data(), nullptr, false);
    if (!j.is_object()) {
      log::warn("ros2-sim: reset request is not a JSON object: {}", m.data());
      return;
    }
    const std::string f = j.value("family", std::string());
    const auto& known = tt::task_families();
    if (!f.empty() && std::find(known.begin(), known.end(), f) == known.end()) {
      log::warn("ros2-sim: reset request names an unknown family '{}'", f);
      return;
    }
    std::lock_guard lock(mutex);
    pending_reset.emplace(j.value("seed", seed), f);
  }

  // One control step towards the active trajectory's target.
  void step_once() {
    Trajectory& tr = *active;
    const double t = (tr.step + 1) / env.control_hz();
    ++tr.step;
    target = sample(tr, t);
    std::vector<double> action(target.begin(), target.end());
    action[tt::kArmJoints] = target[tt::kArmJoints] / tt::arm_spec().max_opening;
    const std::vector<double> before = obs.state;
    const sim::StepResult r = env.step(sim::Action::vector(action));
    obs = r.observation;
    last_info = r.info;
    for (int j = 0; j < kJoints; ++j) velocity[j] = (obs.state[j] - before[j]) * env.control_hz();
    {
      std::lock_guard lock(mutex);
      ++stats.steps;
    }
    if (r.info.value("rejected", false)) {
      log::warn("ros2-sim: the arm refused a target: {}", r.info.value("reason", std::string()));
    }
    done = r.done;
  }

  void publish_status(bool ended) {
    const nlohmann::json j = {{"episode", episode},
                              {"done", ended || done},
                              {"success", env.success()},
                              {"failed", last_info.value("failed", false)},
                              {"truncated", last_info.value("truncated", false)},
                              {"steps", env.steps()},
                              {"time_s", env.time_s()},
                              {"family", family},
                              {"seed", seed},
                              {"instruction", env.task().instruction}};
    episode_writer->publish(string_msg(j.dump()));
  }

  void publish_period() {
    const auto now = Clock::now();
    const double t = env.time_s();
    rosgraph_msgs::msg::Clock clock;
    clock.clock(to_time_msg(t));
    clock_writer->publish(clock);
    sensor_msgs::msg::JointState js;
    js.header().stamp(to_time_msg(t));
    js.name(names);
    js.position(obs.state);
    js.velocity(moving && !done ? velocity : std::vector<double>(kJoints, 0.0));
    joint_writer->publish(js);
    std::int64_t images = 0;
    if (now >= next_frame) {
      next_frame = now + seconds(1.0 / cfg.camera_hz);
      for (Camera& c : cameras) {
        const auto it = obs.images.find(c.name);
        if (it == obs.images.end()) continue;
        if (c.raw) c.raw->publish(to_image_msg(it->second, t, c.name));
        if (c.compressed) {
          c.compressed->publish(
              to_compressed_msg(it->second, cfg.compressed, t, c.name, cfg.jpeg_quality));
        }
        ++images;
      }
    }
    const bool ended = done && moving;
    bool report_end = false;
    {
      std::lock_guard lock(mutex);
      ++stats.periods;
      ++stats.joint_states;
      stats.images += images;
      if (ended) {
        report_end = true;
        ++stats.episodes_done;
        stats.last_success = env.success();
        stats.last_steps = env.steps();
      }
    }
    if (report_end || now >= next_status) {
      next_status = now + seconds(kStatusInterval_s);
      publish_status(report_end);
    }
    if (report_end) {
      log::info("ros2-sim: episode {} ended after {} steps ({})", episode, env.steps(),
                env.success() ? "success" : "no success");
      moving = false;  // reported once; the world stands still until a reset
      cv.notify_all();
    }
  }

  void pace() {
    next_tick += seconds(1.0 / (env.control_hz() * cfg.real_time_factor));
    const auto now = Clock::now();
    if (next_tick < now) next_tick = now;
    std::this_thread::sleep_until(next_tick);
  }

  void loop() {
    next_tick = next_frame = next_status = Clock::now();
    while (!stop_requested) {
      std::optional<Trajectory> trajectory;
      std::optional<std::pair<std::uint64_t, std::string>> reset;
      {
        std::lock_guard lock(mutex);
        trajectory.swap(pending_trajectory);
        reset.swap(pending_reset);
      }
      try {
        if (reset) {
          seed = reset->first;
          if (!reset->second.empty()) family = reset->second;
          reset_episode();
          ++episode;
          std::lock_guard lock(mutex);
          ++stats.resets;
        }
        if (trajectory && !done) {
          trajectory->start = target;
          active = std::move(trajectory);
          moving = true;
        }
        if (moving && !done) step_once();
      } catch (const std::exception& e) {
        log::error("ros2-sim: {}", e.what());
      }
      publish_period();
      pace();
    }
  }
};

std::vector<std::string> TabletopBridge::joint_names() {
  const auto& arm = tt::arm_spec();
  std::vector<std::string> names(arm.names.begin(), arm.names.end());
  names.emplace_back("gripper");
  return names;
}

TabletopBridge::TabletopBridge(TabletopBridgeConfig config, tt::TabletopConfig env_config,
                               std::uint64_t seed, const std::string& family) {
  config.validate();
  env_config.validate();
  impl_ = std::make_unique<Impl>(std::move(config), env_config, seed, family);
  Impl& m = *impl_;
  m.reset_episode();
  m.participant = std::make_shared<Participant>(
      ParticipantOptions{m.cfg.domain_id, m.cfg.loopback_only, "vla_ros2_sim"});
  auto& p = m.participant;
  const QosProfile sensor = sensor_data_qos();
  const QosProfile reliable = default_qos();
  if (env_config.render) {
    std::vector<std::pair<std::string, std::string>> cams = {
        {tt::kOverheadCamera, m.cfg.overhead_topic}, {tt::kFrontCamera, m.cfg.front_topic}};
    if (env_config.wrist_camera) cams.emplace_back(tt::kWristCamera, m.cfg.wrist_topic);
    for (const auto& [name, topic] : cams) {
      if (topic.empty()) continue;
      Impl::Camera c{name, topic, nullptr, nullptr};
      if (m.cfg.raw_images) {
        c.raw = std::make_unique<Writer<sensor_msgs::msg::ImagePubSubType>>(p, topic, sensor);
      }
      if (!m.cfg.compressed.empty()) {
        c.compressed = std::make_unique<Writer<sensor_msgs::msg::CompressedImagePubSubType>>(
            p, topic + "/compressed", sensor);
      }
      m.cameras.push_back(std::move(c));
    }
  }
  m.joint_writer = std::make_unique<Writer<sensor_msgs::msg::JointStatePubSubType>>(
      p, m.cfg.joint_state_topic, sensor);
  // ROS 2 publishes /clock best effort, keep last 1 (rclcpp's ClockQoS).
  m.clock_writer = std::make_unique<Writer<rosgraph_msgs::msg::ClockPubSubType>>(
      p, m.cfg.clock_topic, QosProfile{false, 1, false, "clock"});
  m.episode_writer =
      std::make_unique<Writer<std_msgs::msg::StringPubSubType>>(p, m.cfg.episode_topic, reliable);
  Impl* self = impl_.get();
  m.trajectory_reader = std::make_unique<Reader<trajectory_msgs::msg::JointTrajectoryPubSubType>>(
      p, m.cfg.joint_trajectory_topic, reliable, [self](const auto& t) { self->on_trajectory(t); });
  m.reset_reader = std::make_unique<Reader<std_msgs::msg::StringPubSubType>>(
      p, m.cfg.reset_topic, reliable, [self](const auto& s) { self->on_reset(s); });
}

TabletopBridge::~TabletopBridge() {
  stop();
  impl_->trajectory_reader.reset();
  impl_->reset_reader.reset();
}

void TabletopBridge::start() {
  if (impl_->thread.joinable()) return;
  impl_->stop_requested = false;
  impl_->thread = std::thread([this] { impl_->loop(); });
}

void TabletopBridge::stop() {
  impl_->stop_requested = true;
  if (impl_->thread.joinable()) impl_->thread.join();
}

bool TabletopBridge::wait_episodes(std::int64_t episodes, double timeout_s) const {
  std::unique_lock lock(impl_->mutex);
  return impl_->cv.wait_for(lock, std::chrono::duration<double>(timeout_s),
                            [&] { return impl_->stats.episodes_done >= episodes; });
}

TabletopBridgeStats TabletopBridge::stats() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

std::string TabletopBridge::instruction() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->instruction;
}

}  // namespace vla::ros2
