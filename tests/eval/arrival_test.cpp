// Arrival (closed-loop success) by the world's rule: the scripted expert's finished nav episode
// counts as arrived at the named target; a tighter radius or facing tolerance, or the episode's
// start, does not.
#include "vla/eval/arrival.h"

#include <gtest/gtest.h>

#include <numbers>

#include "vla/core/error.h"
#include "vla/sim/registry.h"

namespace vla::eval {
namespace {

TEST(Arrival, ExpertEpisodeArrivesTurningAwayDoesNot) {
  const sim::World& world = sim::find_world("nav");
  sim::EnvOptions o;
  o.render = false;  // geometry only
  auto env = world.make_env(o);
  sim::TaskSpec task;
  task.target = "ball";
  env->reset(7, task);
  auto expert = world.make_expert(sim::ActionInterface::kJsonCommand);
  bool success = false;
  for (int i = 0; i < 40 && !success; ++i) {
    const sim::StepResult r = env->step(expert->next(*env));
    success = r.success;
    if (r.done) break;
  }
  ASSERT_TRUE(success) << "the expert should reach the ball from seed 7";
  const Arrival a = check_arrival(world, *env, ArrivalCriteria{});
  EXPECT_TRUE(a.at_goal);
  EXPECT_LE(a.goal_distance_m, 0.6);
  EXPECT_LE(std::abs(a.goal_bearing_deg), 20.0);
  EXPECT_TRUE(a.other_target.empty());

  // A tighter radius than where the expert stopped fails.
  ArrivalCriteria tight;
  tight.radius_m = a.goal_distance_m * 0.5;
  EXPECT_FALSE(check_arrival(world, *env, tight).at_goal);

  // Facing: a facing tolerance under the bearing the expert stopped at fails.
  if (std::abs(a.goal_bearing_deg) > 0.01) {
    ArrivalCriteria narrow;
    narrow.facing_deg = std::abs(a.goal_bearing_deg) / 2;
    EXPECT_FALSE(check_arrival(world, *env, narrow).at_goal);
  }
  // Where the episode starts (the goal 1.2-5 m away) is not arrival.
  env->reset(7, task);
  const Arrival start = check_arrival(world, *env, ArrivalCriteria{});
  EXPECT_FALSE(start.at_goal);
  EXPECT_GT(start.goal_distance_m, 0.6);
  ArrivalCriteria bad;
  bad.facing_deg = 0;
  EXPECT_THROW(bad.validate(), Error);
}

}  // namespace
}  // namespace vla::eval
