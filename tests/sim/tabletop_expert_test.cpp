#include "vla/sim/worlds/tabletop/tabletop_expert.h"

#include <gtest/gtest.h>

#include <cmath>

#include "vla/sim/worlds/tabletop/tabletop_env.h"

namespace vla::sim::tabletop {
namespace {

// Tests run the physics at 250 Hz (the default is 500 Hz) to stay fast; docs/tabletop.md has
// the 200-episode figures at the default rate.
TabletopConfig fast_config() {
  TabletopConfig config;
  config.render = false;
  config.physics_hz = 250;
  config.bell_episode_s = 8.0;
  return config;
}

// Runs the expert for one episode without rendering; returns success.
bool run_episode(TabletopEnv& env, std::uint64_t seed, const std::string& family) {
  TaskSpec task;
  task.target = family;
  task.action_interface = ActionInterface::kJointPosition;
  env.reset(seed, task);
  TabletopExpert expert;
  expert.reset(env);
  StepResult r;
  int idle = 0;  // steps since the expert issued its last move
  do {
    r = env.step(Action::vector(expert.act(env).joint_position()));
    if (expert.finished() && !env.active_steps().empty() && env.active_steps()[0].verb != "stay" &&
        ++idle > 20) {
      break;
    }
  } while (!r.done);
  return r.success;
}

// At least 19 of 20 (95 %) per family, as issue 8 asks (docs/tabletop.md has the 200-seed
// figures).
void expect_family_success(const std::string& family, std::uint64_t first_seed, int needed = 19) {
  TabletopEnv env(fast_config());
  int successes = 0;
  std::string failed;
  for (std::uint64_t seed = first_seed; seed < first_seed + 20; ++seed) {
    if (run_episode(env, seed, family)) {
      ++successes;
    } else {
      failed += " " + std::to_string(seed);
    }
  }
  EXPECT_GE(successes, needed) << family << " failed seeds:" << failed;
}

TEST(TabletopExpert, PickPlaceSucceedsOn20Seeds) {
  expect_family_success("pick_place", 100);
}
TEST(TabletopExpert, AttributeSucceedsOn20Seeds) {
  expect_family_success("attribute", 200);
}
TEST(TabletopExpert, RelationalSucceedsOn20Seeds) {
  expect_family_success("relational", 300);
}
TEST(TabletopExpert, TwoStepSucceedsOn20Seeds) {
  expect_family_success("two_step", 400);
}
TEST(TabletopExpert, ContextSucceedsOn20Seeds) {
  expect_family_success("context", 500);
}
TEST(TabletopExpert, BellSucceedsOn20Seeds) {
  expect_family_success("bell", 600);
}

TEST(TabletopExpert, BellEpisodesWaitForTheBellAndNegativesStayStill) {
  TabletopEnv env(fast_config());
  int positives = 0, negatives = 0;
  for (std::uint64_t seed = 700; seed < 712; ++seed) {
    TaskSpec task;
    task.target = "bell";
    task.action_interface = ActionInterface::kJointPosition;
    Observation obs = env.reset(seed, task);
    EXPECT_EQ(obs.audio.sample_rate_hz, 16000);
    EXPECT_EQ(obs.audio.samples.size(), 16000u);  // the last 1 s
    TabletopExpert expert;
    expert.reset(env);
    const std::vector<double> start = obs.state;
    double first_move_s = -1.0;
    StepResult r;
    do {
      r = env.step(Action::vector(expert.act(env).joint_position()));
      if (first_move_s < 0 && std::abs(r.observation.state[0] - start[0]) +
                                      std::abs(r.observation.state[1] - start[1]) >
                                  0.02) {
        first_move_s = r.observation.time_s;
      }
    } while (!r.done);
    if (env.bell_episode()) {
      ++positives;
      EXPECT_GT(first_move_s, env.bell_time_s()) << "seed " << seed;
    } else {
      ++negatives;
      EXPECT_LT(first_move_s, 0.0) << "seed " << seed;
      EXPECT_TRUE(r.success) << "seed " << seed;
      EXPECT_EQ(env.active_steps()[0].verb, "stay");
    }
    EXPECT_FALSE(env.episode_audio().empty());
  }
  EXPECT_GT(positives, 0);
  EXPECT_GT(negatives, 0);
}

}  // namespace
}  // namespace vla::sim::tabletop
