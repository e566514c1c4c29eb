#include "vla/runtime/sim_robot.h"

#include <algorithm>
#include <cmath>

#include "vla/core/error.h"
#include "vla/sim/registry.h"
#include "vla/sim/world.h"

namespace vla::runtime {

void SimRobotConfig::validate() const {
  if (image_width < 8 || image_width > 640 || image_height < 8 || image_height > 480) {
    throw_bad_config("robot.image_width must be in [8, 640] and robot.image_height in [8, 480]");
  }
  if (!(control_hz > 0) || !(physics_hz == 0 || physics_hz >= 200)) {
    throw_bad_config(
        "robot.control_hz must be > 0 and robot.physics_hz >= 200 (or 0, the world's default)");
  }
  const double ratio = physics_hz / control_hz;
  if (physics_hz > 0 && std::abs(ratio - std::round(ratio)) > 1e-9) {
    throw_bad_config("robot.physics_hz must be a whole multiple of robot.control_hz");
  }
  if (max_steps < 1) throw_bad_config("robot.max_steps must be >= 1");
  if (!(jerk_limit > 0)) throw_bad_config("robot.jerk_limit must be > 0");
  if (!(workspace_margin_m >= 0)) throw_bad_config("robot.workspace_margin_m must be >= 0");
}

SimRobot::SimRobot(SimRobotConfig config, std::uint64_t seed, const std::string& target)
    : SimRobot(sim::find_world(sim::world_names().front()), std::move(config), seed, target) {}

SimRobot::SimRobot(const sim::World& world, SimRobotConfig config, std::uint64_t seed,
                   const std::string& target)
    : world_(world), config_(std::move(config)) {
  config_.validate();
  try {
    world_.check_optional_cameras(config_.extra_cameras);
  } catch (const Error& e) {
    throw_bad_config(std::string("robot.extra_cameras: ") + e.what());
  }
  sim::EnvOptions o;
  o.image_width = config_.image_width;
  o.image_height = config_.image_height;
  o.control_hz = config_.control_hz;
  o.physics_hz = config_.physics_hz;
  o.render = false;  // stepping stays cheap; observe() renders on demand
  o.max_steps = config_.max_steps;
  o.extra_cameras = config_.extra_cameras;
  o.speech_bank = config_.speech_bank;
  o.controller = config_.controller;
  env_ = world_.make_env(o);
  reset(seed, target);
}

SimRobot::~SimRobot() = default;

void SimRobot::reset(std::uint64_t seed, const std::string& target) {
  sim::TaskSpec task;
  task.target = target.empty() ? world_.default_target() : target;
  task.action_interface = world_.features().actions.front().interface;
  task.max_steps = config_.max_steps;
  world_.check_target(task.target);
  std::lock_guard lock(mutex_);
  env_->reset(seed, task);
  seed_ = seed;
  collision_ = done_ = success_ = policy_stopped_ = false;
}

Observation SimRobot::observe() {
  std::lock_guard lock(mutex_);
  Observation obs = env_->observe();  // state and time; the env itself does not render
  for (const auto& cam : world_.rendered_cameras(config_.extra_cameras)) {
    obs.images[cam.name] = env_->render_camera(cam.name, config_.image_width, config_.image_height);
  }
  return obs;
}

void SimRobot::step_locked(const std::vector<double>& action) {
  if (done_) return;
  const sim::StepResult r = env_->step(sim::Action::vector(action));
  collision_ = r.collision;
  success_ = r.success;
  done_ = r.done;
}

void SimRobot::apply(const std::vector<double>& action) {
  const sim::ActionSpace& space = world_.features().actions.front();
  if (static_cast<int>(action.size()) != space.dim()) {
    std::string names;
    for (const auto& n : space.names) names += (names.empty() ? "" : ", ") + n;
    throw_invalid_argument(world_.name() + " robot action needs " + std::to_string(space.dim()) +
                           " values [" + names + "], got " + std::to_string(action.size()));
  }
  if (!std::all_of(action.begin(), action.end(), [](double v) { return std::isfinite(v); })) {
    throw_invalid_argument(world_.name() + " robot action values must be finite");
  }
  std::lock_guard lock(mutex_);
  step_locked(action);
}

void SimRobot::stop() {
  std::lock_guard lock(mutex_);
  // At rest the world is left alone, so a latched stop does not spend the episode budget.
  if (world_.motion(*env_).at_rest) return;
  step_locked(world_.hold_action(*env_));
}

CommandOutcome SimRobot::execute_command(const std::string& json, const CommandTick& tick) {
  CommandOutcome out;
  std::unique_ptr<sim::CommandRunner> runner = world_.make_command_runner();
  if (!runner) {
    out.reason = "the " + world_.name() + " world takes no text commands";
    return out;
  }
  double start_time = 0.0;
  {
    std::lock_guard lock(mutex_);
    const std::string refused = runner->start(json, *env_);
    if (!refused.empty()) {
      out.reason = refused;
      return out;
    }
    if (done_) {
      out.reason = "the episode is over";
      return out;
    }
    out.executed = true;
    if (runner->is_stop()) {
      // Seed 001: "move 0" is the policy saying it has arrived.
      policy_stopped_ = true;
      done_ = true;
      success_ = env_->success();
      out.completed = true;
      return out;
    }
    start_time = env_->observe().time_s;
  }
  // One control period per lock, so observers (camera stream, status) interleave.
  for (;;) {
    RobotStatus st;
    {
      std::lock_guard lock(mutex_);
      step_locked(runner->next(*env_).values);
      ++out.control_steps;
      st = status_locked();
      out.duration_s = st.time_s - start_time;
    }
    if (st.collision) {
      out.collision = true;
      out.reason = "collision";
      break;
    }
    if (runner->finished()) {
      out.completed = true;
      break;
    }
    if (st.episode_done) {
      out.reason = "the episode ended";
      break;
    }
    if (out.duration_s > runner->max_duration_s()) {
      out.timed_out = true;
      out.reason = "the command ran past " + std::to_string(runner->max_duration_s()) + " s";
      break;
    }
    if (tick && !tick(st)) {
      out.aborted = true;
      out.reason = "aborted";
      break;
    }
  }
  // Brake to rest within the drive's limits before handing back: the world's drive lags the
  // command controller's setpoint by its acceleration limit, even at a completed goal. One
  // period per lock, as above.
  for (int i = 0; i < 100; ++i) {
    std::lock_guard lock(mutex_);
    if (done_ || world_.motion(*env_).at_rest) break;
    step_locked(world_.hold_action(*env_));
  }
  return out;
}

RobotStatus SimRobot::status_locked() const {
  RobotStatus s;
  const Observation obs = env_->observe();
  const sim::Motion m = world_.motion(*env_);
  s.time_s = obs.time_s;
  s.state = obs.state;
  s.position = m.position;
  s.velocity = m.velocity;
  s.collision = collision_;
  s.episode_done = done_;
  s.success = success_;
  s.steps = env_->steps();
  s.target = env_->task().target;
  const sim::Judgement j = world_.judge(*env_, sim::ArrivalTolerance{});
  s.reached = j.success ? s.target : j.other_target;
  return s;
}

std::vector<std::array<double, 3>> SimRobot::predicted_path(
    const std::vector<std::vector<double>>& rows, double dt_s) const {
  std::lock_guard lock(mutex_);
  return world_.predicted_path(*env_, rows, dt_s);
}

RobotStatus SimRobot::status() const {
  std::lock_guard lock(mutex_);
  return status_locked();
}

ActionLimits SimRobot::limits() const {
  std::lock_guard lock(mutex_);
  const sim::ActionSpace& space = world_.features().actions.front();
  ActionLimits l;
  l.names = space.names;
  l.min = space.min;
  l.max = space.max;
  l.max_velocity = space.max_rate;
  // The world's own limit on the rate's change where it has one, else the configured jerk.
  for (double a : space.max_rate_change) {
    l.max_acceleration.push_back(std::isfinite(a) ? a : config_.jerk_limit);
  }
  l.max_step.assign(space.names.size(), kUnlimited);
  const sim::Workspace w = world_.workspace(*env_);
  const double margin = config_.workspace_margin_m;
  for (std::size_t i = 0; i < w.min.size() && i < w.max.size(); ++i) {
    l.workspace_min.push_back(w.min[i] + margin);
    l.workspace_max.push_back(w.max[i] - margin);
  }
  if (world_.features().takes(sim::ActionInterface::kJsonCommand)) {
    const sim::ActionSpace& cmd = world_.features().action(sim::ActionInterface::kJsonCommand);
    l.max_command_distance_m = cmd.max[0];
    l.max_command_angle_deg = cmd.max[1];
  }
  return l;
}

std::vector<double> SimRobot::hold_action() const {
  std::lock_guard lock(mutex_);
  return world_.hold_action(*env_);
}

AudioClip SimRobot::audio() const {
  std::lock_guard lock(mutex_);
  if (!world_.features().audio) return {};
  return env_->observe().audio;  // state and the microphone: the env does not render
}

void SimRobot::play_sound(const std::string& kind, double gain) {
  std::lock_guard lock(mutex_);
  env_->inject_sound(kind, gain);
}

nlohmann::json SimRobot::scene() const {
  std::lock_guard lock(mutex_);
  nlohmann::json j = world_.scene(*env_);
  j["seed"] = seed_;
  j["done"] = done_;
  j["success"] = success_;
  j["collision"] = collision_;
  return j;
}

Image SimRobot::map_image(double pixels_per_metre) const {
  std::lock_guard lock(mutex_);
  return world_.map_image(*env_, pixels_per_metre);
}

std::string SimRobot::task_instruction() const {
  std::lock_guard lock(mutex_);
  return env_->task().instruction;
}

}  // namespace vla::runtime
