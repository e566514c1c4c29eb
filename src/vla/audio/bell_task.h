// Seed 003's bell task ("if the bell rings, pick up the tape and put it in the bin"): what each
// episode sounds like. About 2/3 of seeds are positive (a bell rings at a random time, then the
// robot must do the task); the rest are negative (silence or distractors only; the arm must stay
// still). Deterministic in seed.
#pragma once

#include <cstdint>
#include <vector>

#include "vla/audio/sound.h"

namespace vla::audio {

struct BellEpisodePlan {
  bool positive = false;           // the bell rings: the robot must do the task after it
  double bell_time_s = -1.0;       // when the bell starts (positive only, else -1)
  std::vector<SoundEvent> events;  // the bell (if positive) and 0..3 distractors, by start time
};

// Exactly one seed of each aligned block {3k, 3k+1, 3k+2} is negative (which one is random).
// Positive: bell start uniform in [0.5, max(0.5, 0.5 * episode_s)], gain 0.3..0.6, plus 0..2
// distractors. Negative: 0..3 distractors (no distractor = silence). Distractor kinds are uniform
// over the four distractor kinds, starts uniform over the episode, gains 0.2..0.6.
// Throws vla::Error (kInvalidArgument) when episode_s is not finite and positive.
BellEpisodePlan plan_bell_episode(std::uint64_t seed, double episode_s);

}  // namespace vla::audio
