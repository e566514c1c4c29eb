#include "vla/ros2/sim_bridge.h"

#include <algorithm>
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
#include "sensor_msgs/msg/CompressedImagePubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "trajectory_msgs/msg/JointTrajectoryPubSubTypes.h"
#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/ros2/convert.h"
#include "vla/ros2/dds.h"
#include "vla/ros2/joint_trajectory.h"
#include "vla/sim/world.h"

namespace vla::ros2 {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kStatusInterval_s = 0.5;
// The state a planar base's odometry is made of, by Features::state name.
constexpr const char* kPlanarState[] = {"x", "y", "yaw", "v", "omega"};

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

nlohmann::json to_json(const runtime::CommandOutcome& o) {
  return {{"executed", o.executed},           {"completed", o.completed},  {"aborted", o.aborted},
          {"collision", o.collision},         {"timed_out", o.timed_out},  {"reason", o.reason},
          {"control_steps", o.control_steps}, {"duration_s", o.duration_s}};
}

void check_topic(const std::string& topic, const std::string& what) {
  try {
    dds_topic_name(topic);
  } catch (const Error& e) {
    throw_bad_config("ros2-sim " + what + ": " + e.what());
  }
}

// Where each of x, y, yaw, v, omega sits in a planar base's state; throws naming a missing one.
std::vector<std::size_t> planar_state_index(const sim::World& world) {
  const auto& names = world.features().state;
  std::vector<std::size_t> index;
  for (const char* n : kPlanarState) {
    const auto it = std::find(names.begin(), names.end(), n);
    if (it == names.end()) {
      throw_bad_config("ros2-sim: the " + world.name() +
                       " world takes twists but its state has no '" + n +
                       "' (odometry needs x, y, yaw, v, omega)");
    }
    index.push_back(static_cast<std::size_t>(it - names.begin()));
  }
  return index;
}

}  // namespace

void SimBridgeConfig::validate() const {
  if (domain_id < 0 || domain_id > 232) throw_bad_config("ros2-sim domain id must be in [0, 232]");
  if (!(camera_hz > 0)) throw_bad_config("ros2-sim camera rate must be > 0");
  if (!(real_time_factor > 0)) throw_bad_config("ros2-sim real_time_factor must be > 0");
  if (!(cmd_timeout_s > 0)) throw_bad_config("ros2-sim cmd_vel timeout must be > 0");
  if (!compressed.empty() && compressed != "png" && compressed != "jpeg") {
    throw_bad_config("ros2-sim compressed must be '', 'png' or 'jpeg', got '" + compressed + "'");
  }
  if (jpeg_quality < 1 || jpeg_quality > 100) {
    throw_bad_config("ros2-sim jpeg_quality must be in [1, 100]");
  }
  for (const auto& [camera, topic] : camera_topics) {
    if (!topic.empty()) check_topic(topic, "topic of camera '" + camera + "'");
  }
  for (const auto* t :
       {&clock_topic, &episode_topic, &reset_topic, &odom_topic, &cmd_vel_topic, &command_topic,
        &command_result_topic, &joint_state_topic, &joint_trajectory_topic}) {
    check_topic(*t, "topic");
  }
}

struct SimBridge::Impl {
  Impl(SimBridgeConfig c, const sim::World& w, runtime::SimRobotConfig robot_config,
       std::uint64_t s, const std::string& target)
      : cfg(std::move(c)),
        world(w),
        robot(w, std::move(robot_config), s, target),
        joint_names(w.joint_names()),
        seed(s) {}

  struct Camera {
    std::string name, topic, frame;  // frame: "camera" for a single camera, else its name
    std::unique_ptr<Writer<sensor_msgs::msg::ImagePubSubType>> raw;
    std::unique_ptr<Writer<sensor_msgs::msg::CompressedImagePubSubType>> compressed;
  };

  SimBridgeConfig cfg;
  const sim::World& world;
  runtime::SimRobot robot;
  const std::vector<std::string> joint_names;  // empty: a planar base
  std::vector<std::size_t> planar;             // a base's x, y, yaw, v, omega in the state
  std::shared_ptr<Participant> participant;
  std::vector<Camera> cameras;
  std::unique_ptr<Writer<rosgraph_msgs::msg::ClockPubSubType>> clock_writer;
  std::unique_ptr<Writer<std_msgs::msg::StringPubSubType>> episode_writer, result_writer;
  std::unique_ptr<Writer<nav_msgs::msg::OdometryPubSubType>> odom_writer;
  std::unique_ptr<Writer<sensor_msgs::msg::JointStatePubSubType>> joint_writer;
  std::unique_ptr<Reader<geometry_msgs::msg::TwistPubSubType>> cmd_vel_reader;
  std::unique_ptr<Reader<trajectory_msgs::msg::JointTrajectoryPubSubType>> trajectory_reader;
  std::unique_ptr<Reader<std_msgs::msg::StringPubSubType>> command_reader, reset_reader;

  mutable std::mutex mutex;  // inputs and stats
  mutable std::condition_variable cv;
  bool have_twist = false;
  double twist_v = 0, twist_omega = 0, twist_time = 0;
  std::optional<std::string> pending_command;
  std::optional<JointTrajectoryPlan> pending_trajectory;
  std::optional<std::pair<std::uint64_t, std::string>> pending_reset;
  std::atomic<bool> abort_command{false};
  std::atomic<bool> camera_enabled{true};
  std::atomic<bool> stop_requested{false};
  SimBridgeStats stats;
  std::ofstream log;  // loop thread (and DDS callbacks) under log_mutex
  std::mutex log_mutex;
  std::thread thread;

  // Loop thread only (and the constructor, before it starts).
  std::uint64_t seed;
  std::int64_t episode = 1;
  bool reported_done = false;
  std::optional<JointTrajectoryPlan> active;
  bool moving = false;           // joints: the episode's first trajectory has come
  std::vector<double> target;    // joints: the newest joint target (state units)
  std::vector<double> velocity;  // joints: measured over the newest step
  Clock::time_point next_tick, next_frame, next_status;

  bool base() const { return joint_names.empty(); }

  void write_log(const nlohmann::json& line) {
    if (cfg.command_log.empty()) return;
    std::lock_guard lock(log_mutex);
    log << line.dump() << '\n';
    log.flush();
  }

  // The joint positions of a state (its first values).
  std::vector<double> joint_positions(const std::vector<double>& state) const {
    return {state.begin(), state.begin() + static_cast<std::ptrdiff_t>(joint_names.size())};
  }

  void start_episode() {
    active.reset();
    moving = false;
    reported_done = false;
    if (!base()) {
      target = joint_positions(robot.status().state);
      velocity.assign(joint_names.size(), 0.0);
    }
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

  void on_trajectory(const trajectory_msgs::msg::JointTrajectory& m) {
    JointTrajectoryPlan plan;
    const std::string why = parse_joint_trajectory(m, joint_names, plan);
    write_log({{"t", robot.status().time_s},
               {"type", "joint_trajectory"},
               {"points", m.points().size()},
               {"rejected", why}});
    std::lock_guard lock(mutex);
    if (!why.empty()) {
      ++stats.trajectories_rejected;
      stats.last_rejection = why;
      log::warn("ros2-sim: JointTrajectory on {} rejected: {}", cfg.joint_trajectory_topic, why);
      return;
    }
    ++stats.trajectories;
    pending_trajectory = std::move(plan);
  }

  void on_reset(const std_msgs::msg::String& m) {
    auto j = nlohmann::json::parse(m.data(), nullptr, false);
    if (!j.is_object()) {
      log::warn("ros2-sim: reset request is not a JSON object: {}", m.data());
      return;
    }
    std::uint64_t s = 0;
    std::string t;
    try {
      s = j.contains("seed") ? j["seed"].get<std::uint64_t>() : seed;
      t = j.value("target", std::string());
      if (!t.empty()) world.check_target(t);
    } catch (const std::exception& e) {
      log::warn("ros2-sim: reset request refused: {}", e.what());
      return;
    }
    std::lock_guard lock(mutex);
    pending_reset.emplace(s, t);
  }

  void publish_status(const runtime::RobotStatus& st) {
    const nlohmann::json j = {{"episode", episode},
                              {"done", st.episode_done},
                              {"success", st.success},
                              {"collision", st.collision},
                              {"steps", st.steps},
                              {"time_s", st.time_s},
                              {"target", st.target},
                              {"seed", seed},
                              {"instruction", robot.task_instruction()},
                              {"scene", robot.scene()}};
    episode_writer->publish(to_string_msg(j.dump()));
  }

  void publish_state(const runtime::RobotStatus& st) {
    if (base()) {
      const auto& s = st.state;
      const PlanarState p{s[planar[0]], s[planar[1]], s[planar[2]], s[planar[3]], s[planar[4]]};
      odom_writer->publish(to_odometry(p, st.time_s, "odom", "base_link"));
      return;
    }
    sensor_msgs::msg::JointState js;
    js.header().stamp(to_time_msg(st.time_s));
    js.name(joint_names);
    js.position(joint_positions(st.state));
    js.velocity(moving && !st.episode_done ? velocity
                                           : std::vector<double>(joint_names.size(), 0.0));
    joint_writer->publish(js);
  }

  std::int64_t publish_cameras() {
    const Observation obs = robot.observe();
    std::int64_t images = 0;
    for (Camera& c : cameras) {
      const auto it = obs.images.find(c.name);
      if (it == obs.images.end()) continue;
      if (c.raw) c.raw->publish(to_image_msg(it->second, obs.time_s, c.frame));
      if (c.compressed) {
        c.compressed->publish(
            to_compressed_msg(it->second, cfg.compressed, obs.time_s, c.frame, cfg.jpeg_quality));
      }
      ++images;
    }
    return images;
  }

  // Everything a period publishes: clock and state always, the cameras when due, the episode
  // status every kStatusInterval_s and when the episode ends.
  void publish_period() {
    const runtime::RobotStatus st = robot.status();
    const auto now = Clock::now();
    rosgraph_msgs::msg::Clock clock;
    clock.clock(to_time_msg(st.time_s));
    clock_writer->publish(clock);
    publish_state(st);
    std::int64_t images = 0;
    if (camera_enabled && !cameras.empty() && now >= next_frame) {
      next_frame = now + seconds(1.0 / cfg.camera_hz);
      images = publish_cameras();
    }
    const bool ended = st.episode_done && !reported_done;
    if (ended) reported_done = true;
    if (ended || now >= next_status) {
      next_status = now + seconds(kStatusInterval_s);
      publish_status(st);
    }
    {
      std::lock_guard lock(mutex);
      ++stats.periods;
      if (!base()) ++stats.joint_states;
      stats.images += images;
      stats.robot = st;
      if (ended) {
        ++stats.episodes_done;
        stats.last_success = st.success;
        stats.last_steps = st.steps;
        log::info("ros2-sim: episode {} ended after {} steps ({})", episode, st.steps,
                  st.success ? "success" : "no success");
      }
    }
    if (ended) {
      moving = false;  // reported once; a joint robot stands still until a reset
      cv.notify_all();
    }
  }

  // Sleeps to the next period in real time; a late period skips ahead instead of bursting.
  void pace() {
    next_tick += seconds(robot.control_period_s() / cfg.real_time_factor);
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
    result_writer->publish(to_string_msg(result.dump()));
    write_log(
        {{"t", robot.status().time_s}, {"type", "command"}, {"json", json}, {"result", result}});
    log::info("ros2-sim: command {} → {}", json, result.dump());
  }

  // A base's period: the JSON command, else the newest fresh twist, else brake.
  void step_base(std::optional<std::string> command) {
    bool twist = false;
    double v = 0, w = 0, twist_at = 0;
    {
      std::lock_guard lock(mutex);
      twist = have_twist;
      v = twist_v;
      w = twist_omega;
      twist_at = twist_time;
    }
    if (command) {
      run_command(*command);
    } else if (twist && robot.status().time_s - twist_at <= cfg.cmd_timeout_s) {
      robot.apply({v, w});
    } else {
      robot.stop();
    }
  }

  // A joint robot's period: one control step towards the active trajectory's target.
  void step_joints(std::optional<JointTrajectoryPlan> trajectory) {
    const runtime::RobotStatus before = robot.status();
    if (before.episode_done) return;
    if (trajectory) {
      trajectory->start = target;
      active = std::move(trajectory);
      moving = true;
    }
    if (!moving) return;
    JointTrajectoryPlan& tr = *active;
    ++tr.step;
    target = sample(tr, tr.step * robot.control_period_s());
    robot.apply(world.joint_action(target, before.state));
    const std::vector<double> after = robot.status().state;
    const double hz = 1.0 / robot.control_period_s();
    for (std::size_t j = 0; j < velocity.size(); ++j) {
      velocity[j] = (after[j] - before.state[j]) * hz;
    }
  }

  void loop() {
    next_tick = next_frame = next_status = Clock::now();
    while (!stop_requested) {
      std::optional<std::string> command;
      std::optional<JointTrajectoryPlan> trajectory;
      std::optional<std::pair<std::uint64_t, std::string>> reset;
      {
        std::lock_guard lock(mutex);
        command.swap(pending_command);
        trajectory.swap(pending_trajectory);
        reset.swap(pending_reset);
      }
      try {
        if (reset) {
          seed = reset->first;
          robot.reset(seed, reset->second.empty() ? robot.status().target : reset->second);
          ++episode;
          start_episode();
          std::lock_guard lock(mutex);
          have_twist = false;
          ++stats.resets;
        }
        if (!base()) {
          step_joints(std::move(trajectory));
        } else if (!reset) {
          step_base(std::move(command));
        }
      } catch (const std::exception& e) {
        log::error("ros2-sim: {}", e.what());
      }
      publish_period();
      pace();
    }
  }
};

namespace {

// The Image topic of each camera SimRobot renders (see the header).
std::vector<std::pair<std::string, std::string>> default_camera_topics(const sim::World& world,
                                                                       const SimBridgeConfig& cfg) {
  std::vector<std::string> names;
  for (const auto& c : world.features().cameras) {
    if (!c.optional) names.push_back(c.name);
  }
  std::vector<std::pair<std::string, std::string>> topics;
  if (!cfg.cameras) return topics;
  for (const auto& n : names) {
    std::string topic = names.size() == 1 ? "camera/image_raw" : n + "/image_raw";
    if (const auto it = cfg.camera_topics.find(n); it != cfg.camera_topics.end()) {
      topic = it->second;
    }
    if (!topic.empty()) topics.emplace_back(n, topic);
  }
  for (const auto& [camera, topic] : cfg.camera_topics) {
    if (std::find(names.begin(), names.end(), camera) == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      throw_bad_config("ros2-sim: the " + world.name() + " world publishes no camera '" + camera +
                       "'; its cameras: " + known);
    }
  }
  return topics;
}

}  // namespace

SimBridge::SimBridge(SimBridgeConfig config, const sim::World& world, runtime::SimRobotConfig robot,
                     std::uint64_t seed, const std::string& target) {
  config.validate();
  const auto topics = default_camera_topics(world, config);
  const bool joints = !world.joint_names().empty();
  if (!joints && world.features().actions.front().interface != sim::ActionInterface::kTwist) {
    throw_bad_config("ros2-sim: the " + world.name() +
                     " world is neither a planar base (twist) nor a joint-space robot");
  }
  impl_ = std::make_unique<Impl>(std::move(config), world, std::move(robot), seed, target);
  Impl& m = *impl_;
  if (!joints) m.planar = planar_state_index(world);
  m.start_episode();
  if (!m.cfg.command_log.empty()) {
    m.log.open(m.cfg.command_log, std::ios::out | std::ios::trunc);
    if (!m.log) throw_io("ros2-sim: cannot write the command log '" + m.cfg.command_log + "'");
  }
  m.participant = std::make_shared<Participant>(
      ParticipantOptions{m.cfg.domain_id, m.cfg.loopback_only, "vla_ros2_sim"});
  auto& p = m.participant;
  const QosProfile sensor = sensor_data_qos();
  const QosProfile reliable = default_qos();
  for (const auto& [name, topic] : topics) {
    Impl::Camera c{name, topic, topics.size() == 1 ? "camera" : name, nullptr, nullptr};
    if (m.cfg.raw_images) {
      c.raw = std::make_unique<Writer<sensor_msgs::msg::ImagePubSubType>>(p, topic, sensor);
    }
    if (!m.cfg.compressed.empty()) {
      c.compressed = std::make_unique<Writer<sensor_msgs::msg::CompressedImagePubSubType>>(
          p, topic + "/compressed", sensor);
    }
    m.cameras.push_back(std::move(c));
  }
  // ROS 2 publishes /clock best effort, keep last 1 (rclcpp's ClockQoS).
  m.clock_writer = std::make_unique<Writer<rosgraph_msgs::msg::ClockPubSubType>>(
      p, m.cfg.clock_topic, QosProfile{false, 1, false, "clock"});
  m.episode_writer =
      std::make_unique<Writer<std_msgs::msg::StringPubSubType>>(p, m.cfg.episode_topic, reliable);
  Impl* self = impl_.get();
  if (joints) {
    m.joint_writer = std::make_unique<Writer<sensor_msgs::msg::JointStatePubSubType>>(
        p, m.cfg.joint_state_topic, sensor);
    m.trajectory_reader = std::make_unique<Reader<trajectory_msgs::msg::JointTrajectoryPubSubType>>(
        p, m.cfg.joint_trajectory_topic, reliable,
        [self](const auto& t) { self->on_trajectory(t); });
  } else {
    m.odom_writer =
        std::make_unique<Writer<nav_msgs::msg::OdometryPubSubType>>(p, m.cfg.odom_topic, sensor);
    m.cmd_vel_reader = std::make_unique<Reader<geometry_msgs::msg::TwistPubSubType>>(
        p, m.cfg.cmd_vel_topic, reliable, [self](const auto& t) { self->on_cmd_vel(t); });
    if (world.features().takes(sim::ActionInterface::kJsonCommand)) {
      m.result_writer = std::make_unique<Writer<std_msgs::msg::StringPubSubType>>(
          p, m.cfg.command_result_topic, reliable);
      m.command_reader = std::make_unique<Reader<std_msgs::msg::StringPubSubType>>(
          p, m.cfg.command_topic, reliable, [self](const auto& s) { self->on_command(s); });
    }
  }
  m.reset_reader = std::make_unique<Reader<std_msgs::msg::StringPubSubType>>(
      p, m.cfg.reset_topic, reliable, [self](const auto& s) { self->on_reset(s); });
}

SimBridge::~SimBridge() {
  stop();
  impl_->cmd_vel_reader.reset();
  impl_->trajectory_reader.reset();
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

bool SimBridge::joints() const {
  return !impl_->base();
}

const std::vector<std::string>& SimBridge::joint_names() const {
  return impl_->joint_names;
}

std::vector<std::pair<std::string, std::string>> SimBridge::camera_topics() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& c : impl_->cameras) out.emplace_back(c.name, c.topic);
  return out;
}

void SimBridge::set_camera_enabled(bool enabled) {
  impl_->camera_enabled = enabled;
}

}  // namespace vla::ros2
