// The loco world's reinforcement-learning tasks for its low-level controller, the robot alone
// on an open floor at 50 Hz:
//  - "lmo" (seed 004's loco-manipulation-oriented controller): the discrete command interface
//    (forward/backward, lateral and yaw flags, a stance height) and its two-phase curriculum —
//    phase 1 basic gait under random upper-body poses with speeds varied around cruise; phase 2
//    standard cruising speeds, a terminal yaw-drift penalty, replayed structured arm motions and
//    a penalty on leg motion while told to stand;
//  - "velocity" (the baseline): the same robot, rewards and arm disturbances, but continuous
//    velocity commands tracked, without the phase-2 precision terms.
#pragma once

#include <memory>

#include "vla/sim/rl_task.h"

namespace vla::sim::loco {

enum class GaitKind { kLmo, kVelocity };

// Settings (RlOptions::settings): "episode_s" (10), "fall_penalty" (2), "drift_weight" (1.0:
// the phase-2 yaw-drift terms' scale), "stand_weight" (1.0). Throws vla::Error (invalid
// argument) naming an unknown one.
std::unique_ptr<RlTask> make_gait_task(GaitKind kind, const RlOptions& options);

}  // namespace vla::sim::loco
