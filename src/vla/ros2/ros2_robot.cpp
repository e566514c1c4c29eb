#include "vla/ros2/ros2_robot.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>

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

namespace vla::ros2 {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kNever = -1e300;
constexpr std::size_t kMaxPath = 400;
constexpr double kRejectLogInterval_s = 1.0;

double wall_seconds(Clock::time_point t) {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

double system_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void check_topic(const std::string& field, const std::string& topic, bool optional) {
  if (topic.empty()) {
    if (optional) return;
    throw_bad_config("ros2." + field + " must name a topic");
  }
  try {
    dds_topic_name(topic);
  } catch (const Error& e) {
    throw_bad_config("ros2." + field + ": " + e.what());
  }
}

}  // namespace

void Ros2RobotConfig::validate() const {
  if (domain_id < 0 || domain_id > 232) throw_bad_config("ros2.domain_id must be in [0, 232]");
  if (mode != "twist" && mode != "trajectory") {
    throw_bad_config("ros2.mode must be 'twist' or 'trajectory', got '" + mode + "'");
  }
  if (camera_name.empty()) throw_bad_config("ros2.camera_name must not be empty");
  check_topic("image_topic", image_topic, false);
  check_topic("compressed_image_topic", compressed_image_topic, true);
  check_topic("odom_topic", odom_topic, mode != "twist");
  check_topic("joint_state_topic", joint_state_topic, mode != "trajectory");
  check_topic("clock_topic", clock_topic, true);
  check_topic("instruction_topic", instruction_topic, true);
  check_topic("cmd_vel_topic", cmd_vel_topic, mode != "twist");
  check_topic("joint_trajectory_topic", joint_trajectory_topic, mode != "trajectory");
  check_topic("command_topic", command_topic, true);
  check_topic("command_result_topic", command_result_topic, command_topic.empty());
  check_topic("episode_topic", episode_topic, true);
  check_topic("reset_topic", reset_topic, true);
  if (!(stale_timeout_s > 0)) throw_bad_config("ros2.stale_timeout_s must be > 0");
  if (!(control_hz > 0)) throw_bad_config("ros2.control_hz must be > 0");
  if (!(command_timeout_s > 0)) throw_bad_config("ros2.command_timeout_s must be > 0");
  for (double x :
       {max_linear_mps, max_angular_rps, max_linear_accel, max_angular_accel, jerk_limit}) {
    if (!(x > 0)) throw_bad_config("ros2 twist limits (max_*, jerk_limit) must be > 0");
  }
  if (mode == "trajectory") {
    if (joint_names.empty()) throw_bad_config("ros2.joint_names must list the arm's joints");
    const std::size_t n = joint_names.size();
    for (const auto* v : {&joint_min, &joint_max, &joint_max_velocity, &joint_max_acceleration}) {
      if (!v->empty() && v->size() != n) {
        throw_bad_config("ros2 joint limits must be empty or have one value per joint");
      }
    }
  }
}

struct Ros2Robot::Impl {
  explicit Impl(const Ros2RobotConfig& c) : cfg(c) {}

  const Ros2RobotConfig cfg;
  std::shared_ptr<Participant> participant;

  mutable std::mutex mutex;  // everything below
  std::condition_variable result_cv;
  std::optional<Image> image;
  double image_stamp = kNever;
  PlanarState planar;
  std::vector<double> joint_positions, joint_velocities;
  double state_stamp = kNever;
  bool have_state = false;
  double clock_s = 0.0;
  bool have_clock = false;
  Clock::time_point clock_arrival{};
  nlohmann::json episode;    // the newest status from the episode topic (empty: none yet)
  bool ignore_done = false;  // after reset(): until the robot reports a fresh episode
  std::int64_t results = 0;
  nlohmann::json last_result;
  std::deque<std::pair<double, double>> path;
  int steps = 0;
  Ros2RobotStats stats;
  std::string last_stale_logged;
  double last_reject_log = kNever;
  std::function<void(const std::string&)> instruction_handler;

  // Writers are created before readers (a reader callback may never see a half-built robot).
  std::unique_ptr<Writer<geometry_msgs::msg::TwistPubSubType>> cmd_vel;
  std::unique_ptr<Writer<trajectory_msgs::msg::JointTrajectoryPubSubType>> trajectory;
  std::unique_ptr<Writer<std_msgs::msg::StringPubSubType>> command, reset;
  std::unique_ptr<Reader<sensor_msgs::msg::ImagePubSubType>> image_reader;
  std::unique_ptr<Reader<sensor_msgs::msg::CompressedImagePubSubType>> compressed_reader;
  std::unique_ptr<Reader<nav_msgs::msg::OdometryPubSubType>> odom_reader;
  std::unique_ptr<Reader<sensor_msgs::msg::JointStatePubSubType>> joint_reader;
  std::unique_ptr<Reader<rosgraph_msgs::msg::ClockPubSubType>> clock_reader;
  std::unique_ptr<Reader<std_msgs::msg::StringPubSubType>> instruction_reader, episode_reader,
      result_reader;

  bool twist_mode() const { return cfg.mode == "twist"; }

  double now_locked() const { return have_clock ? clock_s : system_seconds(); }

  // "" when camera and state are fresh on the robot clock.
  std::string stale_reason_locked() const {
    const double now = now_locked();
    const double t = cfg.stale_timeout_s;
    if (have_clock && wall_seconds(Clock::now()) - wall_seconds(clock_arrival) > t) {
      return "no /" + cfg.clock_topic + " message for over " + std::to_string(t) + " s";
    }
    if (!image) return "no camera frame yet";
    if (now - image_stamp > t) {
      return "camera frame is " + std::to_string(now - image_stamp) + " s old (robot clock)";
    }
    if (!have_state) return "no state yet";
    if (now - state_stamp > t) {
      return "state is " + std::to_string(now - state_stamp) + " s old (robot clock)";
    }
    return "";
  }

  void reject(const std::string& what, const std::string& why) {
    std::lock_guard lock(mutex);
    ++stats.images_rejected;
    stats.last_rejection = what + ": " + why;
    const double now = wall_seconds(Clock::now());
    if (now - last_reject_log >= kRejectLogInterval_s) {
      last_reject_log = now;
      log::warn("ros2: dropped {} ({}); {} dropped so far", what, why, stats.images_rejected);
    }
  }

  void on_image(const sensor_msgs::msg::Image& m) {
    ImageDecode d = from_image_msg(m);
    if (!d.image) return reject("Image on " + cfg.image_topic, d.error);
    std::lock_guard lock(mutex);
    image = std::move(*d.image);
    image_stamp = to_seconds(m.header().stamp());
    ++stats.images;
  }

  void on_compressed(const sensor_msgs::msg::CompressedImage& m) {
    ImageDecode d = from_compressed_msg(m);
    if (!d.image) return reject("CompressedImage on " + cfg.compressed_image_topic, d.error);
    std::lock_guard lock(mutex);
    image = std::move(*d.image);
    image_stamp = to_seconds(m.header().stamp());
    ++stats.images;
  }

  void on_odometry(const nav_msgs::msg::Odometry& m) {
    const PlanarState s = from_odometry(m);
    if (!std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.yaw) ||
        !std::isfinite(s.v) || !std::isfinite(s.omega)) {
      return reject("Odometry on " + cfg.odom_topic, "non-finite values");
    }
    std::lock_guard lock(mutex);
    planar = s;
    state_stamp = to_seconds(m.header().stamp());
    have_state = true;
    ++stats.states;
    if (path.empty() || std::hypot(path.back().first - s.x, path.back().second - s.y) > 0.01) {
      path.emplace_back(s.x, s.y);
      if (path.size() > kMaxPath) path.pop_front();
    }
  }

  void on_joint_state(const sensor_msgs::msg::JointState& m) {
    // Joints by name, in the configured order; a message missing one of them is dropped.
    std::vector<double> pos(cfg.joint_names.size()), vel(cfg.joint_names.size(), 0.0);
    for (std::size_t j = 0; j < cfg.joint_names.size(); ++j) {
      std::size_t k = 0;
      while (k < m.name().size() && m.name()[k] != cfg.joint_names[j]) ++k;
      if (k >= m.name().size() || k >= m.position().size() || !std::isfinite(m.position()[k])) {
        return reject("JointState on " + cfg.joint_state_topic,
                      "no finite position for joint '" + cfg.joint_names[j] + "'");
      }
      pos[j] = m.position()[k];
      if (k < m.velocity().size() && std::isfinite(m.velocity()[k])) vel[j] = m.velocity()[k];
    }
    std::lock_guard lock(mutex);
    joint_positions = std::move(pos);
    joint_velocities = std::move(vel);
    state_stamp = to_seconds(m.header().stamp());
    have_state = true;
    ++stats.states;
  }

  void on_clock(const rosgraph_msgs::msg::Clock& m) {
    std::lock_guard lock(mutex);
    clock_s = to_seconds(m.clock());
    have_clock = true;
    clock_arrival = Clock::now();
    ++stats.clocks;
  }

  void on_instruction(const std_msgs::msg::String& m) {
    std::function<void(const std::string&)> handler;
    {
      std::lock_guard lock(mutex);
      ++stats.instructions;
      handler = instruction_handler;
    }
    if (!handler) return;
    try {
      handler(m.data());
    } catch (const std::exception& e) {
      log::warn("ros2: instruction on {} refused: {}", cfg.instruction_topic, e.what());
    }
  }

  void on_episode(const std_msgs::msg::String& m) {
    auto j = nlohmann::json::parse(m.data(), nullptr, /*allow_exceptions=*/false);
    if (!j.is_object()) return reject("episode status on " + cfg.episode_topic, "not JSON");
    std::lock_guard lock(mutex);
    if (ignore_done && !j.value("done", false)) ignore_done = false;
    episode = std::move(j);
  }

  void on_result(const std_msgs::msg::String& m) {
    auto j = nlohmann::json::parse(m.data(), nullptr, false);
    if (!j.is_object()) return reject("command result on " + cfg.command_result_topic, "not JSON");
    {
      std::lock_guard lock(mutex);
      last_result = std::move(j);
      ++results;
    }
    result_cv.notify_all();
  }

  void publish_action_locked(const std::vector<double>& action) {
    if (twist_mode()) {
      cmd_vel->publish(to_twist(action[0], action[1]));
    } else {
      trajectory_msgs::msg::JointTrajectory t;
      t.header().stamp(to_time_msg(now_locked()));
      t.joint_names(cfg.joint_names);
      trajectory_msgs::msg::JointTrajectoryPoint p;
      p.positions(action);
      builtin_interfaces::msg::Duration d;
      const double period = 1.0 / cfg.control_hz;
      d.sec(static_cast<std::int32_t>(std::floor(period)));
      d.nanosec(static_cast<std::uint32_t>((period - std::floor(period)) * 1e9));
      p.time_from_start(d);
      t.points({p});
      trajectory->publish(t);
    }
    ++stats.published;
  }

  std::vector<double> hold_locked() const {
    if (twist_mode()) return {0.0, 0.0};
    if (joint_positions.empty()) return std::vector<double>(cfg.joint_names.size(), 0.0);
    return joint_positions;
  }

  void stop_locked() {
    // Trajectory mode holds the last measured joints; with none measured there is nothing
    // safe to send, so nothing is sent.
    if (!twist_mode() && joint_positions.empty()) return;
    publish_action_locked(hold_locked());
  }
};

Ros2Robot::Ros2Robot(Ros2RobotConfig config)
    : config_(std::move(config)), impl_(std::make_unique<Impl>(config_)) {
  config_.validate();
  Impl& m = *impl_;
  m.participant = std::make_shared<Participant>(
      ParticipantOptions{config_.domain_id, config_.loopback_only, "vla_robot"});
  const QosProfile sensor = sensor_data_qos();
  const QosProfile reliable = default_qos();
  auto& p = m.participant;
  if (m.twist_mode()) {
    m.cmd_vel = std::make_unique<Writer<geometry_msgs::msg::TwistPubSubType>>(
        p, config_.cmd_vel_topic, reliable);
  } else {
    m.trajectory = std::make_unique<Writer<trajectory_msgs::msg::JointTrajectoryPubSubType>>(
        p, config_.joint_trajectory_topic, reliable);
  }
  if (!config_.command_topic.empty()) {
    m.command = std::make_unique<Writer<std_msgs::msg::StringPubSubType>>(p, config_.command_topic,
                                                                          reliable);
  }
  if (!config_.reset_topic.empty()) {
    m.reset =
        std::make_unique<Writer<std_msgs::msg::StringPubSubType>>(p, config_.reset_topic, reliable);
  }
  Impl* self = impl_.get();
  m.image_reader = std::make_unique<Reader<sensor_msgs::msg::ImagePubSubType>>(
      p, config_.image_topic, sensor, [self](const auto& msg) { self->on_image(msg); });
  if (!config_.compressed_image_topic.empty()) {
    m.compressed_reader = std::make_unique<Reader<sensor_msgs::msg::CompressedImagePubSubType>>(
        p, config_.compressed_image_topic, sensor,
        [self](const auto& msg) { self->on_compressed(msg); });
  }
  if (m.twist_mode()) {
    m.odom_reader = std::make_unique<Reader<nav_msgs::msg::OdometryPubSubType>>(
        p, config_.odom_topic, sensor, [self](const auto& msg) { self->on_odometry(msg); });
  } else {
    m.joint_reader = std::make_unique<Reader<sensor_msgs::msg::JointStatePubSubType>>(
        p, config_.joint_state_topic, sensor,
        [self](const auto& msg) { self->on_joint_state(msg); });
  }
  if (!config_.clock_topic.empty()) {
    m.clock_reader = std::make_unique<Reader<rosgraph_msgs::msg::ClockPubSubType>>(
        p, config_.clock_topic, QosProfile{false, 1, false, "clock"},
        [self](const auto& msg) { self->on_clock(msg); });
  }
  if (!config_.instruction_topic.empty()) {
    m.instruction_reader = std::make_unique<Reader<std_msgs::msg::StringPubSubType>>(
        p, config_.instruction_topic, reliable,
        [self](const auto& msg) { self->on_instruction(msg); });
  }
  if (!config_.episode_topic.empty()) {
    m.episode_reader = std::make_unique<Reader<std_msgs::msg::StringPubSubType>>(
        p, config_.episode_topic, reliable, [self](const auto& msg) { self->on_episode(msg); });
  }
  if (!config_.command_topic.empty()) {
    m.result_reader = std::make_unique<Reader<std_msgs::msg::StringPubSubType>>(
        p, config_.command_result_topic, reliable,
        [self](const auto& msg) { self->on_result(msg); });
  }
  log::info("ros2: robot on domain {} ({} mode), camera rt/{}, stale after {} s", config_.domain_id,
            config_.mode, config_.image_topic, config_.stale_timeout_s);
}

Ros2Robot::~Ros2Robot() {
  // Readers first: their callbacks touch the state the rest of Impl holds.
  Impl& m = *impl_;
  m.image_reader.reset();
  m.compressed_reader.reset();
  m.odom_reader.reset();
  m.joint_reader.reset();
  m.clock_reader.reset();
  m.instruction_reader.reset();
  m.episode_reader.reset();
  m.result_reader.reset();
}

Observation Ros2Robot::observe() {
  std::lock_guard lock(impl_->mutex);
  const Impl& m = *impl_;
  if (!m.image) {
    throw_invalid_argument("ros2: no camera frame yet on rt/" + config_.image_topic);
  }
  if (!m.have_state) throw_invalid_argument("ros2: no robot state yet");
  Observation obs;
  obs.images[config_.camera_name] = *m.image;
  if (m.twist_mode()) {
    obs.state = {m.planar.x, m.planar.y, m.planar.yaw, m.planar.v, m.planar.omega};
  } else {
    obs.state = m.joint_positions;
  }
  obs.time_s = m.image_stamp;
  return obs;
}

void Ros2Robot::apply(const std::vector<double>& action) {
  const std::size_t dim = impl_->twist_mode() ? 2 : config_.joint_names.size();
  if (action.size() != dim) {
    throw_invalid_argument("ros2 robot action needs " + std::to_string(dim) + " values, got " +
                           std::to_string(action.size()));
  }
  for (double a : action) {
    if (!std::isfinite(a)) throw_invalid_argument("ros2 robot action values must be finite");
  }
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  ++m.steps;
  const std::string stale = m.stale_reason_locked();
  m.stats.stale_reason = stale;
  if (!stale.empty()) {
    ++m.stats.stale_stops;
    if (stale.substr(0, 8) != m.last_stale_logged.substr(0, 8)) {
      log::warn("ros2: stopping the robot: {}", stale);
    }
    m.last_stale_logged = stale;
    m.stop_locked();
    return;
  }
  m.last_stale_logged.clear();
  m.publish_action_locked(action);
}

void Ros2Robot::stop() {
  std::lock_guard lock(impl_->mutex);
  impl_->stop_locked();
}

runtime::CommandOutcome Ros2Robot::execute_command(const std::string& json,
                                                   const runtime::CommandTick& tick) {
  runtime::CommandOutcome out;
  Impl& m = *impl_;
  if (!m.command) {
    out.reason = "this robot takes no JSON commands (ros2.command_topic is empty)";
    return out;
  }
  std::int64_t before = 0;
  double start = 0.0;
  {
    std::lock_guard lock(m.mutex);
    before = m.results;
    start = m.now_locked();
  }
  m.command->publish(to_string_msg(json));
  const auto period = std::chrono::duration<double>(control_period_s());
  const auto wall_start = Clock::now();
  for (;;) {
    std::unique_lock lock(m.mutex);
    if (m.result_cv.wait_for(lock, period, [&] { return m.results > before; })) {
      const nlohmann::json& r = m.last_result;
      out.executed = r.value("executed", false);
      out.completed = r.value("completed", false);
      out.aborted = r.value("aborted", false);
      out.collision = r.value("collision", false);
      out.timed_out = r.value("timed_out", false);
      out.reason = r.value("reason", std::string());
      out.control_steps = r.value("control_steps", 0);
      out.duration_s = r.value("duration_s", 0.0);
      return out;
    }
    const double elapsed = m.now_locked() - start;
    const double wall = std::chrono::duration<double>(Clock::now() - wall_start).count();
    lock.unlock();
    if (elapsed > config_.command_timeout_s || wall > 2 * config_.command_timeout_s) {
      m.command->publish(to_string_msg(""));  // abort, in case it is still running
      out.executed = true;
      out.timed_out = true;
      out.reason = "no command result on rt/" + config_.command_result_topic + " within " +
                   std::to_string(config_.command_timeout_s) + " s";
      return out;
    }
    if (tick && !tick(status())) {
      m.command->publish(to_string_msg(""));
      out.executed = true;
      out.aborted = true;
      out.reason = "aborted";
      return out;
    }
  }
}

runtime::RobotStatus Ros2Robot::status() const {
  std::lock_guard lock(impl_->mutex);
  const Impl& m = *impl_;
  runtime::RobotStatus s;
  s.time_s = m.now_locked();
  if (m.twist_mode()) {
    s.state = {m.planar.x, m.planar.y, m.planar.yaw, m.planar.v, m.planar.omega};
    s.position = {m.planar.x, m.planar.y};
    s.velocity = {m.planar.v, m.planar.omega};
  } else {
    s.state = m.joint_positions;
    s.velocity = m.joint_velocities;
  }
  s.steps = m.steps;
  if (m.episode.is_object()) {
    s.collision = m.episode.value("collision", false);
    s.episode_done = !m.ignore_done && m.episode.value("done", false);
    s.success = s.episode_done && m.episode.value("success", false);
    s.steps = m.episode.value("steps", m.steps);
    s.target = m.episode.value("target", std::string());
  }
  return s;
}

void Ros2Robot::reset(std::uint64_t seed, const std::string& target) {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->steps = 0;
    impl_->path.clear();
    impl_->ignore_done = true;
  }
  if (impl_->reset) {
    impl_->reset->publish(to_string_msg(nlohmann::json{{"seed", seed}, {"target", target}}.dump()));
  }
}

nlohmann::json Ros2Robot::scene() const {
  std::lock_guard lock(impl_->mutex);
  const Impl& m = *impl_;
  nlohmann::json j = nlohmann::json::object();
  if (m.episode.is_object() && m.episode.contains("scene") && m.episode["scene"].is_object()) {
    j = m.episode["scene"];  // the robot's own map data (`vla ros2-sim` sends the world's)
  }
  j["robot"] = "ros2";
  if (m.twist_mode() && m.have_state) {
    j["pose"] = {{"x", m.planar.x}, {"y", m.planar.y}, {"yaw", m.planar.yaw}};
    j["path"] = nlohmann::json::array();
    for (const auto& [x, y] : m.path) j["path"].push_back({x, y});
  }
  return j;
}

runtime::ActionLimits Ros2Robot::limits() const {
  runtime::ActionLimits l;
  const auto& c = config_;
  if (impl_->twist_mode()) {
    l.names = {"v", "omega"};
    l.min = {-c.max_linear_mps, -c.max_angular_rps};
    l.max = {c.max_linear_mps, c.max_angular_rps};
    l.max_velocity = {c.max_linear_accel, c.max_angular_accel};
    l.max_acceleration = {c.jerk_limit, c.jerk_limit};
    l.max_step = {runtime::kUnlimited, runtime::kUnlimited};
    return l;
  }
  const std::size_t n = c.joint_names.size();
  auto or_default = [n](const std::vector<double>& v, double d) {
    return v.empty() ? std::vector<double>(n, d) : v;
  };
  l.names = c.joint_names;
  l.min = or_default(c.joint_min, -runtime::kUnlimited);
  l.max = or_default(c.joint_max, runtime::kUnlimited);
  l.max_velocity = or_default(c.joint_max_velocity, 1.0);
  l.max_acceleration = or_default(c.joint_max_acceleration, 4.0);
  l.max_step = std::vector<double>(n, runtime::kUnlimited);
  return l;
}

std::vector<double> Ros2Robot::hold_action() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->hold_locked();
}

void Ros2Robot::set_instruction_handler(std::function<void(const std::string&)> handler) {
  std::lock_guard lock(impl_->mutex);
  impl_->instruction_handler = std::move(handler);
}

bool Ros2Robot::wait_for_subscribers(std::chrono::milliseconds timeout) const {
  // The writers are fixed after construction, so no lock is needed to reach them.
  const Impl& m = *impl_;
  const auto deadline = Clock::now() + timeout;
  auto left = [&] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
  };
  const bool action =
      m.twist_mode() ? m.cmd_vel->wait_matched(1, left()) : m.trajectory->wait_matched(1, left());
  return action && (!m.command || m.command->wait_matched(1, left())) &&
         (!m.reset || m.reset->wait_matched(1, left()));
}

Ros2RobotStats Ros2Robot::stats() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

double Ros2Robot::robot_time_s() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->now_locked();
}

}  // namespace vla::ros2
