#include "vla/runtime/sim_robot.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "vla/core/error.h"
#include "vla/sim/drive_controller.h"
#include "vla/sim/nav_command.h"
#include "vla/sim/worlds/nav/nav_env.h"
#include "vla/sim/worlds/nav/nav_layout.h"
#include "vla/sim/worlds/nav/nav_model.h"
#include "vla/sim/worlds/nav/top_down_map.h"

namespace vla::runtime {
namespace {

constexpr double kAtRest = 1e-6;  // |v|, |omega| under this: the base stands still
constexpr std::size_t kMaxScenePath = 400;

nlohmann::json rect_json(const sim::nav::Rect& r) {
  return {{"x0", r.x0()}, {"y0", r.y0()}, {"x1", r.x1()}, {"y1", r.y1()}};
}

}  // namespace

void SimRobotConfig::validate() const {
  if (image_width < 8 || image_width > 640 || image_height < 8 || image_height > 480) {
    throw_bad_config("robot.image_width must be in [8, 640] and robot.image_height in [8, 480]");
  }
  if (!(control_hz > 0) || !(physics_hz >= 200)) {
    throw_bad_config("robot.control_hz must be > 0 and robot.physics_hz >= 200");
  }
  const double ratio = physics_hz / control_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9) {
    throw_bad_config("robot.physics_hz must be a whole multiple of robot.control_hz");
  }
  if (max_steps < 1) throw_bad_config("robot.max_steps must be >= 1");
  if (!(jerk_limit > 0)) throw_bad_config("robot.jerk_limit must be > 0");
  if (!(workspace_margin_m >= 0)) throw_bad_config("robot.workspace_margin_m must be >= 0");
}

SimRobot::SimRobot(SimRobotConfig config, std::uint64_t seed, const std::string& target)
    : config_(std::move(config)) {
  config_.validate();
  sim::nav::NavConfig nav;
  nav.image_width = config_.image_width;
  nav.image_height = config_.image_height;
  nav.control_hz = config_.control_hz;
  nav.physics_hz = config_.physics_hz;
  nav.render = false;  // stepping stays cheap; observe() renders on demand
  nav.render_depth = false;
  nav.max_twist_steps = config_.max_steps;
  env_ = std::make_unique<sim::nav::NavEnv>(nav);
  reset(seed, target);
}

SimRobot::~SimRobot() = default;

void SimRobot::reset(std::uint64_t seed, const std::string& target) {
  sim::TaskSpec task;
  task.target = target;
  task.action_interface = sim::ActionInterface::kTwist;
  task.max_steps = config_.max_steps;
  std::lock_guard lock(mutex_);
  env_->reset(seed, task);  // validates the target name
  seed_ = seed;
  collision_ = done_ = success_ = policy_stopped_ = false;
}

Observation SimRobot::observe() {
  std::lock_guard lock(mutex_);
  Observation obs = env_->observe();  // state and time; no renderer in the env
  obs.images["front"] =
      env_->render_camera(sim::nav::kFrontCamera, config_.image_width, config_.image_height);
  return obs;
}

void SimRobot::step_locked(double v, double omega) {
  if (done_) return;
  const sim::StepResult r = env_->step(sim::Action::twist(v, omega));
  collision_ = r.info.value("collision", false);
  success_ = r.info.value("success", false);
  done_ = r.done;
}

void SimRobot::apply(const std::vector<double>& action) {
  if (action.size() != 2) {
    throw_invalid_argument("nav robot action needs 2 values [v, omega], got " +
                           std::to_string(action.size()));
  }
  if (!std::isfinite(action[0]) || !std::isfinite(action[1])) {
    throw_invalid_argument("nav robot action values must be finite");
  }
  std::lock_guard lock(mutex_);
  step_locked(action[0], action[1]);
}

void SimRobot::stop() {
  std::lock_guard lock(mutex_);
  const Observation obs = env_->observe();
  // At rest the world is left alone, so a latched stop does not spend the episode budget.
  if (std::abs(obs.state[3]) < kAtRest && std::abs(obs.state[4]) < kAtRest) return;
  step_locked(0.0, 0.0);
}

CommandOutcome SimRobot::execute_command(const std::string& json, const CommandTick& tick) {
  CommandOutcome out;
  const double period = control_period_s();
  sim::DriveController controller;
  double max_command_s = 0.0;
  double start_time = 0.0;
  {
    std::lock_guard lock(mutex_);
    const sim::NavCommandParse parsed = sim::parse_nav_command(json, env_->config().command_limits);
    if (!parsed.command) {
      out.reason = parsed.reason;
      return out;
    }
    if (done_) {
      out.reason = "the episode is over";
      return out;
    }
    out.executed = true;
    const sim::NavCommand& cmd = *parsed.command;
    if (cmd.is_stop()) {
      // Seed 001: "move 0" is the policy saying it has arrived.
      policy_stopped_ = true;
      done_ = true;
      success_ = env_->success();
      out.completed = true;
      return out;
    }
    controller = sim::DriveController(env_->config().drive);
    controller.start(cmd, env_->robot_pose());
    max_command_s = env_->config().max_command_s;
    start_time = env_->observe().time_s;
  }
  // One control period per lock, so observers (camera stream, status) interleave.
  for (;;) {
    RobotStatus st;
    {
      std::lock_guard lock(mutex_);
      const sim::Twist twist = controller.update_command(env_->robot_pose(), period);
      step_locked(twist.v, twist.omega);
      ++out.control_steps;
      st = status_locked();
      out.duration_s = st.time_s - start_time;
    }
    if (st.collision) {
      out.collision = true;
      out.reason = "collision";
      break;
    }
    if (controller.finished()) {
      out.completed = true;
      break;
    }
    if (st.episode_done) {
      out.reason = "the episode ended";
      break;
    }
    if (out.duration_s > max_command_s) {
      out.timed_out = true;
      out.reason = "the command ran past " + std::to_string(max_command_s) + " s";
      break;
    }
    if (tick && !tick(st)) {
      out.aborted = true;
      out.reason = "aborted";
      break;
    }
  }
  {
    // Brake to rest within the drive's limits before handing back: the world's drive lags the
    // command controller's setpoint by its acceleration limit, even at a completed goal.
    for (int i = 0; i < 100; ++i) {
      std::lock_guard lock(mutex_);
      const Observation obs = env_->observe();
      if (done_ || (std::abs(obs.state[3]) < kAtRest && std::abs(obs.state[4]) < kAtRest)) break;
      step_locked(0.0, 0.0);
    }
  }
  return out;
}

RobotStatus SimRobot::status_locked() const {
  RobotStatus s;
  const Observation obs = env_->observe();
  s.time_s = obs.time_s;
  s.state = obs.state;
  s.position = {obs.state[0], obs.state[1]};
  s.velocity = {obs.state[3], obs.state[4]};
  s.collision = collision_;
  s.episode_done = done_;
  s.success = success_;
  s.steps = env_->steps();
  s.target = env_->task().target;
  return s;
}

RobotStatus SimRobot::status() const {
  std::lock_guard lock(mutex_);
  return status_locked();
}

ActionLimits SimRobot::limits() const {
  std::lock_guard lock(mutex_);
  const sim::DriveLimits& d = env_->config().drive;
  ActionLimits l;
  l.names = {"v", "omega"};
  l.min = {-d.max_speed_mps, -d.max_yaw_rate_rps};
  l.max = {d.max_speed_mps, d.max_yaw_rate_rps};
  l.max_velocity = {d.max_accel_mps2, d.max_yaw_accel_rps2};
  l.max_acceleration = {config_.jerk_limit, config_.jerk_limit};
  l.max_step = {kUnlimited, kUnlimited};
  const sim::nav::Rect& b = env_->room().bounds;
  const double m = config_.workspace_margin_m;
  l.workspace_min = {b.x0() + m, b.y0() + m};
  l.workspace_max = {b.x1() - m, b.y1() - m};
  l.max_command_distance_m = env_->config().command_limits.max_distance_m;
  l.max_command_angle_deg = env_->config().command_limits.max_angle_deg;
  return l;
}

nlohmann::json SimRobot::scene() const {
  std::lock_guard lock(mutex_);
  const sim::nav::Layout& layout = sim::nav::ward_layout();
  nlohmann::json j;
  j["world"] = "nav";
  j["seed"] = seed_;
  j["target"] = env_->task().target;
  j["instruction"] = env_->task().instruction;
  j["ward"] = rect_json(layout.outer);
  j["room"] = {{"name", env_->room().name}, {"bounds", rect_json(env_->room().bounds)}};
  j["walls"] = nlohmann::json::array();
  for (const auto& w : layout.walls) {
    j["walls"].push_back({{"cx", w.cx}, {"cy", w.cy}, {"hx", w.hx}, {"hy", w.hy}});
  }
  j["objects"] = nlohmann::json::array();
  for (const auto& o : env_->objects()) {
    if (!o.present) continue;
    j["objects"].push_back({{"name", o.name},
                            {"x", o.x},
                            {"y", o.y},
                            {"yaw", o.yaw},
                            {"half_x", o.half_x},
                            {"half_y", o.half_y},
                            {"circle", o.circle},
                            {"goal", o.name == env_->task().target}});
  }
  // The path, thinned evenly to a size a browser redraws cheaply; the last pose always kept.
  const auto& path = env_->path();
  j["path"] = nlohmann::json::array();
  const std::size_t stride = std::max<std::size_t>(1, path.size() / kMaxScenePath + 1);
  for (std::size_t i = 0; i < path.size(); i += stride) {
    j["path"].push_back({path[i].x, path[i].y});
  }
  if (!path.empty() && (path.size() - 1) % stride != 0) {
    j["path"].push_back({path.back().x, path.back().y});
  }
  const sim::Pose2 pose = env_->robot_pose();
  j["pose"] = {{"x", pose.x}, {"y", pose.y}, {"yaw", pose.yaw}};
  j["steps"] = env_->steps();
  j["done"] = done_;
  j["success"] = success_;
  j["collision"] = collision_;
  return j;
}

Image SimRobot::map_image(double pixels_per_metre) const {
  std::lock_guard lock(mutex_);
  return sim::nav::draw_top_down_map(*env_, pixels_per_metre);
}

std::string SimRobot::task_instruction() const {
  std::lock_guard lock(mutex_);
  return env_->task().instruction;
}

}  // namespace vla::runtime
