#include "vla/audio/bell_task.h"

#include <gtest/gtest.h>

#include <cmath>

#include "vla/audio/bell_detector.h"
#include "vla/audio/microphone.h"
#include "vla/core/error.h"

namespace vla::audio {
namespace {

TEST(BellTask, AboutTwoThirdsPositive) {
  int positive = 0;
  for (std::uint64_t seed = 0; seed < 300; ++seed)
    positive += plan_bell_episode(seed, 20.0).positive;
  EXPECT_EQ(positive, 200);  // one negative per block of three seeds
  // Strided seeds (every third) are not all of one kind.
  int strided = 0;
  for (std::uint64_t seed = 0; seed < 300; seed += 3)
    strided += plan_bell_episode(seed, 20.0).positive;
  EXPECT_GT(strided, 50);
  EXPECT_LT(strided, 85);
}

TEST(BellTask, PlansFollowTheRules) {
  const double episode = 20.0;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    const BellEpisodePlan plan = plan_bell_episode(seed, episode);
    int bells = 0, distractors = 0;
    for (const SoundEvent& e : plan.events) {
      (e.kind == SoundKind::kBell ? bells : distractors)++;
      EXPECT_GE(e.start_s, 0.0);
      EXPECT_LT(e.start_s, episode);
      EXPECT_GT(e.gain, 0.0f);
    }
    for (std::size_t i = 1; i < plan.events.size(); ++i) {
      EXPECT_LE(plan.events[i - 1].start_s, plan.events[i].start_s);
    }
    if (plan.positive) {
      EXPECT_EQ(bells, 1) << "seed " << seed;
      EXPECT_GE(plan.bell_time_s, 0.5);
      EXPECT_LE(plan.bell_time_s, 0.5 * episode);
      EXPECT_LE(distractors, 2);
    } else {
      EXPECT_EQ(bells, 0) << "negative seed " << seed << " contains a bell";
      EXPECT_EQ(plan.bell_time_s, -1.0);
      EXPECT_LE(distractors, 3);
    }
  }
}

TEST(BellTask, DeterministicInSeed) {
  const BellEpisodePlan a = plan_bell_episode(77, 30.0), b = plan_bell_episode(77, 30.0);
  ASSERT_EQ(a.events.size(), b.events.size());
  EXPECT_EQ(a.positive, b.positive);
  EXPECT_EQ(a.bell_time_s, b.bell_time_s);
  for (std::size_t i = 0; i < a.events.size(); ++i) {
    EXPECT_EQ(a.events[i].kind, b.events[i].kind);
    EXPECT_EQ(a.events[i].start_s, b.events[i].start_s);
    EXPECT_EQ(a.events[i].seed, b.events[i].seed);
  }
}

TEST(BellTask, TheDetectorHearsTheBellOnlyInPositiveEpisodes) {
  // End to end: the window just after the bell rings holds it; no window of a negative does.
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    const double episode = 8.0;
    const BellEpisodePlan plan = plan_bell_episode(seed, episode);
    Microphone mic(seed, plan.events);
    if (plan.positive) {
      EXPECT_TRUE(detect_bell(mic.window(plan.bell_time_s + 0.5)).rang) << "seed " << seed;
    } else {
      for (double t = 1.0; t <= episode; t += 1.0) {
        EXPECT_FALSE(detect_bell(mic.window(t)).rang) << "seed " << seed << " t " << t;
      }
    }
  }
}

TEST(BellTask, RejectsBadDurations) {
  EXPECT_THROW(plan_bell_episode(1, 0.0), Error);
  EXPECT_THROW(plan_bell_episode(1, std::nan("")), Error);
}

}  // namespace
}  // namespace vla::audio
