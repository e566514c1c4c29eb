// What the low-level controller is asked to do during one training or test episode: a sequence
// of locomotion commands and, on top, the upper-body motion that disturbs it (seed 004's LMO
// curriculum: random upper-body poses in phase 1, replayed structured arm motions in phase 2).
#pragma once

#include <array>
#include <cstdint>

#include "vla/core/rng.h"
#include "vla/sim/worlds/loco/loco_robot.h"

namespace vla::sim::loco {

// The seed's discrete interface: flags in {-1, 0, 1} and a stance height.
struct LocoCommand {
  int forward = 0, lateral = 0, yaw = 0;
  double stance_m = kStandHeightM;
  bool moving() const { return forward != 0 || lateral != 0 || yaw != 0; }
};

// The standard cruising speeds the flags stand for (phase 2 and deployment).
constexpr double kCruiseForward = 0.3;  // m/s
constexpr double kCruiseLateral = 0.15;
constexpr double kCruiseYaw = 0.4;  // rad/s

// A velocity command: what the flags mean (flag × cruise speed) or, for the velocity-tracking
// baseline, drawn continuously.
struct VelocityCommand {
  double forward = 0.0, lateral = 0.0, yaw_rate = 0.0, stance_m = kStandHeightM;
};
VelocityCommand cruise_velocity(const LocoCommand& c);

struct ScheduleOptions {
  bool discrete = true;  // LMO flags; false: continuous velocities (the baseline)
  int phase = 1;         // 1: speeds vary around cruise, random arm poses; 2: cruise, replays
  double control_hz = 50.0;
  // The test protocol instead of random segments: walk forward, stop, sidestep, stop, back,
  // stop, turn, stop, sidestep the other way, stop (kProtocolSeconds in all), at cruise speed.
  bool protocol = false;
  bool disturb = true;  // protocol: replay arm motions (else the arms stay at rest)
};

constexpr double kProtocolSeconds = 22.0;

class GaitSchedule {
 public:
  GaitSchedule(const ScheduleOptions& options, std::uint64_t seed);
  // Advances one control period; true when a new command segment starts this step.
  bool advance();
  const LocoCommand& flags() const { return flags_; }
  const VelocityCommand& velocity() const { return velocity_; }
  const std::array<double, kUpperJoints>& upper_target() const { return upper_; }

 private:
  void next_segment();
  void next_pose();
  void step_upper();

  ScheduleOptions options_;
  Rng rng_;
  LocoCommand flags_;
  VelocityCommand velocity_;
  int segment_left_ = 0;
  std::array<double, kUpperJoints> upper_{}, upper_goal_{};
  int pose_left_ = 0;
  int protocol_segment_ = 0;  // the test protocol: the next segment
  int clip_ = 0;              // phase 2: the replayed arm motion
  double clip_t_ = 0.0;       // seconds into it
};

}  // namespace vla::sim::loco
