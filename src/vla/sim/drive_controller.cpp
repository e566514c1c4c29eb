#include "vla/sim/drive_controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vla::sim {
namespace {

constexpr double kDistanceTolerance = 0.002;  // m
constexpr double kAngleTolerance = 0.002;     // rad
constexpr double kHeadingGain = 4.0;          // 1/s, holds the start heading while driving

double move_toward(double current, double target, double max_delta) {
  return current + std::clamp(target - current, -max_delta, max_delta);
}

// Fastest speed from which a stop within `remaining` is still possible at `accel`.
double braking_speed(double remaining, double accel, double max_speed) {
  return std::copysign(std::min(max_speed, std::sqrt(2.0 * accel * std::abs(remaining))),
                       remaining);
}

}  // namespace

double wrap_angle(double radians) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double r = std::fmod(radians + std::numbers::pi, kTwoPi);
  if (r <= 0.0) r += kTwoPi;
  return r - std::numbers::pi;
}

void DriveController::start(const JsonCommand& command, const Pose2& pose) {
  command_ = command;
  start_ = pose;
  yaw_travelled_ = 0.0;
  last_yaw_ = pose.yaw;
  finished_ = false;
}

void DriveController::halt() {
  setpoint_ = Twist{};
  finished_ = true;
}

Twist DriveController::limit(const Twist& desired, double dt) const {
  Twist out;
  const double v = std::clamp(desired.v, -limits_.max_speed_mps, limits_.max_speed_mps);
  const double w = std::clamp(desired.omega, -limits_.max_yaw_rate_rps, limits_.max_yaw_rate_rps);
  out.v = move_toward(setpoint_.v, v, limits_.max_accel_mps2 * dt);
  out.omega = move_toward(setpoint_.omega, w, limits_.max_yaw_accel_rps2 * dt);
  return out;
}

Twist DriveController::update_twist(const Twist& desired, double dt) {
  setpoint_ = limit(desired, dt);
  return setpoint_;
}

Twist DriveController::update_command(const Pose2& pose, double dt) {
  if (finished_) return update_twist(Twist{}, dt);
  yaw_travelled_ += wrap_angle(pose.yaw - last_yaw_);
  last_yaw_ = pose.yaw;

  Twist desired;
  bool at_goal = false;
  if (command_.kind == JsonCommand::Kind::kMove) {
    const double travelled =
        (pose.x - start_.x) * std::cos(start_.yaw) + (pose.y - start_.y) * std::sin(start_.yaw);
    const double remaining = command_.distance_m - travelled;
    // Braking must anticipate one step of setpoint lag, hence the small margin on accel.
    desired.v = braking_speed(remaining, 0.9 * limits_.max_accel_mps2, limits_.max_speed_mps);
    desired.omega = kHeadingGain * wrap_angle(start_.yaw - pose.yaw);
    at_goal = std::abs(remaining) < kDistanceTolerance;
  } else {
    const double remaining = command_.signed_angle_rad() - yaw_travelled_;
    desired.omega =
        braking_speed(remaining, 0.9 * limits_.max_yaw_accel_rps2, limits_.max_yaw_rate_rps);
    at_goal = std::abs(remaining) < kAngleTolerance;
  }
  if (at_goal) {
    finished_ = true;
    setpoint_ = Twist{};
    return setpoint_;
  }
  setpoint_ = limit(desired, dt);
  return setpoint_;
}

}  // namespace vla::sim
