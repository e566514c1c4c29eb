// Arrival (closed-loop success) from world state: the scripted expert's finished episode counts
// as arrived at the named target; turning the robot away or asking about another target does not.
#include "vla/eval/arrival.h"

#include <gtest/gtest.h>

#include <numbers>

#include "vla/core/error.h"
#include "vla/sim/nav_command.h"
#include "vla/sim/worlds/nav/nav_expert.h"

namespace vla::eval {
namespace {

TEST(Arrival, ExpertEpisodeArrivesTurningAwayDoesNot) {
  sim::nav::NavConfig cfg;
  cfg.render = false;  // geometry only
  sim::nav::NavEnv env(cfg);
  sim::TaskSpec task;
  task.target = "ball";
  env.reset(7, task);
  bool success = false;
  for (int i = 0; i < 40 && !success; ++i) {
    const sim::StepResult r =
        env.step(sim::Action::command(sim::to_json(sim::nav::json_expert(env))));
    success = r.info.value("success", false);
    if (r.done) break;
  }
  ASSERT_TRUE(success) << "the expert should reach the ball from seed 7";
  const Arrival a = check_arrival(env, ArrivalCriteria{});
  EXPECT_TRUE(a.at_goal);
  EXPECT_LE(a.goal_distance_m, 0.6);
  EXPECT_LE(std::abs(a.goal_bearing_deg), 20.0);
  EXPECT_TRUE(a.other_target.empty());

  // A tighter radius than where the expert stopped fails.
  ArrivalCriteria tight;
  tight.radius_m = a.goal_distance_m * 0.5;
  EXPECT_FALSE(check_arrival(env, tight).at_goal);

  // Facing away: same place, yaw + 90°.
  sim::Pose2 p = env.robot_pose();
  p.yaw += std::numbers::pi / 2;
  if (env.place_robot(p)) {
    const Arrival away = check_arrival(env, ArrivalCriteria{});
    EXPECT_FALSE(away.at_goal);
    EXPECT_GT(std::abs(away.goal_bearing_deg), 20.0);
  }
  ArrivalCriteria bad;
  bad.facing_deg = 0;
  EXPECT_THROW(bad.validate(), Error);
}

}  // namespace
}  // namespace vla::eval
