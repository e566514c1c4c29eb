#include "vla/audio/bell_task.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "vla/core/error.h"
#include "vla/core/rng.h"

namespace vla::audio {
namespace {

// The bell task's distractors, listed explicitly: SoundKind has grown the corpus classes
// (is_distractor is true for all of them), but recorded bell episodes and their success rates
// depend on drawing from exactly these four.
constexpr SoundKind kDistractors[] = {SoundKind::kPiano, SoundKind::kBark, SoundKind::kClap,
                                      SoundKind::kBabble};

}  // namespace

BellEpisodePlan plan_bell_episode(std::uint64_t seed, double episode_s) {
  if (!std::isfinite(episode_s) || episode_s <= 0.0) {
    throw_invalid_argument("audio::plan_bell_episode: episode_s must be finite and > 0, got " +
                           std::to_string(episode_s));
  }
  Rng rng(mix_seed(seed, 0xBE11));
  BellEpisodePlan plan;
  // Stratified 2/3: in each aligned block of three seeds one, chosen at random, is negative, so
  // any run of consecutive seeds is balanced while strided seed sets still mix.
  plan.positive = seed % 3 != mix_seed(seed / 3, 0xB10C) % 3;
  int distractors = 0;
  if (plan.positive) {
    plan.bell_time_s = rng.uniform(0.5, std::max(0.5, 0.5 * episode_s));
    SoundEvent bell;
    bell.kind = SoundKind::kBell;
    bell.start_s = plan.bell_time_s;
    bell.seed = rng.next_u64();
    bell.gain = static_cast<float>(rng.uniform(0.3, 0.6));
    plan.events.push_back(bell);
    distractors = static_cast<int>(rng.uniform_int(0, 2));
  } else {
    distractors = static_cast<int>(rng.uniform_int(0, 3));
  }
  for (int i = 0; i < distractors; ++i) {
    SoundEvent d;
    d.kind = kDistractors[rng.uniform_int(0, 3)];
    d.start_s = rng.uniform(0.0, std::max(0.0, episode_s - 0.3));
    d.seed = rng.next_u64();
    d.gain = static_cast<float>(rng.uniform(0.2, 0.6));
    plan.events.push_back(d);
  }
  std::stable_sort(plan.events.begin(), plan.events.end(),
                   [](const SoundEvent& a, const SoundEvent& b) { return a.start_s < b.start_s; });
  return plan;
}

}  // namespace vla::audio
