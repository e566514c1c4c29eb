// Robot: what the runtime drives — the simulator now (sim_robot.h), a ROS 2 robot later.
//
// Units are SI and radians. An action is one control period's command vector (its layout is the
// robot's: the nav base takes a body twist [v m/s, omega rad/s]). JSON-command robots also run
// seed-001 commands through execute_command(). Nothing here assumes a simulator: time comes
// from the robot's own clock and scene() is free-form map data for user interfaces.
//
// Thread-safety: every method may be called from any thread; an implementation serializes
// internally (the executor observes from its inference thread while its control thread applies,
// and HTTP handlers read status() and scene()).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vla/core/observation.h"

namespace vla::runtime {

inline constexpr double kUnlimited = std::numeric_limits<double>::infinity();

// What the safety layer enforces on continuous actions, per action dimension. The action value
// is the "position" of the command in its own units; its first and second time derivatives are
// limited by max_velocity and max_acceleration (for a joint-position arm these are joint
// position/velocity/acceleration; for the twist base they are speed, acceleration and jerk).
// Use kUnlimited for "no limit". Workspace bounds apply to RobotStatus::position.
struct ActionLimits {
  std::vector<std::string> names;                    // per dimension, for messages ("v", "omega")
  std::vector<double> min, max;                      // action value bounds
  std::vector<double> max_velocity;                  // |da/dt|, units per second
  std::vector<double> max_acceleration;              // |d²a/dt²|, units per second²
  std::vector<double> max_step;                      // |a_k - a_{k-1}| per control tick
  std::vector<double> workspace_min, workspace_max;  // on RobotStatus::position (metres)
  // JSON commands (seed 001): longer moves / larger turns are clamped to these.
  double max_command_distance_m = 5.0;
  double max_command_angle_deg = 180.0;

  int dim() const { return static_cast<int>(min.size()); }
  // Throws vla::Error (invalid argument) when sizes disagree or a bound is NaN / inverted.
  void validate() const;
};

struct RobotStatus {
  double time_s = 0.0;           // robot clock, seconds since reset
  std::vector<double> state;     // as Observation::state (nav: x, y, yaw, v, omega)
  std::vector<double> position;  // workspace coordinates (nav: x, y in metres, world frame)
  std::vector<double> velocity;  // nav: v m/s, omega rad/s (the drive's setpoint)
  bool collision = false;        // contact during the last apply / command
  bool fallen = false;           // legged or tipping robots; the nav base never falls
  bool episode_done = false;     // success, budget spent, or the policy stopped
  bool success = false;
  int steps = 0;       // control periods since reset
  std::string target;  // task target, "" when the robot has none
  // The object the robot is at now by the world's success rule (sim::World::judge): the target
  // when the rule holds, else another object it stands at (nav: within reach and facing it),
  // else "". Robots that cannot judge (a real robot) leave it "".
  std::string reached;
};

struct CommandOutcome {
  bool executed = false;   // the command parsed and started
  bool completed = false;  // it ran to its end (not aborted, not cut off, no collision)
  bool aborted = false;    // the tick callback asked to stop
  bool collision = false;
  bool timed_out = false;
  std::string reason;  // why it did not execute or complete
  int control_steps = 0;
  double duration_s = 0.0;  // robot time the command took
};

// Called after every control period of a running command with the robot's status; returning
// false aborts the command (the robot stops). The executor paces commands in real time and
// checks the e-stop here.
using CommandTick = std::function<bool(const RobotStatus&)>;

class Robot {
 public:
  virtual ~Robot() = default;

  // The current observation: cameras (may render), state, robot time. Instruction: the task's,
  // which callers usually overwrite with the user's.
  virtual Observation observe() = 0;
  // Executes one control period of `action` (size limits().dim()). A simulator advances by one
  // period. Throws vla::Error on a wrong size or non-finite values (the safety layer never
  // sends those).
  virtual void apply(const std::vector<double>& action) = 0;
  // JSON-command robots: runs a seed-001 command to completion (or until `tick` says stop).
  // A malformed command is not an exception: executed = false with the reason.
  virtual CommandOutcome execute_command(const std::string& json, const CommandTick& tick) = 0;
  // Brakes for one control period (call it every period while stopped); the robot decelerates
  // within its own limits. A real robot may latch its brake instead.
  virtual void stop() = 0;
  virtual RobotStatus status() const = 0;
  // New episode: world and task drawn from `seed`; `target` is world-specific ("medkit").
  virtual void reset(std::uint64_t seed, const std::string& target) = 0;
  // World-specific map data for user interfaces (nav: room bounds, objects, path, pose).
  virtual nlohmann::json scene() const = 0;
  virtual ActionLimits limits() const = 0;
  // The action that keeps the robot where it is (twist base: zeros; a position-controlled arm:
  // its current joint positions). Rate limits start from it after a reset or a stop.
  virtual std::vector<double> hold_action() const = 0;
  // Seconds one apply() covers.
  virtual double control_period_s() const = 0;
  // True when the robot's time is its own (a simulator stepped by apply()), so the executor may
  // run it faster than real time (Executor::set_faster_than_real_time). A real robot, or one
  // behind a bridge whose clock runs on its own, must say false.
  virtual bool simulated() const { return false; }
  // The robot's microphone: the last second it heard (Observation::audio's window), empty when
  // it has none (or the episode has none: tabletop outside the bell family).
  virtual AudioClip audio() const { return {}; }
  // Plays a sound of `kind` (an audio::SoundKind name: "bell", "piano", …) at `gain` in (0, 1]
  // into the robot's surroundings now, for a simulated microphone (sim::Env::inject_sound).
  // Throws vla::Error: kUnsupported when the robot cannot (a real robot, a world without
  // sound), kInvalidArgument for an unknown kind (listing the known ones) or gain.
  virtual void play_sound(const std::string& kind, double gain);
  // Where the robot would be after each row of a chunk (`dt_s` apart) from its current state:
  // sim::World::predicted_path for a simulated robot; empty where the robot cannot say.
  virtual std::vector<std::array<double, 3>> predicted_path(
      const std::vector<std::vector<double>>& rows, double dt_s) const {
    return {};
  }
};

}  // namespace vla::runtime
