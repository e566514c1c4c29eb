// The scripted expert under the closed-loop protocol (the ceiling a cloned policy can reach):
// it succeeds on the same plan and success rule a policy is judged by; failure classes add up.
#include <gtest/gtest.h>

#include "vla/core/error.h"
#include "vla/eval/closed_loop.h"
#include "vla/eval/failure_classes.h"

namespace vla::eval {
namespace {

ClosedLoopConfig expert_config() {
  ClosedLoopConfig c;
  c.episodes_per_target = 1;
  c.image_width = 32;  // the expert reads geometry; small frames keep the test fast
  c.image_height = 32;
  c.gif_episodes = 0;
  return c;
}

TEST(ExpertClosedLoop, TwistAndJsonExpertsReachEveryTarget) {
  for (const char* interface : {"twist", "json"}) {
    const ClosedLoopResult r = run_closed_loop_expert(interface, expert_config());
    EXPECT_EQ(r.interface, interface);
    ASSERT_EQ(r.episodes.size(), 3u);
    for (const EpisodeResult& e : r.episodes) {
      EXPECT_TRUE(e.success) << interface << " expert, target " << e.target << ", seed " << e.seed
                             << ": distance " << e.final_distance_m << " m, bearing "
                             << e.final_bearing_deg << " deg, steps " << e.steps;
    }
    EXPECT_EQ(classify_failures(r.episodes, r.config).failed, 0);
  }
  EXPECT_THROW(run_closed_loop_expert("joint", expert_config()), Error);
}

TEST(FailureClasses, EveryFailedEpisodeFallsInOneClass) {
  ClosedLoopConfig cfg;  // radius 0.6 m
  auto ep = [](bool success, bool stopped, bool wrong, int collisions, double dist) {
    EpisodeResult e;
    e.success = success;
    e.stopped = stopped;
    e.wrong_target = wrong;
    e.collisions = collisions;
    e.final_distance_m = dist;
    return e;
  };
  const std::vector<EpisodeResult> eps = {
      ep(true, true, false, 0, 0.5),    // success
      ep(false, false, false, 3, 2.0),  // timed out, collided
      ep(false, false, false, 0, 1.0),  // timed out
      ep(false, true, false, 0, 1.5),   // stopped far
      ep(false, true, false, 1, 0.5),   // stopped within the radius, not facing
      ep(false, true, true, 0, 3.0),    // wrong target
  };
  const FailureCounts f = classify_failures(eps, cfg);
  EXPECT_EQ(f.episodes, 6);
  EXPECT_EQ(f.failed, 5);
  EXPECT_EQ(f.timed_out, 2);
  EXPECT_EQ(f.timed_out_collided, 1);
  EXPECT_EQ(f.stopped_far, 1);
  EXPECT_EQ(f.stopped_not_facing, 1);
  EXPECT_EQ(f.wrong_target, 1);
  EXPECT_EQ(f.failed_with_collisions, 2);
  EXPECT_EQ(f.timed_out + f.stopped_far + f.stopped_not_facing + f.wrong_target, f.failed);
}

}  // namespace
}  // namespace vla::eval
