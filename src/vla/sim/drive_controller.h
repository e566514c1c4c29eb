// DriveController: the low-level controller of a differential-drive base. It turns a JsonCommand
// (drive d metres / turn a radians) or a requested twist into a body twist setpoint at the
// physics rate, within velocity and acceleration limits (trapezoidal profiles with feedback on
// the measured pose, so the robot stops where the command says, not where open-loop timing
// would leave it).
#pragma once

#include "vla/core/json_command.h"

namespace vla::sim {

struct DriveLimits {
  double max_speed_mps = 0.5;  // forward speed
  double max_accel_mps2 = 1.0;
  double max_yaw_rate_rps = 1.5;    // rad/s
  double max_yaw_accel_rps2 = 4.0;  // rad/s^2
};

// Planar pose, world frame: metres and radians (yaw CCW from +x).
struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

// Body twist: v forward (m/s), omega CCW (rad/s).
struct Twist {
  double v = 0.0, omega = 0.0;
};

class DriveController {
 public:
  explicit DriveController(const DriveLimits& limits = DriveLimits{}) : limits_(limits) {}

  // Starts executing `command` from `pose`. The current twist setpoint carries over so a new
  // command never jerks the base.
  void start(const JsonCommand& command, const Pose2& pose);
  // Twist setpoint for the next physics step of length dt; call once per step with the
  // measured pose.
  Twist update_command(const Pose2& pose, double dt);
  bool finished() const { return finished_; }

  // Continuous interface: moves the setpoint toward `desired` within the acceleration limits.
  Twist update_twist(const Twist& desired, double dt);

  // Collision or reset: the setpoint drops to zero at once.
  void halt();
  const Twist& setpoint() const { return setpoint_; }
  const DriveLimits& limits() const { return limits_; }

 private:
  Twist limit(const Twist& desired, double dt) const;

  DriveLimits limits_;
  JsonCommand command_;
  Pose2 start_;
  double yaw_travelled_ = 0.0;  // unwrapped yaw change since start
  double last_yaw_ = 0.0;
  bool finished_ = true;
  Twist setpoint_;
};

// Wraps an angle to (-pi, pi].
double wrap_angle(double radians);

}  // namespace vla::sim
